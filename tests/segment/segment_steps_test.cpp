// The steps of segment_body (src/segment/segment_steps.h), each on small hand-made inputs:
// slicing of levelled and continuous heights, clustering at a given gap, the links
// between slices, the merge-tree sweep on hand-made trees, bridging, and the refinement
// of a crotch. Every figure expected here follows from the input's construction.
#include "segment/segment_steps.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <numeric>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace bodyskin::segment_steps {
namespace {

constexpr double kPi = std::numbers::pi;
using Points = std::vector<Eigen::Vector3d>;

// n points evenly on a circle of radius r about (cx, cy) at height z.
void add_ring(Points& p, double cx, double cy, double r, double z, int n = 64) {
  for (int i = 0; i < n; ++i) {
    const double a = 2 * kPi * i / n;
    p.emplace_back(cx + r * std::cos(a), cy + r * std::sin(a), z);
  }
}

// The clusters of slice k.
std::vector<int> clusters_of(const Tree& t, int k) {
  std::vector<int> v(
      static_cast<std::size_t>(t.slice_first_cluster[k + 1] - t.slice_first_cluster[k]));
  std::iota(v.begin(), v.end(), t.slice_first_cluster[k]);
  return v;
}

// ---- 1. Slices -------------------------------------------------------------------------

TEST(SegmentSlices, LevelledHeightsGiveTheScannersSpacing) {
  // 200 levels 4 mm apart from z = 100, 20 points on each: a body-line scan.
  Points p;
  for (int k = 0; k < 200; ++k) add_ring(p, 0, 0, 100, 100 + 4.0 * k, 20);
  const Slicing s = make_slices(p, 0);
  EXPECT_DOUBLE_EQ(s.step, 4.0);
  EXPECT_DOUBLE_EQ(s.z0, 100.0);  // centred on the lowest level
  EXPECT_EQ(s.count, 200);
  for (std::size_t i = 0; i < p.size(); ++i) ASSERT_EQ(s.index[i], static_cast<int>(i / 20));
  EXPECT_DOUBLE_EQ(s.z(199), 100 + 4.0 * 199);
  EXPECT_DOUBLE_EQ(s.fraction(50), 0.25);
}

// Issue 13: levels 1.5 mm apart are taken three to a slice (4.5 mm), so that a region
// thinned to a tenth of its points still has outlines in each slice.
TEST(SegmentSlices, LevelsCloserThanFiveMillimetresAreTakenTogether) {
  Points p;
  for (int k = 0; k < 300; ++k) add_ring(p, 0, 0, 100, 100 + 1.5 * k, 20);
  const Slicing s = make_slices(p, 0);
  EXPECT_TRUE(s.levels);
  EXPECT_DOUBLE_EQ(s.step, 4.5);
  EXPECT_EQ(s.count, 100);
  for (std::size_t i = 0; i < p.size(); ++i) ASSERT_EQ(s.index[i], static_cast<int>(i / 60));
  EXPECT_DOUBLE_EQ(s.z(0), 101.5);  // centred on its three levels
  EXPECT_DOUBLE_EQ(s.z(99), 100 + 1.5 * 298);
}

TEST(SegmentSlices, ContinuousHeightsAreBinnedAtFiveMillimetres) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> z(10, 1010), xy(-100, 100);
  Points p;
  for (int i = 0; i < 20000; ++i) p.emplace_back(xy(rng), xy(rng), z(rng));
  const double zmin = std::min_element(p.begin(), p.end(), [](const auto& a, const auto& b) {
                        return a.z() < b.z();
                      })->z();
  const Slicing s = make_slices(p, 0);
  EXPECT_DOUBLE_EQ(s.step, 5.0);
  EXPECT_DOUBLE_EQ(s.z0, zmin + 2.5);  // bins start at the lowest point
  for (std::size_t i = 0; i < p.size(); ++i) {
    ASSERT_EQ(s.index[i], static_cast<int>(std::floor((p[i].z() - zmin) / 5)));
  }
  EXPECT_EQ(s.count, 1 + *std::max_element(s.index.begin(), s.index.end()));
}

TEST(SegmentSlices, TheOptionOverridesTheLevels) {
  Points p;
  for (int k = 0; k < 100; ++k) add_ring(p, 0, 0, 100, 4.0 * k, 20);
  const Slicing s = make_slices(p, 10);
  EXPECT_DOUBLE_EQ(s.step, 10.0);
  EXPECT_DOUBLE_EQ(s.z0, 5.0);
  EXPECT_EQ(s.count, 40);         // 0 .. 396 mm in 10 mm bins
  EXPECT_EQ(s.index[20 * 3], 1);  // z = 12
  EXPECT_EQ(s.index[20 * 5], 2);  // z = 20: a bin's lower edge belongs to it
}

