#include "core/tri_mesh.h"

#include <gtest/gtest.h>

namespace bodyskin {
namespace {

// Unit cube, outward-facing triangles, translated far from the origin.
TriMesh cube(const Eigen::Vector3d& at, double side) {
  TriMesh m;
  for (int i = 0; i < 8; ++i) {
    m.vertices.push_back(at + side * Eigen::Vector3d(i & 1, (i >> 1) & 1, (i >> 2) & 1));
  }
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

TEST(TriMesh, CubeAreaAndVolume) {
  const TriMesh m = cube({1000, -2000, 500}, 3.0);
  EXPECT_NEAR(mesh_area(m), 54.0, 1e-9);
  EXPECT_NEAR(mesh_volume(m), 27.0, 1e-9);  // far from the origin: no cancellation
}

TEST(TriMesh, InwardFacingCubeHasNegativeVolume) {
  TriMesh m = cube({0, 0, 0}, 2.0);
  for (auto& t : m.triangles) std::swap(t[1], t[2]);
  EXPECT_NEAR(mesh_volume(m), -8.0, 1e-12);
}

TEST(TriMesh, Bounds) {
  const TriMesh m = cube({1, 2, 3}, 2.0);
  const Bounds b = bounds_of(m.vertices);
  EXPECT_EQ(b.min, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(b.extent(), Eigen::Vector3d(2, 2, 2));
}

}  // namespace
}  // namespace bodyskin
