#include "measure/crossings.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "test_surfaces.h"

namespace bodyskin {
namespace {

using test::make_cube;

// A closed surface that does not touch itself has no crossing at any tessellation.
TEST(Crossings, ACubeDoesNotCrossItself) {
  const PatchSurface cube = make_cube(100, Eigen::Vector3d::Zero());
  for (int n : {1, 4, 8}) {
    const SurfaceCrossings c = surface_crossings(cube, n);
    EXPECT_EQ(c.triangle_pairs, 0) << n;
    EXPECT_TRUE(c.patches.empty()) << n;
    EXPECT_EQ(c.refused, 0) << n;
  }
  EXPECT_TRUE(crossing_warnings(surface_crossings(cube), cube).empty());
}

// The top face's inner control points pulled down through the bottom face: a fold, like the
// lip at the armpits. Found, in the top and the bottom face, and said where.
TEST(Crossings, AFaceFoldedThroughTheOppositeOneIsFoundAndPlaced) {
  const PatchSurface cube =
      make_cube(100, Eigen::Vector3d::Zero(), {}, [](int face, ControlNet& cp) {
        if (face != 4) return;
        for (int i = 1; i <= 2; ++i) {
          for (int j = 1; j <= 2; ++j) cp[i][j].z() = -250;
        }
      });
  const SurfaceCrossings c = surface_crossings(cube);
  EXPECT_GT(c.triangle_pairs, 0);
  EXPECT_TRUE(std::find(c.patches.begin(), c.patches.end(), 4) != c.patches.end());
  EXPECT_TRUE(std::find(c.patches.begin(), c.patches.end(), 5) != c.patches.end());
  ASSERT_EQ(c.middles.size(), c.patches.size());
  const std::vector<std::string> w = crossing_warnings(c, cube);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("crosses itself in " + std::to_string(c.patches.size()) + " patches"),
            std::string::npos)
      << w[0];
}

// Two closed cubes overlapping, as one surface (two pieces of a body run into each other):
// each crosses the other, only where they overlap.
TEST(Crossings, TwoOverlappingCubesCrossWhereTheyOverlap) {
  PatchSurface s = make_cube(100, Eigen::Vector3d::Zero());
  const PatchSurface b = make_cube(100, Eigen::Vector3d(50, 20, 30));
  const int offset = static_cast<int>(s.patches.size());
  for (std::size_t p = 0; p < b.patches.size(); ++p) {
    s.patches.push_back(b.patches[p]);
    auto sides = b.adjacency[p];
    for (PatchSide& side : sides) {
      if (side.patch >= 0) side.patch += offset;
    }
    s.adjacency.push_back(sides);
  }
  const SurfaceCrossings c = surface_crossings(s);
  EXPECT_GT(c.triangle_pairs, 0);
  // A's +x, +y, +z faces cross B's -x, -y, -z (the faces inside the other cube).
  for (int p : {0, 2, 4, offset + 1, offset + 3, offset + 5}) {
    EXPECT_TRUE(std::find(c.patches.begin(), c.patches.end(), p) != c.patches.end()) << p;
  }
  for (int p : {1, 3, 5, offset + 0, offset + 2, offset + 4}) {
    EXPECT_TRUE(std::find(c.patches.begin(), c.patches.end(), p) == c.patches.end()) << p;
  }
}

}  // namespace
}  // namespace bodyskin