TEST(SegmentSlices, LevelsTooCloseOrTooFewPointsOnThemAreBinned) {
  // Levels 0.05 mm apart (under kMinLevelSpacingMm): not a scanner's slices.
  Points fine;
  for (int k = 0; k < 400; ++k) add_ring(fine, 0, 0, 100, 0.05 * k, 20);
  EXPECT_DOUBLE_EQ(make_slices(fine, 0).step, 5.0);
  // Levels 4 mm apart, but every tenth point 1.3 mm off its level (over 1% off).
  Points off;
  for (int k = 0; k < 100; ++k) add_ring(off, 0, 0, 100, 4.0 * k, 20);
  for (std::size_t i = 0; i < off.size(); i += 10) off[i].z() += 1.3;
  EXPECT_DOUBLE_EQ(make_slices(off, 0).step, 5.0);
}

// ---- 2./3. Clusters, links and the gap -----------------------------------------------

// All points in one slice (z = 0).
Slicing one_slice(const Points& p) {
  Slicing s;
  s.index.assign(p.size(), 0);
  s.count = 1;
  s.step = 5;
  return s;
}

TEST(SegmentClusters, APointChainIsOneClusterWhenItsStepsAreUnderTheGap) {
  for (const auto& [spacing, clusters] : {std::pair(9.0, 1), std::pair(11.0, 30)}) {
    Points p;
    for (int i = 0; i < 30; ++i) p.emplace_back(spacing * i, 0.3 * i, 0);
    const Tree t = build_clusters(p, one_slice(p), 10);
    EXPECT_EQ(static_cast<int>(t.clusters.size()), clusters) << "spacing " << spacing;
  }
}

TEST(SegmentClusters, TwoRingsFurtherApartThanTheGapAreTwoClusters) {
  // Rings of radius 50 whose edges are 40 mm apart: two clusters at a 24 mm gap, one at 50.
  Points p;
  add_ring(p, -70, 0, 50, 0);
  add_ring(p, 70, 0, 50, 0, 80);
  const Tree narrow = build_clusters(p, one_slice(p), 24);
  ASSERT_EQ(narrow.clusters.size(), 2u);
  for (const Cluster& c : narrow.clusters) {
    EXPECT_NEAR(std::abs(c.centroid.x()), 70, 1e-4);
    EXPECT_NEAR(c.radius, 50, 1e-3);
  }
  EXPECT_EQ(narrow.clusters[0].count + narrow.clusters[1].count, 144);
  EXPECT_EQ(build_clusters(p, one_slice(p), 50).clusters.size(), 1u);
  // Each point's cluster lists it.
  for (int c = 0; c < 2; ++c) {
    const auto [a0, a1] = narrow.points(c);
    EXPECT_EQ(a1 - a0, narrow.clusters[c].count);
    for (auto it = a0; it != a1; ++it) EXPECT_EQ(narrow.pt_cluster[*it], c);
  }
}

TEST(SegmentClusters, AStrayPointInADenseSliceLinksNothing) {
  // Two dense blobs (30 points a cell) 19 mm apart, and one point half way: closer than
  // the 10 mm gap to both, it would chain them; a cell of under a tenth of the slice's
  // mean per cell links none, and as a fragment it joins the one blob nearest.
  Points p;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 3);
  for (double cx : {-11.0, 11.0}) {
    for (int i = 0; i < 30; ++i) p.emplace_back(cx + u(rng), u(rng), 0);
  }
  p.emplace_back(1.5, 1.5, 0);
  const Tree t = build_clusters(p, one_slice(p), 10);
  EXPECT_EQ(t.clusters.size(), 2u);  // the two blobs, the stray point with one
  EXPECT_NE(t.pt_cluster[0], t.pt_cluster[59]);
}

TEST(SegmentClusters, NeighbouringSlicesLinkWhereTheirPointsAreClose) {
  // Slice 0: rings at x = -100 and +100; slice 1: a ring over the first and one 200 mm
  // away from both.
  Points p;
  add_ring(p, -100, 0, 30, 0);
  add_ring(p, 100, 0, 30, 0);
  add_ring(p, -95, 0, 30, 5);
  add_ring(p, 100, 300, 30, 5);
  const Tree t = build_clusters(p, make_slices(p, 5), 20);
  ASSERT_EQ(t.slices(), 2);
  ASSERT_EQ(t.clusters.size(), 4u);
  int over = -1, below = -1;
  for (int c : clusters_of(t, 1)) {
    if (t.clusters[c].centroid.y() < 100) over = c;
  }
  for (int c : clusters_of(t, 0)) {
    if (t.clusters[c].centroid.x() < 0) below = c;
  }
  ASSERT_GE(over, 0);
  ASSERT_GE(below, 0);
  EXPECT_EQ(t.links, (std::vector<std::pair<int, int>>{{over, below}}));
}

