// Closed quad meshes for the patch-stage tests and the stages after it.
#pragma once

#include <cmath>
#include <numbers>

#include "core/quad_mesh.h"

namespace bodyskin::test {

// A UV sphere: `rings` rows of `p` vertices between two poles, pole quads {P,P,a,b}.
inline QuadMesh uv_sphere(int p, int rings, const Eigen::Vector3d& axes) {
  QuadMesh m;
  for (int r = 0; r < rings; ++r) {
    const double phi = std::numbers::pi * (r + 1) / (rings + 1);
    for (int i = 0; i < p; ++i) {
      const double th = 2 * std::numbers::pi * i / p;
      m.vertices.push_back(Eigen::Vector3d(std::sin(phi) * std::cos(th),
                                           std::sin(phi) * std::sin(th), -std::cos(phi))
                               .cwiseProduct(axes));
    }
  }
  const int south = static_cast<int>(m.vertices.size());
  m.vertices.push_back(Eigen::Vector3d(0, 0, -axes.z()));
  const int north = south + 1;
  m.vertices.push_back(Eigen::Vector3d(0, 0, axes.z()));
  auto at = [p](int r, int i) { return r * p + (i % p + p) % p; };
  for (int r = 0; r + 1 < rings; ++r) {
    for (int i = 0; i < p; ++i)
      m.quads.push_back({at(r, i), at(r, i + 1), at(r + 1, i + 1), at(r + 1, i)});
  }
  for (int i = 0; i < p; ++i) {
    // Triangles (pole, a, b) counter-clockwise seen from outside.
    m.quads.push_back({south, south, at(0, i + 1), at(0, i)});
    m.quads.push_back({north, north, at(rings - 1, i), at(rings - 1, i + 1)});
  }
  m.quad_segment.assign(m.quads.size(), Segment::kHead);
  return m;
}

// A sphere of radius 100 (10 columns, 5 rows) whose equator vertex 0 is pushed up past the
// row above it (still on the sphere): the band between the two rows turns over there, a
// fold like a row of the shoulders pushed under the one above it. Its patches cross.
inline constexpr int kFoldColumns = 10, kFoldRows = 5;
inline const Eigen::Vector3d kFoldAxes(100, 100, 100);
inline int at(int row, int column) { return row * kFoldColumns + column; }
// `rows_up` 2: past the second row above instead, a deeper fold.
inline QuadMesh folded_sphere(int rows_up = 1) {
  QuadMesh m = uv_sphere(kFoldColumns, kFoldRows, kFoldAxes);
  const Eigen::Vector3d& above = m.vertices[at(kFoldRows / 2 + rows_up, 0)];
  Eigen::Vector3d& v = m.vertices[at(kFoldRows / 2, 0)];
  v = Eigen::Vector3d(v.x(), v.y(), above.z() + 12).normalized() * 100;
  return m;
}

}  // namespace bodyskin::test
