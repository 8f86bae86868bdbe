// The join stage on the synthetic body's fields (tests/synthetic_body.h): one closed quad
// mesh of genus 0 with the topology body_mesh.h describes (the seams, their extraordinary
// vertices, the poles), its rows on the fields' surfaces, outward-facing.
#include "join/body_mesh.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <utility>

#include "synthetic_body.h"

namespace bodyskin {
namespace {

const BodyMesh& joined() {
  static const BodyMesh m = [] {
    const auto b = test::synthetic_body();
    auto f = build_fields(b.body, b.seg);
    if (!f.ok()) throw std::runtime_error(f.error().message);
    auto j = build_body_mesh(*f);
    if (!j.ok()) throw std::runtime_error(j.error().message);
    return std::move(*j);
  }();
  return m;
}

// The mesh's edges (pole quads have one collapsed side) and, per edge, its quads.
std::map<std::pair<int, int>, int> edge_uses(const QuadMesh& m) {
  std::map<std::pair<int, int>, int> uses;
  for (const auto& q : m.quads) {
    for (int k = 0; k < 4; ++k) {
      const int a = q[k], b = q[(k + 1) % 4];
      if (a != b) ++uses[{std::min(a, b), std::max(a, b)}];
    }
  }
  return uses;
}

TEST(BodyMesh, IsOneClosedSurfaceOfGenusZero) {
  const QuadMesh& m = joined().mesh;
  ASSERT_FALSE(m.quads.empty());
  EXPECT_EQ(m.quads.size(), m.quad_segment.size());
  const auto uses = edge_uses(m);
  for (const auto& [e, n] : uses) ASSERT_EQ(n, 2) << "edge " << e.first << "-" << e.second;
  std::set<int> used;
  for (const auto& q : m.quads) used.insert(q.begin(), q.end());
  const long v = static_cast<long>(used.size()), e = static_cast<long>(uses.size());
  const long f = static_cast<long>(m.quads.size());
  EXPECT_EQ(v - e + f, 2);  // a sphere
}

TEST(BodyMesh, SeamsPolesAndExtraordinaryVerticesAreWhereTheHeaderSays) {
  const BodyMesh& bm = joined();
  const QuadMesh& m = bm.mesh;
  std::map<int, int> valence;
  for (const auto& [e, n] : edge_uses(m)) ++valence[e.first], ++valence[e.second];
  std::set<int> poles;
  for (const auto& q : m.quads)
    if (q[0] == q[1]) poles.insert(q[0]);
  EXPECT_EQ(poles.size(), 5u);  // two soles, two hand tips, the crown
  int six = 0, other = 0;
  for (const auto& [v, n] : valence) {
    if (poles.count(v)) continue;
    if (n == 6)
      ++six;
    else if (n != 4)
      ++other;
  }
  EXPECT_EQ(six, 6);  // the ends of the crotch seam and of both armpit seams
  EXPECT_EQ(other, 0);
  // The crotch seam is the legs' shared inner arc, a cusp; the column counts follow from the
  // seams (body_mesh.cpp): the torso takes both legs' outer arcs, the head and shoulders the
  // torso's top row with each armpit arc replaced by its arm's outer arc.
  EXPECT_EQ(static_cast<int>(m.cusp_edges.size()), bm.crotch_seam_edges);
  const auto cols = [&](Segment s) { return bm.grid[index_of(s)].columns; };
  const int kc = bm.crotch_seam_edges, ka = bm.armpit_seam_edges;
  EXPECT_EQ(cols(Segment::kLeftLeg), cols(Segment::kRightLeg));
  EXPECT_EQ(cols(Segment::kLeftArm), cols(Segment::kRightArm));
  EXPECT_EQ(cols(Segment::kTorso), 2 * (cols(Segment::kLeftLeg) - kc));
  EXPECT_EQ(cols(Segment::kHead), cols(Segment::kTorso) + 2 * cols(Segment::kLeftArm) - 4 * ka);
  for (Segment s : kAllSegments) EXPECT_GE(bm.grid[index_of(s)].rows, 4) << to_string(s);
}

TEST(BodyMesh, RowsLieOnTheTubesAndTheQuadsFaceOutward) {
  const BodyMesh& bm = joined();
  const QuadMesh& m = bm.mesh;
  // Away from the joins and poles each vertex is on its tube's section (the fields are
  // exact on noise-free cylinders up to their sector medians and smoothing).
  double worst_leg = 0, worst_torso = 0;
  for (std::size_t q = 0; q < m.quads.size(); ++q) {
    for (int v : m.quads[q]) {
      const Eigen::Vector3d& p = m.vertices[v];
      const Segment s = m.quad_segment[q];
      if ((s == Segment::kLeftLeg || s == Segment::kRightLeg) && p.z() > 100 && p.z() < 700) {
        const double cx = s == Segment::kLeftLeg ? test::kSynthLegX : -test::kSynthLegX;
        worst_leg =
            std::max(worst_leg, std::abs(std::hypot(p.x() - cx, p.y()) - test::kSynthLegRadius));
      }
      if (s == Segment::kTorso && p.z() > 900 && p.z() < 1200) {
        const double e = std::hypot(p.x() / test::kSynthTorsoA, p.y() / test::kSynthTorsoB);
        worst_torso = std::max(worst_torso, std::abs(e - 1) * test::kSynthTorsoB);
      }
    }
  }
  EXPECT_LT(worst_leg, 1.0);
  EXPECT_LT(worst_torso, 2.0);
  // Outward: the enclosed volume of the quads (split into triangles) is positive and that
  // of the cylinders within a few per cent (the flat caps at the soles, hand tips and crown
  // stand a little inside the open tubes' ends).
  double vol = 0;
  for (const auto& q : m.quads) {
    const Eigen::Vector3d &a = m.vertices[q[0]], &b = m.vertices[q[1]], &c = m.vertices[q[2]],
                          &d = m.vertices[q[3]];
    vol += a.dot(b.cross(c)) / 6 + a.dot(c.cross(d)) / 6;
  }
  const double pi = std::numbers::pi;
  const double truth = 2 * pi * 60 * 60 * 800 + pi * 170 * 110 * 500 + 2 * pi * 40 * 40 * 600 +
                       pi * 270 * 110 * 150 + pi * 80 * 80 * 250;
  EXPECT_GT(vol, 0);
  EXPECT_NEAR(vol, truth, 0.05 * truth);
}

}  // namespace
}  // namespace bodyskin