TEST(SegmentClusters, ACapLinksToTheClusterWhoseDiscHoldsIt) {
  // The top of a head: a small cluster inside a wide ring, none of its points within the
  // gap of the ring's.
  Points p;
  add_ring(p, 0, 0, 100, 0, 128);
  add_ring(p, 3, 0, 8, 5, 12);
  const Tree t = build_clusters(p, make_slices(p, 5), 20);
  ASSERT_EQ(t.clusters.size(), 2u);
  EXPECT_EQ(t.links, (std::vector<std::pair<int, int>>{{1, 0}}));
}

TEST(SegmentClusters, LinksReachOverTwoEmptySlicesNotThree) {
  for (const auto& [empty, links] : {std::pair(2, 1u), std::pair(3, 0u)}) {
    Points p;
    add_ring(p, 0, 0, 50, 0);
    add_ring(p, 0, 0, 50, 5.0 * (empty + 1));
    Slicing s;
    s.step = 5;
    s.count = empty + 2;
    for (std::size_t i = 0; i < p.size(); ++i) s.index.push_back(i < 64 ? 0 : empty + 1);
    const Tree t = build_clusters(p, s, 20);
    EXPECT_EQ(t.links.size(), links) << empty << " empty slices";
  }
}

// link_close: a table of the cluster pairs found while the two slices hold at most 2^16 pairs,
// else a sorted list; either way each pair is linked once, however many of its cells are
// close (here two cells a cluster).
TEST(SegmentClusters, ManyClustersLinkAsFewDoWithoutThePairTable) {
  for (const int n : {100, 300}) {  // 10 000 pairs: the table; 90 000: the list
    Points p;
    for (int k = 0; k < 2; ++k) {
      for (int i = 0; i < n; ++i) {
        for (const double dx : {0.0, 6.0, 12.0}) p.emplace_back(40.0 * i + dx, 1.0 * k, 5.0 * k);
      }
    }
    const Tree t = build_clusters(p, make_slices(p, 5), 10);
    ASSERT_EQ(t.clusters.size(), static_cast<std::size_t>(2 * n)) << n;
    std::vector<std::pair<int, int>> want;
    for (int i = 0; i < n; ++i) want.emplace_back(n + i, i);  // clusters by x in each slice
    EXPECT_EQ(t.links, want) << n;
  }
}

// Issue 13 point 2: each slice's gap is the scan's times its scale, and the cells it looks at
// reach as far as it needs (here 40 mm against cells of 20 mm / sqrt(2)).
TEST(SegmentClusters, EachSliceLinksAtItsOwnScaleOfTheGap) {
  Points p;
  for (int k = 0; k < 2; ++k) {
    for (int i = 0; i < 10; ++i) p.emplace_back(30.0 * i, 0.5 * i, 10.0 * k);
  }
  Slicing s = one_slice(p);
  s.count = 2;
  for (std::size_t i = 10; i < p.size(); ++i) s.index[i] = 1;
  const Tree t = build_clusters(p, s, 20, {1.0, 2.0});
  EXPECT_EQ(t.slice_first_cluster[1] - t.slice_first_cluster[0], 10);  // 30 mm apart at 20
  EXPECT_EQ(t.slice_first_cluster[2] - t.slice_first_cluster[1], 1);   // ... and at 40
  EXPECT_DOUBLE_EQ(t.gap_at(0), 20);
  EXPECT_DOUBLE_EQ(t.gap_at(1), 40);
  // Across the two slices the wider gap links: each point below to the one cluster above.
  EXPECT_EQ(t.links.size(), 10u);
  // The scales stay within 10-60 mm.
  EXPECT_DOUBLE_EQ(build_clusters(p, s, 20, {0.1, 9.0}).gap_at(0), 10);
  EXPECT_DOUBLE_EQ(build_clusters(p, s, 20, {0.1, 9.0}).gap_at(1), 60);
}

// A 10 mm grid in the lower 20 slices, a 40 mm one above: the scan's spacing is the dense
// part's, and the sparse slices away from the step get the gap their own spacing calls for.
TEST(SegmentClusters, SpacingScalesFollowADensityStep) {
  Points p;
  for (int k = 0; k < 40; ++k) {
    const double d = k < 20 ? 10.0 : 40.0;
    for (int i = 0; i * d < 200; ++i) {
      for (int j = 0; j * d < 200; ++j) p.emplace_back(d * i, d * j, 10.0 * k);
    }
  }
  const Slicing s = make_slices(p, 0);
  ASSERT_EQ(s.count, 40);
  const double gap = initial_gap(p, s, 1700);
  EXPECT_NEAR(gap, 1.7 * 10.0, 1e-9);
  const std::vector<double> scale = spacing_scales(p, s, spacing_p90(p, s), 1700);
  ASSERT_EQ(scale.size(), 40u);
  for (int k = 0; k < 16; ++k) EXPECT_DOUBLE_EQ(scale[k], 1.0) << k;
  // 1.7 x 40 mm, at most 2.2 % of the height (37.4 mm).
  for (int k = 24; k < 40; ++k) EXPECT_NEAR(scale[k] * gap, 0.022 * 1700, 1e-9) << k;
  // A uniform scan keeps the one gap.
  Points even;
  for (const auto& q : p) {
    if (q.z() < 200) even.push_back(q);
  }
  const Slicing es = make_slices(even, 0);
  for (double v : spacing_scales(even, es, spacing_p90(even, es), 1700)) EXPECT_DOUBLE_EQ(v, 1.0);
}

