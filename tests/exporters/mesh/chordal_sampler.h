// Sampled chordal error of a Tessellation against its exact surface: at points of each
// triangle's (u, v) triangle (centroid, edge midpoints, three points near the vertices;
// with `lattice` L > 0 also every barycentric point (i, j, k) / L), the distance of the
// surface point to the mesh triangle. The (u, v) are the tessellation's own (triangle_uv),
// so strip triangles are sampled where they really lie. Shared by the tessellate tests
// (analytic surfaces) and the mesh export tests (the sample body).
#pragma once

#include <algorithm>
#include <array>

#include "core/closest_point.h"
#include "core/patch_surface.h"
#include "tessellate/tessellate.h"

namespace bodyskin::test {

struct ChordalSample {
  double max_distance = 0;      // mm, surface point to its triangle
  double max_vertex_error = 0;  // mm, vertex to the surface at the vertex's (u, v)
};

inline ChordalSample sample_chordal_error(const PatchSurface& surface, const Tessellation& t,
                                          int lattice = 0) {
  static constexpr double kThird = 1.0 / 3.0, kSixth = 1.0 / 6.0;
  static constexpr std::array<std::array<double, 3>, 7> kBary = {{{kThird, kThird, kThird},
                                                                  {0.5, 0.5, 0},
                                                                  {0, 0.5, 0.5},
                                                                  {0.5, 0, 0.5},
                                                                  {4 * kSixth, kSixth, kSixth},
                                                                  {kSixth, 4 * kSixth, kSixth},
                                                                  {kSixth, kSixth, 4 * kSixth}}};
  ChordalSample r;
  for (std::size_t i = 0; i < t.mesh.triangles.size(); ++i) {
    const ControlNet& cp = surface.patches[static_cast<std::size_t>(t.triangle_patch[i])].cp;
    const auto uv = triangle_uv(t, i);
    const auto& tri = t.mesh.triangles[i];
    const Eigen::Vector3d& a = t.mesh.vertices[tri[0]];
    const Eigen::Vector3d& b = t.mesh.vertices[tri[1]];
    const Eigen::Vector3d& c = t.mesh.vertices[tri[2]];
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d s = patch_point(cp, uv[k].x(), uv[k].y());
      r.max_vertex_error = std::max(r.max_vertex_error, (s - t.mesh.vertices[tri[k]]).norm());
    }
    auto sample = [&](double wa, double wb, double wc) {
      const Eigen::Vector2d q = wa * uv[0] + wb * uv[1] + wc * uv[2];
      const Eigen::Vector3d s = patch_point(cp, q.x(), q.y());
      r.max_distance = std::max(r.max_distance, (s - closest_point_on_triangle(s, a, b, c)).norm());
    };
    for (const auto& w : kBary) sample(w[0], w[1], w[2]);
    for (int j = 0; j <= lattice; ++j) {
      for (int k = 0; j + k <= lattice; ++k) {
        const double wb = static_cast<double>(j) / lattice, wc = static_cast<double>(k) / lattice;
        sample(1.0 - wb - wc, wb, wc);
      }
    }
  }
  return r;
}

}  // namespace bodyskin::test
