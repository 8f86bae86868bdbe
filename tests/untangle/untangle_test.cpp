// The untangle stage on a closed quad mesh with a fold made on purpose: the crossings are
// found, smoothed away where they are, and nothing else moves.
#include "untangle/untangle.h"

#include <gtest/gtest.h>

#include "quad_meshes.h"

namespace bodyskin {
namespace {

using Vec3 = Eigen::Vector3d;

using test::at;
using test::folded_sphere;

struct Untangled {
  QuadMesh mesh;
  PatchResult patches;
  SurfaceCrossings crossings;
  UntangleStats stats;
};

// The fixtures' folds are a large share of a small sphere's area (their unfolding changes
// it by about 1 %): the tests lift the area budget, but the one that tests it.
UntangleOptions unlimited() {
  UntangleOptions o;
  o.max_area_change = 1;
  return o;
}

Untangled run(QuadMesh m, const UntangleOptions& o = unlimited()) {
  Untangled r;
  auto p = build_patches(m);
  EXPECT_TRUE(p.ok());
  r.patches = std::move(*p);
  auto st = untangle(m, r.patches, r.crossings, o);
  EXPECT_TRUE(st.ok()) << st.error().message;
  r.stats = *st;
  r.mesh = std::move(m);
  return r;
}

TEST(Untangle, ASurfaceThatDoesNotCrossItselfIsLeftAlone) {
  const QuadMesh m = test::uv_sphere(test::kFoldColumns, test::kFoldRows, test::kFoldAxes);
  const Untangled r = run(m);
  EXPECT_EQ(r.stats.patches_before, 0);
  EXPECT_EQ(r.stats.rounds, 0);
  EXPECT_EQ(r.stats.moved_vertices, 0);
  EXPECT_TRUE(r.crossings.patches.empty());
  EXPECT_EQ(r.mesh.vertices, m.vertices);
}

TEST(Untangle, AFoldIsSmoothedAwayWhereItIsAndNowhereElse) {
  const QuadMesh m = folded_sphere();
  const Untangled r = run(m);
  ASSERT_GT(r.stats.patches_before, 0);  // the fold crosses
  EXPECT_GT(r.stats.rounds, 0);
  EXPECT_TRUE(r.crossings.patches.empty()) << r.crossings.patches.size() << " patches cross";
  EXPECT_EQ(r.crossings.triangle_pairs, 0);
  // What moved is near the fold: within 160 mm of the pushed vertex (under three of this
  // sphere's 63 mm edges), the rest exactly as it was.
  EXPECT_GT(r.stats.moved_vertices, 0);
  const Vec3& fold = m.vertices[at(test::kFoldRows / 2, 0)];
  for (std::size_t v = 0; v < m.vertices.size(); ++v) {
    if (r.mesh.vertices[v] == m.vertices[v]) continue;
    EXPECT_LT((m.vertices[v] - fold).norm(), 4 * 40.0) << "vertex " << v;
  }
  // The patches are those of the moved mesh.
  auto again = build_patches(r.mesh);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->surface.patches[0].cp, r.patches.surface.patches[0].cp);
}

// The folded sphere and a second sphere run into its other side (a hand in a thigh): the
// fold is smoothed away, the overlap stays.
QuadMesh folded_and_overlapped() {
  QuadMesh m = folded_sphere();
  const QuadMesh other = test::uv_sphere(test::kFoldColumns, test::kFoldRows, test::kFoldAxes);
  const int offset = static_cast<int>(m.vertices.size());
  for (const Vec3& v : other.vertices) m.vertices.push_back(v + Vec3(-150, 0, 0));
  for (auto q : other.quads) {
    for (int& c : q) c += offset;
    m.quads.push_back(q);
  }
  m.quad_segment.resize(m.quads.size(), Segment::kHead);
  return m;
}

// The last check is incremental (only what changed is checked again); it gives what a
// check of the whole surface gives.
TEST(Untangle, TheCrossingsLeftAreThoseOfTheWholeSurface) {
  for (const int rounds : {1, 2, 6}) {
    UntangleOptions o = unlimited();
    o.max_rounds = rounds;
    const Untangled r = run(folded_and_overlapped(), o);
    ASSERT_GT(r.stats.rounds, 0);
    ASSERT_GT(r.stats.moved_vertices, 0);
    const SurfaceCrossings whole = surface_crossings(r.patches.surface);
    EXPECT_FALSE(whole.patches.empty());  // the overlap
    EXPECT_LT(whole.patches.size(), static_cast<std::size_t>(r.stats.patches_before));
    EXPECT_EQ(r.crossings.pairs, whole.pairs) << rounds;
    EXPECT_EQ(r.crossings.patches, whole.patches) << rounds;
    EXPECT_EQ(r.crossings.triangle_pairs, whole.triangle_pairs) << rounds;
    EXPECT_EQ(r.crossings.middles, whole.middles) << rounds;
  }
}

// A round that changes the area more than max_area_change allows is undone, and the
// rounds end: the default budget (0.2 %) keeps this fold.
TEST(Untangle, ARoundOverTheAreaBudgetIsUndone) {
  const QuadMesh m = folded_sphere();
  const Untangled r = run(m, UntangleOptions{});
  EXPECT_TRUE(r.stats.area_limited);
  EXPECT_EQ(r.stats.moved_vertices, 0);
  EXPECT_EQ(r.mesh.vertices, m.vertices);
  EXPECT_EQ(static_cast<int>(r.crossings.patches.size()), r.stats.patches_before);
  const Untangled free = run(m);
  EXPECT_FALSE(free.stats.area_limited);
  EXPECT_TRUE(free.crossings.patches.empty());
}

TEST(Untangle, DisabledItReportsTheCrossingsAndMovesNothing) {
  const QuadMesh m = folded_sphere();
  UntangleOptions o = unlimited();
  o.enabled = false;
  const Untangled r = run(m, o);
  EXPECT_GT(r.stats.patches_before, 0);
  EXPECT_EQ(static_cast<int>(r.crossings.patches.size()), r.stats.patches_before);
  EXPECT_EQ(r.crossings.triangle_pairs, r.stats.triangle_pairs_before);
  EXPECT_EQ(r.stats.rounds, 0);
  EXPECT_EQ(r.mesh.vertices, m.vertices);
}

// The local check (measure/crossings.h) sees the fold among the patches around it as the
// whole surface's check does, and nothing among patches away from it.
TEST(Untangle, TheLocalCheckFindsWhatTheWholeCheckFinds) {
  const QuadMesh m = folded_sphere();
  auto p = build_patches(m);
  ASSERT_TRUE(p.ok());
  const SurfaceCrossings all = surface_crossings(p->surface);
  ASSERT_FALSE(all.patches.empty());
  std::vector<int> every(p->surface.patches.size());
  for (std::size_t q = 0; q < every.size(); ++q) every[q] = static_cast<int>(q);
  const SurfaceCrossings local = surface_crossings(p->surface, every);
  EXPECT_EQ(local.patches, all.patches);
  EXPECT_EQ(local.triangle_pairs, all.triangle_pairs);
  std::vector<int> away;  // the southern half: rows 0-2, far below the fold
  for (std::size_t q = 0; q < m.quads.size(); ++q) {
    bool south = true;
    for (const int v : m.quads[q]) south = south && m.vertices[v].z() < -40;
    if (south) away.push_back(static_cast<int>(q));
  }
  ASSERT_FALSE(away.empty());
  EXPECT_TRUE(surface_crossings(p->surface, away).patches.empty());
}

}  // namespace
}  // namespace bodyskin