TEST(SegmentClusters, TheGapIsAFewPointSpacingsWithinItsBounds) {
  // 40 slices of a 10 mm grid: nearest neighbours 10 mm apart.
  Points p;
  for (int k = 0; k < 40; ++k) {
    for (int i = 0; i < 20; ++i) {
      for (int j = 0; j < 20; ++j) p.emplace_back(10.0 * i, 10.0 * j, 10.0 * k);
    }
  }
  const Slicing s = make_slices(p, 0);
  EXPECT_NEAR(spacing_p90(p, s), 10.0, 1e-9);
  EXPECT_NEAR(initial_gap(p, s, 1700), 1.7 * 10.0, 1e-9);  // 1.7 spacings
  EXPECT_NEAR(initial_gap(p, s, 600), 0.022 * 600, 1e-9);  // at most 2.2% of the height
  EXPECT_NEAR(initial_gap(p, s, 400), 10.0, 1e-9);         // at least 10 mm
  EXPECT_NEAR(wider_gap(24).value(), 30.0, 1e-12);         // 1.25 x
  EXPECT_NEAR(wider_gap(55).value(), 60.0, 1e-12);         // at most 60 mm
  EXPECT_FALSE(wider_gap(60).has_value());
}

// ---- 4. The merge tree -----------------------------------------------------------------

// A hand-made tree: `per_slice[k]` clusters of the given point counts in slice k, and
// links (cluster above, cluster below) by cluster number.
Tree hand_made(const std::vector<std::vector<int>>& per_slice,
               std::vector<std::pair<int, int>> links) {
  Tree t;
  t.slice_first_cluster.push_back(0);
  for (std::size_t k = 0; k < per_slice.size(); ++k) {
    for (int n : per_slice[k]) {
      Cluster c;
      c.slice = static_cast<int>(k);
      c.count = n;
      t.clusters.push_back(c);
    }
    t.slice_first_cluster.push_back(static_cast<int>(t.clusters.size()));
  }
  std::sort(links.begin(), links.end());
  t.links = std::move(links);
  return t;
}

TEST(SegmentTree, TwoLegsBornAtTheFloorJoinAndTheBiggerGoesOn) {
  // Slices 0-9: a left leg (12 points a slice, clusters 0, 2, ...) and a right leg (10,
  // clusters 1, 3, ...); slices 10-19: one cluster (40) over both.
  std::vector<std::vector<int>> slices;
  std::vector<std::pair<int, int>> links;
  for (int k = 0; k < 10; ++k) {
    slices.push_back({12, 10});
    if (k > 0) links.insert(links.end(), {{2 * k, 2 * k - 2}, {2 * k + 1, 2 * k - 1}});
  }
  for (int k = 10; k < 20; ++k) {
    slices.push_back({40});
    const int c = 20 + (k - 10);
    if (k == 10) {
      links.insert(links.end(), {{c, 18}, {c, 19}});
    } else {
      links.emplace_back(c, c - 1);
    }
  }
  Tree t = hand_made(slices, links);
  sweep(t);
  ASSERT_EQ(t.branches.size(), 2u);
  const int left = t.clusters[0].branch, right = t.clusters[1].branch;
  const Branch& l = t.branches[left];
  const Branch& r = t.branches[right];
  EXPECT_EQ(l.birth, 0);
  EXPECT_EQ(l.death, -1);  // the elder lives on as the torso
  EXPECT_EQ(l.top, 19);
  EXPECT_EQ(l.points, 10 * 12 + 10 * 40);
  EXPECT_EQ(r.birth, 0);
  EXPECT_EQ(r.death, 10);  // dies in the slice where they merge ...
  EXPECT_EQ(r.parent, left);
  EXPECT_EQ(r.top, 9);  // ... and has no cluster there
  EXPECT_EQ(r.points, 10 * 10);
  EXPECT_EQ(t.clusters[20].branch, left);
  EXPECT_EQ(find_main(t), left);
}

