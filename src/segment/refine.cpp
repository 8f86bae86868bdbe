// Step 5 of segment_body: refinement of the crotch and the armpits. Two limbs merge in the
// tree as soon as they come closer than g, some way below where their surfaces meet (the
// thighs close at ~0.5 mm per mm of height). From the slice where the tree merged them we
// go up while the merged cluster still shows nothing on the line that separated the two
// (the perpendicular bisector of their closest pair, followed from slice to slice): once
// the surfaces have met, the skin that bridges them (the perineum, the armpit's web) is
// seen from the front and back heads right on that line. A point within
// kMidlineFraction * g of the line ends the climb; the last slice without one is the
// crotch (armpit), and the points of the climbed slices are split between the two limbs
// by the line (label_points).
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "segment/segment_steps.h"

namespace bodyskin::segment_steps {
namespace {

// A point this close to the separating line (times g) ends the climb; the climb looks
// at points within kRefineRadius limb radii (at least kRefineMinRadiusGaps * g) of the
// line, and along it within kRefineAlong times the younger limb's half-depth (plus g)
// of the gap (the skin that bridges two thighs lies within their depth, the flat bottom
// of a torso a little beyond), and goes at most kRefineMaxMm up.
constexpr double kMidlineFraction = 1.0 / 3.0;
// ... and so does a closest pair across the line shorter than this times g (the
// heads' rays straddle the body's midline, so the bridging skin may show as two
// points a little either side of the line rather than one on it).
constexpr double kClosedGap = 0.75;
constexpr double kRefineRadius = 1.5;
constexpr double kRefineMinRadiusGaps = 2.0;
constexpr double kRefineAlong = 3.0;
constexpr double kRefineMaxMm = 80.0;

}  // namespace

Eigen::Vector2d centroid2(const Tree& t, const std::vector<int>& v) {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (int i : v) c += t.pt(i);
  return v.empty() ? c : Eigen::Vector2d(c / static_cast<double>(v.size()));
}

Split refine_split(const Parts& parts, int young) {
  const Tree& t = parts.tree;
  const Slicing& sl = parts.slicing;
  const int main_branch = parts.limbs.main;
  const double g = t.gap;
  const int top = sl.count - 1;
  const int refine_slices = std::max(1, static_cast<int>(std::ceil(kRefineMaxMm / sl.step)));
  Split s;
  s.slice0 = s.slice = t.branches[young].death - 1;
  // The tree may have skipped empty slices: start from the last slice with both.
  std::vector<int> a = parts.slice_points(s.slice, young),
                   b = parts.slice_points(s.slice, main_branch);
  while ((a.empty() || b.empty()) && s.slice > 0) {
    --s.slice;
    a = parts.slice_points(s.slice, young);
    b = parts.slice_points(s.slice, main_branch);
  }
  s.slice0 = s.slice;
  const Pair pr = closest_pair(t, a.begin(), a.end(), b.begin(), b.end());
  if (pr.a < 0) {
    s.axis = {1, 0};
    s.point = Eigen::Vector3d(0, 0, sl.z(s.slice));
    return s;
  }
  const Eigen::Vector2d ca = centroid2(t, a);
  s.axis = unit2(ca - centroid2(t, b));
  const Eigen::Vector2d along(-s.axis.y(), s.axis.x());
  double depth = 0, radius = 0;
  for (int i : a) {
    depth = std::max(depth, std::abs((t.pt(i) - ca).dot(along)));
    radius += (t.pt(i) - ca).norm();
  }
  radius /= static_cast<double>(a.size());
  s.along = kRefineAlong * depth + g;
  s.across = std::max(kRefineRadius * radius, kRefineMinRadiusGaps * g);
  s.point = Eigen::Vector3d(0.5 * (parts.point(pr.a) + parts.point(pr.b)));
  Eigen::Vector2d m = s.point.head<2>();
  const double eps = kMidlineFraction * g;
  for (int k = s.slice + 1; k <= std::min(top, s.slice0 + refine_slices); ++k) {
    std::vector<int> pos, neg;
    bool on_line = false;
    for (int i : parts.slice_points(k, main_branch)) {
      const Eigen::Vector2d d = t.pt(i) - m;
      const double side = d.dot(s.axis);
      if (std::abs(d.dot(along)) > s.along || std::abs(side) > s.across) continue;
      if (std::abs(side) < eps) on_line = true;
      (side > 0 ? pos : neg).push_back(i);
    }
    if (on_line || pos.empty() || neg.empty()) break;
    const Pair q = closest_pair(t, pos.begin(), pos.end(), neg.begin(), neg.end());
    if (q.d2 < kClosedGap * kClosedGap * g * g) break;
    s.line_point.push_back(m);  // the line that split slice k
    // Follow the gap sideways only: along the line it stays where the limbs met.
    m += (0.5 * (t.pt(q.a) + t.pt(q.b)) - m).dot(s.axis) * s.axis;
    s.point = Eigen::Vector3d(m.x(), m.y(), sl.z(k));
    s.slice = k;
  }
  return s;
}

Cuts refine_cuts(const Parts& parts, const Facing& facing) {
  const Limbs& limbs = parts.limbs;
  Cuts c;
  c.crotch = refine_split(parts, limbs.leg);
  Split split0 = refine_split(parts, limbs.arms[0]);
  Split split1 = refine_split(parts, limbs.arms[1]);
  c.left_arm = facing.arm0_left ? limbs.arms[0] : limbs.arms[1];
  c.right_arm = facing.arm0_left ? limbs.arms[1] : limbs.arms[0];
  c.left_armpit = std::move(facing.arm0_left ? split0 : split1);
  c.right_armpit = std::move(facing.arm0_left ? split1 : split0);
  c.main_leg = facing.main_left ? Segment::kLeftLeg : Segment::kRightLeg;
  c.other_leg = facing.main_left ? Segment::kRightLeg : Segment::kLeftLeg;
  c.torso_top = std::min(c.left_armpit.slice, c.right_armpit.slice);
  return c;
}

}  // namespace bodyskin::segment_steps
