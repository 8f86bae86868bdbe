// Sampled chordal error of a Tessellation against its exact surface: at points of each
// triangle's (u, v) triangle (centroid, edge midpoints, three points near the vertices),
// the distance of the surface point to the mesh triangle. Shared by the tessellate tests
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

inline ChordalSample sample_chordal_error(const PatchSurface& surface, const Tessellation& t) {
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
    for (const auto& w : kBary) {
      const Eigen::Vector2d q = w[0] * uv[0] + w[1] * uv[1] + w[2] * uv[2];
      const Eigen::Vector3d s = patch_point(cp, q.x(), q.y());
      r.max_distance = std::max(r.max_distance, (s - closest_point_on_triangle(s, a, b, c)).norm());
    }
  }
  return r;
}

}  // namespace bodyskin::test