TEST(SegmentTree, TheYoungerBranchDiesIntoTheElderHoweverBig) {
  // A column from slice 0 and an arm (more points a slice) born at slice 4, joining at 8.
  std::vector<std::vector<int>> slices;
  std::vector<std::pair<int, int>> links;
  int next = 0, column = -1, arm = -1;
  for (int k = 0; k < 12; ++k) {
    const bool with_arm = k >= 4 && k < 8;
    slices.push_back(with_arm ? std::vector<int>{5, 50} : std::vector<int>{5});
    const int c = next++;
    if (column >= 0) links.emplace_back(c, column);
    if (k == 8) links.emplace_back(c, arm);
    column = c;
    if (with_arm) {
      const int a = next++;
      if (arm >= 0) links.emplace_back(a, arm);
      arm = a;
    }
  }
  Tree t = hand_made(slices, links);
  sweep(t);
  ASSERT_EQ(t.branches.size(), 2u);
  const Branch& elder = t.branches[t.clusters[0].branch];
  const Branch& young = t.branches[t.clusters[arm].branch];
  EXPECT_EQ(elder.death, -1);
  EXPECT_EQ(young.birth, 4);
  EXPECT_EQ(young.death, 8);
  EXPECT_EQ(young.parent, t.clusters[0].branch);
  // Born lower wins over bigger; the elder is the only branch alive.
  EXPECT_EQ(find_main(t), t.clusters[0].branch);
}

// A column of rings at the origin (slices 0-39, 5 mm apart) and a piece (slices 10-20)
// whose rings are `apart` mm from the column's.
Points column_and_piece(double apart) {
  Points p;
  for (int k = 0; k < 40; ++k) add_ring(p, 0, 0, 20, 5.0 * k, 32);
  for (int k = 10; k <= 20; ++k) add_ring(p, 40 + apart, 0, 20, 5.0 * k, 32);
  return p;
}

TEST(SegmentTree, APieceThatNeverJoinsIsBridgedToTheClusterJustAboveIt) {
  // 40 mm from the column: never linked at a 24 mm gap, within 3 gaps above its top.
  const Points p = column_and_piece(40);
  const Slicing s = make_slices(p, 0);
  Tree t = build_clusters(p, s, 24);
  sweep(t);
  ASSERT_EQ(t.branches.size(), 2u);
  const int main_branch = find_main(t);
  const int piece = 1 - main_branch;
  EXPECT_EQ(t.branches[piece].death, -1);
  EXPECT_EQ(t.branches[piece].top, 20);
  EXPECT_TRUE(bridge(t, main_branch, s.step));
  sweep(t);
  EXPECT_EQ(t.branches[piece].death, 21);
  EXPECT_EQ(t.branches[piece].parent, main_branch);
  // build_tree does the same in one call.
  const Tree built = build_tree(p, s, 24);
  EXPECT_EQ(built.branches[piece].death, 21);
}

TEST(SegmentTree, APieceFurtherThanThreeGapsStaysApart) {
  const Points p = column_and_piece(80);  // over 3 x 24 mm
  const Slicing s = make_slices(p, 0);
  Tree t = build_clusters(p, s, 24);
  sweep(t);
  EXPECT_FALSE(bridge(t, find_main(t), s.step));
  for (const Branch& b : t.branches) EXPECT_EQ(b.death, -1);
}

// ---- 5. Refinement ---------------------------------------------------------------------

// The split of the younger of the two legs of `p` (5 mm slices, g = 24 mm, the tree merging
// them at slice 10), climbing at most `max_mm`; `check` sees the parts first. `height` 0:
// by the line (an armpit's climb); else a crotch's of a body that tall.
template <class Check>
Split split_of_two_legs(const Points& p, double max_mm, Check&& check, double height = 0) {
  const Slicing s = make_slices(p, 0);
  const Tree t = build_tree(p, s, 24);
  EXPECT_EQ(t.branches.size(), 2u);
  const int main_branch = find_main(t);
  const int leg = 1 - main_branch;
  EXPECT_EQ(t.branches[leg].death, 10);
  const Parts parts = resolve_parts(p, s, t, {main_branch, leg, {-1, -1}});
  check(parts, leg);
  return refine_split(parts, leg, max_mm, 1e9, height);
}

TEST(SegmentRefine, TheCrotchClimbsUntilSkinShowsOnTheLine) {
  // Two legs (rings of radius 50, the left one denser) 40 mm apart in slices 0-9 and
  // 20 mm apart in slices 10-14: the tree merges them at slice 10 (a 24 mm gap), but no
  // point lies on the line between them and the gap across it is over 0.75 g, so the
  // climb goes on. From slice 15 a hip ring (radius 110) has points on the line.
  Points p;
  for (int k = 0; k < 30; ++k) {
    const double z = 5.0 * k;
    if (k < 15) {
      const double x = k < 10 ? 70 : 60;
      add_ring(p, x, 0, 50, z, 72);
      add_ring(p, -x, 0, 50, z, 64);
    } else {
      add_ring(p, 0, 0, 110, z, 128);
    }
  }
  const Split split = split_of_two_legs(p, 80, [](const Parts& parts, int leg) {
    // The leg's end is its lowest ring's centre, the head top the highest ring's.
    const End foot = lowest_end(parts, leg);
    EXPECT_EQ(foot.slice, 0);
    EXPECT_NEAR(foot.point.x(), -70, 1e-9);
    EXPECT_EQ(head_top(parts).slice, 29);
  });
  EXPECT_EQ(split.slice0, 9);
  EXPECT_EQ(split.slice, 14);
  EXPECT_EQ(split.line_point.size(), 5u);
  EXPECT_NEAR(split.axis.x(), -1, 1e-9);  // from the denser (elder, +x) leg to the other
  EXPECT_NEAR(split.point.x(), 0, 1e-3);
  EXPECT_DOUBLE_EQ(split.point.z(), 70.0);
}

// Two legs (rings of radius 50, the left one denser) 40 mm apart in slices 0-9, then
// closing from `gap10` mm in slice 10 to `gap19` in slice 19 (within 10 mm below the true
// crotch, thighs 10-20 mm apart: issue 13), and a hip ring (radius 110) from slice 20.
Split split_of_closing_legs(double gap10, double gap19, const std::vector<int>& stray_slices = {},
                            const Eigen::Vector2d& stray = {0, 0}) {
  Points p;
  for (int k = 0; k < 30; ++k) {
    const double z = 5.0 * k;
    if (k < 20) {
      const double gap = k < 10 ? 40 : gap10 + (gap19 - gap10) * (k - 10) / 9.0;
      const double x = 50 + gap / 2;
      add_ring(p, x, 0, 50, z, 72);
      add_ring(p, -x, 0, 50, z, 64);
    } else {
      add_ring(p, 0, 0, 110, z, 128);
    }
    if (std::count(stray_slices.begin(), stray_slices.end(), k))
      p.emplace_back(stray.x(), stray.y(), z);
  }
  return split_of_two_legs(p, 150, [](const Parts&, int) {});
}

TEST(SegmentRefine, LegsCloserThanTheTreeGapAreFollowedUpToTheHip) {
  // Before issue 13 a point within g / 3 of the line, or a pair across it closer than
  // 0.75 g, ended the climb: legs 10 mm apart (points 5 mm from the line) stopped it at
  // once. Now the tests are relative to the gap as it has been.
  const Split split = split_of_closing_legs(22, 10);
  EXPECT_EQ(split.slice0, 9);
  EXPECT_EQ(split.slice, 19);
  EXPECT_EQ(split.line_point.size(), 10u);
  EXPECT_NEAR(split.point.x(), 0, 1e-3);
}

TEST(SegmentRefine, AStrayPointInTheGapDoesNotEndTheClimb) {
  // An outlier on the line in slice 13 of a 20 mm gap: one slice alone is not the skin
  // that bridges the legs (before, the climb ended at slice 12).
  const Split split = split_of_closing_legs(20, 20, {13});
  EXPECT_EQ(split.slice, 19);
  EXPECT_EQ(split.line_point.size(), 10u);
  // Points on the line in two slices in a row are: the climb ends below the first.
  const Split met = split_of_closing_legs(20, 20, {13, 14});
  EXPECT_EQ(met.slice, 12);
  EXPECT_EQ(met.line_point.size(), 3u);
}

// Two legs (rings of radius 50, the +x one denser) 40 mm apart in slices 0-9, 20 mm apart
// in 10-19 with the line between them turning `turn_deg` per slice from slice 10, and a
// hip ring (radius 110) from slice 20. The young leg is the -x one; its centre in slice k.
Eigen::Vector2d young_centre(int k, double turn_deg) {
  const double a = std::max(0, k - 9) * turn_deg * kPi / 180, r = k < 10 ? 70 : 60;
  return {-r * std::cos(a), -r * std::sin(a)};
}
Points turning_legs(double turn_deg) {
  Points p;
  for (int k = 0; k < 30; ++k) {
    const double z = 5.0 * k;
    if (k < 20) {
      const Eigen::Vector2d c = young_centre(k, turn_deg);
      add_ring(p, -c.x(), -c.y(), 50, z, 72);
      add_ring(p, c.x(), c.y(), 50, z, 64);
    } else {
      add_ring(p, 0, 0, 110, z, 128);
    }
  }
  return p;
}

// Issue 13 point 3: a crotch's climb follows each leg's points, so that a gap turning with
// height is followed up to where the legs are one outline (the hip ring), and the climbed
// slices' points go to the leg they belong to. The line (an armpit's climb) ends low there:
// at 6 degrees a slice a thigh crosses it within 4 slices.
TEST(SegmentRefine, TheCrotchFollowsEachLegsPointsUpToOneOutline) {
  for (const double turn : {0.0, 6.0}) {
    SCOPED_TRACE(turn);
    const Points p = turning_legs(turn);
    const Split split = split_of_two_legs(
        p, 150, [](const Parts&, int) {}, 1700);
    EXPECT_EQ(split.slice0, 9);
    EXPECT_EQ(split.slice, 19);
    ASSERT_EQ(split.young_points.size(), 10u);
    EXPECT_TRUE(split.line_point.empty());
    // Tree indices back to the input points: every young point is on the young ring.
    const Slicing s = make_slices(p, 0);
    const Tree t = build_tree(p, s, 24);
    for (std::size_t j = 0; j < split.young_points.size(); ++j) {
      const Eigen::Vector2d c = young_centre(10 + static_cast<int>(j), turn);
      EXPECT_EQ(split.young_points[j].size(), 64u) << j;
      for (int i : split.young_points[j]) EXPECT_NEAR((t.pt(i) - c).norm(), 50, 1e-3) << j;
    }
    EXPECT_NEAR(split.point.z(), 95.0, 1e-9);
  }
  EXPECT_LT(split_of_two_legs(turning_legs(6), 150, [](const Parts&, int) {}).slice, 14);
}

// ---- The limbs, facing and labels of a stick figure ----------------------------------

// Points on a square grid of spacing d within radius r about (cx, cy), at height z.
void add_disc(Points& p, double cx, double cy, double r, double z, double d = 10) {
  const int n = static_cast<int>(std::floor(r / d));
  for (int i = -n; i <= n; ++i) {
    for (int j = -n; j <= n; ++j) {
      if (std::hypot(i * d, j * d) <= r + 1e-9) p.emplace_back(cx + i * d, cy + j * d, z);
    }
  }
}

// A 1.7 m figure of filled discs, 10 mm slices, facing -Y: legs (radius 60, x = -+leg_x,
// the left one denser) up to 790 mm, feet reaching foot_y forward in the lowest 60 mm;
// a torso (radius 150) above; arms (radius 40, x = -+250) from 700 mm up to arm_join;
// shoulders (radius 210, meeting the arms) from arm_join to 1390 mm; a head (80) above.
struct Figure {
  double leg_x = 100;
  double foot_y = -40;
  int arm_join = 130;  // slice
  bool left_arm = true, right_arm = true;
  int crotch = 80;  // slice: the legs below it
};
constexpr double kFigureGap = 20;

Points stick_figure(const Figure& f) {
  Points p;
  for (int k = 0; k < 170; ++k) {
    const double z = 10.0 * k;
    if (k < f.crotch) {
      const double y = k < 6 ? f.foot_y : 0;
      add_disc(p, f.leg_x, y, 60, z, 9);
      add_disc(p, -f.leg_x, y, 60, z);
    } else {
      add_disc(p, 0, 0, k < f.arm_join ? 150 : k < 140 ? 210 : 80, z);
    }
    if (k >= 70 && k < f.arm_join) {
      if (f.left_arm) add_disc(p, 250, 0, 40, z);
      if (f.right_arm) add_disc(p, -250, 0, 40, z);
    }
  }
  return p;
}

LimbSearch limbs_of(const Points& p) {
  const Slicing s = make_slices(p, 0);
  return find_limbs(build_tree(p, s, kFigureGap), s, p.size(), {1700, 600});
}

TEST(SegmentLimbs, AStickFigureHasTwoLegsAndTwoArms) {
  const Points p = stick_figure({});
  const Slicing s = make_slices(p, 0);
  ASSERT_DOUBLE_EQ(s.step, 10.0);
  const Tree t = build_tree(p, s, kFigureGap);
  const LimbSearch found = find_limbs(t, s, p.size(), {1700, 600});
  ASSERT_FALSE(found.failure) << found.failure->message;
  const Limbs& l = found.limbs;
  EXPECT_EQ(t.branches[l.main].death, -1);
  EXPECT_EQ(t.branches[l.leg].death, 80);  // the crotch: the legs merge in slice 80
  EXPECT_EQ(t.branches[l.leg].birth, 0);
  for (int a : l.arms) {
    EXPECT_EQ(t.branches[a].birth, 70);
    EXPECT_EQ(t.branches[a].death, 130);
  }
  // The elder leg is the denser one, at +x.
  for (int c = t.slice_first_cluster[0]; c < t.slice_first_cluster[1]; ++c)
    EXPECT_EQ(t.clusters[c].branch == l.main, t.clusters[c].centroid.x() > 0);
}

TEST(SegmentLimbs, EachWayTheTreeIsNotAHumansHasItsMessage) {
  const LimbSearch together = limbs_of(stick_figure({.leg_x = 62}));  // legs 4 mm apart
  ASSERT_TRUE(together.failure);
  EXPECT_EQ(together.failure->message.rfind("crotch not found: the legs are not apart (a single "
                                            "branch rises from the floor",
                                            0),
            0u)
      << together.failure->message;
  EXPECT_FALSE(together.failure->retry);

  const LimbSearch one_arm = limbs_of(stick_figure({.right_arm = false}));
  ASSERT_TRUE(one_arm.failure);
  EXPECT_EQ(one_arm.failure->message.rfind("armpits not found: only one arm leaves the torso", 0),
            0u)
      << one_arm.failure->message;

  // Arms that merge with the torso in slice 100 (apart up to 990 mm, 58% of the height).
  const LimbSearch low = limbs_of(stick_figure({.arm_join = 100}));
  ASSERT_TRUE(low.failure);
  EXPECT_EQ(low.failure->message,
            "armpits not found: an arm joins the torso at z 990 mm, 58% of the height (armpits "
            "are at 62%-83%): the arm touches the torso below the armpit");
  EXPECT_FALSE(low.failure->retry);
}

// The checks before the arms' (find_limbs: separate_parts, check_crotch), each with its
// message and whether a wider gap may mend it.
TEST(SegmentLimbs, TwoPartsApartOrLegsApartAboveTheCrotchFail) {
  // Two figures 3 m apart: two big branches that never join, both from the floor.
  Points two = stick_figure({});
  for (const Eigen::Vector3d& q : stick_figure({})) two.emplace_back(q.x() + 3000, q.y(), q.z());
  const LimbSearch apart = limbs_of(two);
  ASSERT_TRUE(apart.failure);
  EXPECT_EQ(apart.failure->message,
            "not a standing human: 2 separate parts that never join (z 0 mm to 1690 mm, z 0 mm "
            "to 1690 mm): only the legs scanned?");
  EXPECT_TRUE(apart.failure->retry);

  // Legs apart up to slice 120: they join at 1190 mm, 70% of the 170 slices.
  const LimbSearch high = limbs_of(stick_figure({.crotch = 120}));
  ASSERT_TRUE(high.failure);
  EXPECT_EQ(high.failure->message,
            "crotch not found: the legs join at z 1190 mm, 70% of the height (a crotch is at "
            "30%-65%): the legs are not apart up to the crotch");
  EXPECT_TRUE(high.failure->retry);
}

TEST(SegmentLabels, TheStickFigureIsCutAtItsCrotchAndArmpits) {
  for (double foot_y : {-40.0, 40.0, 0.0}) {
    SCOPED_TRACE("feet at y " + std::to_string(foot_y));
    const Points p = stick_figure({.foot_y = foot_y});
    const Slicing s = make_slices(p, 0);
    const Tree t = build_tree(p, s, kFigureGap);
    const LimbSearch found = find_limbs(t, s, p.size(), {1700, 600});
    ASSERT_FALSE(found.failure) << found.failure->message;
    const Parts parts = resolve_parts(p, s, t, found.limbs);
    const Facing facing = find_facing(parts, 1700);
    // The feet tell the way it faces; without them, -Y by convention.
    EXPECT_EQ(facing.found, foot_y != 0);
    EXPECT_NEAR(facing.forward.y(), foot_y > 0 ? 1 : -1, 1e-9);
    EXPECT_NEAR(facing.forward.x(), 0, 1e-9);
    const Cuts cuts = refine_cuts(parts, facing, 1700);
    EXPECT_EQ(cuts.crotch.slice, 79);  // the torso covers the line at once: no climb
    EXPECT_EQ(cuts.left_armpit.slice, 129);
    EXPECT_EQ(cuts.right_armpit.slice, 129);
    EXPECT_EQ(cuts.torso_top, 129);
    EXPECT_EQ(lowest_end(parts, cuts.left_arm).slice, 70);
    // Left is +x when facing -Y, -x when facing +Y.
    const double left = facing.forward.y() < 0 ? 1 : -1;
    const Labels labels = label_points(parts, cuts);
    ASSERT_EQ(labels.label.size(), p.size());
    std::size_t wrong = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double x = p[i].x() * left;
      const double z = p[i].z();
      const Segment want = z >= 1300           ? Segment::kHead  // with the shoulders
                           : std::abs(x) > 200 ? (x > 0 ? Segment::kLeftArm : Segment::kRightArm)
                           : z < 800           ? (x > 0 ? Segment::kLeftLeg : Segment::kRightLeg)
                                               : Segment::kTorso;
      if (labels.label[i] != want) ++wrong;
    }
    EXPECT_EQ(wrong, 0u);
    EXPECT_EQ(labels.range[index_of(Segment::kLeftLeg)].last, 79);
    EXPECT_EQ(labels.range[index_of(Segment::kTorso)].first, 80);
    EXPECT_EQ(labels.range[index_of(Segment::kRightArm)].first, 70);
    EXPECT_EQ(labels.range[index_of(Segment::kHead)].first, 130);
    EXPECT_EQ(labels.range[index_of(Segment::kHead)].last, 169);
  }
}

}  // namespace
}  // namespace bodyskin::segment_steps
