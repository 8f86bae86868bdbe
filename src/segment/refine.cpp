// Step 5 of segment_body: refinement of the crotch and the armpits. Two limbs merge in the
// tree as soon as they come closer than g, some way below where their surfaces meet (the
// thighs close at ~0.5 mm per mm of height; thighs 10-20 mm apart, closer than g, merge
// 100-300 mm below the crotch; arms hanging 10-15 mm from the torso ~100 mm below the
// armpit). From the slice where the tree merged them we go up while the merged cluster
// still shows two limbs, and the last slice apart is the crotch (armpit).
//
// Where the scan resolves the limbs (g under kHullGapShare of the height; follow_labels):
// each point of a merged slice goes to the limb of its nearest point in the slice below,
// and the climb ends where the two sets are one outline (their convex hull no larger than
// their own hulls together, give or take the sliver between them) or touch. On ring scans
// of thighs 10-20 mm apart the inner thighs are hardly seen (their closest points 16-30 mm
// apart, like the points of one outline), so no distance tells the crotch; the outline does.
//
// Elsewhere (bodies small against the scan's spacing): the line that separated the two
// (the perpendicular bisector of their closest pair, followed from slice to slice
// sideways). Once the surfaces have met, the skin that bridges them (the perineum, the
// armpit's web) is seen from the front and back heads right on that line. A point near
// the line (within kMidlineFraction * g, or less where the gap is narrower than g) or a
// closest pair across it much shorter than the gap has been ends the climb (in a gap
// narrower than g, when the next slice confirms it). The points of the climbed slices are
// split between the two limbs by the line, or by the sets followed (label_points). The line
// is straight: where the gap runs obliquely to it a limb's own surface comes near it and
// the climb ends low.
#include <algorithm>
#include <cmath>
#include <limits>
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
// Where two limbs are closer than g (thighs 10-20 mm apart), the tree merges them far
// below where they meet, and a gap narrower than g must still count as open: a point on the
// line is one nearer than the gap's recent clearance (below) less kNoiseMarginMm, a closed
// gap a closest pair shorter than the narrowest so far less twice that (at least
// kClosedNarrowest of it), each at most the g-relative test above. Thighs 10 mm apart have
// points 4-6 mm from the line, the skin that bridges them one within 1-2 mm (1 mm range
// noise). On the 68 ring scans of tools/crotch-sweep.sh (the four bodies posed 10-37 mm
// apart) the crotch came within 25 mm in 44 by these tests (27 before; 67 by the outlines,
// which now climb there); with the confirming slice held to
// the g-relative tests, in 34, 42, 45 and 45 for kNoiseMarginMm 1.5, 2.5, 3.5 and 5 mm, but
// over 2.5 mm the unposed male body's crotch, scanned without noise, comes 30 mm high. A
// closest pair under kTouchingMm is no gap (the surfaces touch). The crotch climbs at most
// kCrotchRefineMaxShare of the body's height, and by the tests relative to the gap only
// below kNarrowCrotchTopShare of it (an adult's crotch is at 45-50 % of the stature).
constexpr double kNoiseMarginMm = 2.5;
constexpr double kClosedNarrowest = 0.5;
constexpr double kTouchingMm = 5.0;
constexpr double kCrotchRefineMaxShare = 0.15;
constexpr double kNarrowCrotchTopShare = 0.52;
// The crotch's climb by each leg's points (follow_labels): two outlines are one where the
// convex hull of both is under kOneOutlineRatio times the sum of each one's. Two round
// outlines touching give 1.137 (1 + (4 - pi) / (2 pi)), 1.17-1.21 at the thighs' 10-20 mm
// and 1.20-1.26 further apart on ring scans; the two halves of one outline 1.05-1.13 (the
// sliver between their hulls, a point spacing wide). On the 68 scans of
// tools/crotch-sweep.sh the crotch comes within 25 mm in 67 at 1.15 (median 6-14 mm high),
// 65 at 1.14 and 1.16, 61 at 1.17 (44 with the line's tests alone). The sliver grows with the
// spacing against the body: at g over kHullGapShare of the height the line's tests apply instead (g
// is 1.5-1.6 % of the height on the default scans of the four bodies; 2.2 % for bodies of 1 m,
// where one outline reads 1.2-1.25, and 1.9 % where a dense scan keeps a tenth of its points about
// the hips: the crotch 25 mm high by the outlines, within 15 mm by the line).
constexpr double kOneOutlineRatio = 1.15;
// The armpits' (arm: follow_labels): an arm and the torso are one outline where their hull
// adds less than kArmOneOutline times the arm's own (an arm 10-30 mm from the torso adds
// 1.1-1.8 times itself, the shoulder's part of one outline 0.1-0.9); climbing at most
// kArmFollowMaxMm. On the neutral body with its arms swung in (seeds 1-3): armpits -7 mm
// as it is, -4 ... +12 at 31 mm from the torso, +2 ... +17 at 14 mm, -12 ... +14 at 9 mm
// (by the line: -43 ... -83 at 14 mm). The guard uses the scan's gap for the arms: the
// slices' local gap is widened about the arms, whose inner sides the heads see less.
constexpr double kArmOneOutline = 1.0;
constexpr double kArmFollowMaxMm = 150.0;
constexpr double kHullGapShare = 0.018;

// The median of the last kRecentSlices values of v (not empty): the gap as it is now,
// robust to one slice's noise, lagging a slice behind a gap that closes.
constexpr std::size_t kRecentSlices = 3;
double recent_median(const std::vector<double>& v) {
  std::vector<double> last(v.end() - static_cast<std::ptrdiff_t>(std::min(v.size(), kRecentSlices)),
                           v.end());
  const auto mid = last.begin() + static_cast<std::ptrdiff_t>(last.size() / 2);
  std::nth_element(last.begin(), mid, last.end());
  return *mid;
}

// The area of the convex hull of v's points (Andrew's monotone chain); 0 for under 3.
double hull_area(std::vector<Eigen::Vector2d> v) {
  if (v.size() < 3) return 0;
  std::sort(v.begin(), v.end(), [](const auto& a, const auto& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  const auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a,
                        const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> h(2 * v.size());
  std::size_t n = 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    while (n >= 2 && cross(h[n - 2], h[n - 1], v[i]) <= 0) --n;
    h[n++] = v[i];
  }
  for (std::size_t i = v.size() - 1, lower = n + 1; i-- > 0;) {
    while (n >= lower && cross(h[n - 2], h[n - 1], v[i]) <= 0) --n;
    h[n++] = v[i];
  }
  double a = 0;
  for (std::size_t i = 0; i + 1 < n; ++i) a += h[i].x() * h[i + 1].y() - h[i + 1].x() * h[i].y();
  return 0.5 * std::abs(a);
}

// The convex hulls of two sets' points: of each, and of both.
struct Hulls {
  double a = 0, b = 0, both = 0;
  // Both over the sum of each: ~1 for two halves of one outline, more for two outlines
  // apart (two thighs side by side: 1.17-1.21).
  double ratio() const { return both / std::max(1e-9, a + b); }
  // What both adds to the two, over the smaller's: an arm beside the torso (one outline
  // much the smaller) adds more than itself, the arm's part of one outline (the shoulder)
  // less.
  double over_smaller() const { return (both - a - b) / std::max(1e-9, std::min(a, b)); }
};
Hulls hulls(const std::vector<Labelled>& a, const std::vector<Labelled>& b) {
  std::vector<Eigen::Vector2d> pa, pb;
  for (const Labelled& l : a) pa.push_back(l.q);
  for (const Labelled& l : b) pb.push_back(l.q);
  std::vector<Eigen::Vector2d> all = pa;
  all.insert(all.end(), pb.begin(), pb.end());
  return {hull_area(pa), hull_area(pb), hull_area(all)};
}
}  // namespace

void sort_by_x(std::vector<Labelled>& v) {
  std::sort(v.begin(), v.end(),
            [](const Labelled& a, const Labelled& b) { return a.q.x() < b.q.x(); });
}
std::pair<double, int> nearest2(const std::vector<Labelled>& set, const Eigen::Vector2d& q) {
  const auto at = std::lower_bound(set.begin(), set.end(), q.x(),
                                   [](const Labelled& a, double x) { return a.q.x() < x; });
  double best = std::numeric_limits<double>::infinity();
  int which = -1;
  const auto look = [&](const Labelled& l) {
    const double d2 = (l.q - q).squaredNorm();
    if (d2 < best) {
      best = d2;
      which = l.i;
    }
  };
  for (auto j = at; j != set.end(); ++j) {
    const double dx = j->q.x() - q.x();
    if (dx * dx >= best) break;
    look(*j);
  }
  for (auto j = at; j != set.begin();) {
    --j;
    const double dx = q.x() - j->q.x();
    if (dx * dx >= best) break;
    look(*j);
  }
  return {best, which};
}

Eigen::Vector2d centroid2(const Tree& t, const std::vector<int>& v) {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (int i : v) c += t.pt(i);
  return v.empty() ? c : Eigen::Vector2d(c / static_cast<double>(v.size()));
}

// The climb where the scan resolves the limbs (g under kHullGapShare of the height),
// following each limb's own points: each point of the merged slice goes to the limb of its
// nearest point in the slice below (so the split follows a gap that runs obliquely or
// curves, where a straight line would cross a thigh), and the surfaces have met where the
// two sets are one outline rather than two (Hulls: for legs the hull of both under
// kOneOutlineRatio times the two's; with `arm`, what it adds under kArmOneOutline times the
// arm's) or a pair across them is under kTouchingMm; as confirmed by the next slice. `a`,
// `b`: the young and the main limb's points in s.slice; climbs up to slice `last` and below
// `below_z`.
void follow_labels(const Parts& parts, const std::vector<int>& a, const std::vector<int>& b,
                   int last, double below_z, bool arm, Split& s) {
  const Tree& t = parts.tree;
  const auto labelled = [&](const std::vector<int>& v) {
    std::vector<Labelled> out;
    out.reserve(v.size());
    for (int i : v) out.push_back({t.pt(i), i});
    sort_by_x(out);
    return out;
  };
  std::vector<Labelled> young = labelled(a), elder = labelled(b);
  std::vector<int> pending;  // the young points of a slice that said the surfaces had met
  bool held = false;
  for (int k = s.slice + 1; k <= last && parts.slicing.z(k) < below_z; ++k) {
    std::vector<Labelled> y, e;
    for (int i : parts.slice_points(k, parts.limbs.main)) {
      const Eigen::Vector2d q = t.pt(i);
      (nearest2(young, q).first < nearest2(elder, q).first ? y : e).push_back({q, i});
    }
    sort_by_x(e);
    Pair across;
    for (const Labelled& l : y) {
      const auto [d2, j] = nearest2(e, l.q);
      if (d2 < across.d2) across = {d2, l.i, j};
    }
    const Hulls h = hulls(y, e);
    const bool met = y.empty() || e.empty() || across.d2 < kTouchingMm * kTouchingMm ||
                     (arm ? h.over_smaller() < kArmOneOutline : h.ratio() < kOneOutlineRatio);
    std::vector<int> mine;
    mine.reserve(y.size());
    for (const Labelled& l : y) mine.push_back(l.i);
    if (met) {
      if (held) break;
      held = true;
      pending = std::move(mine);
    } else {
      if (held) s.young_points.push_back(std::move(pending));
      held = false;
      s.young_points.push_back(std::move(mine));
      s.point = Eigen::Vector3d(0.5 * (parts.point(across.a) + parts.point(across.b)));
      s.point.z() = parts.slicing.z(k);
      s.slice = k;
    }
    sort_by_x(y);
    young = std::move(y);
    elder = std::move(e);
  }
}

Split refine_split(const Parts& parts, int young, double max_mm, double narrow_below_z,
                   double height, bool arm) {
  const Tree& t = parts.tree;
  const Slicing& sl = parts.slicing;
  const int main_branch = parts.limbs.main;
  const double g = t.gap_at(std::max(0, t.branches[young].death - 1));
  const int top = sl.count - 1;
  const int refine_slices = std::max(1, static_cast<int>(std::ceil(max_mm / sl.step)));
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
  // Limbs closer than g (thighs 10-20 mm apart) stay apart as long as nothing comes near
  // the line relative to how near it has been: the clearance of a slice is its points'
  // least distance from the line, and the gap's the median of the last climbed slices' (the
  // merge slice's half closest pair to begin with); the narrowest gap is the least closest
  // pair.
  double narrowest = std::sqrt(pr.d2);
  if (height > 0 && narrowest >= kTouchingMm && sl.z(s.slice) < narrow_below_z &&
      (arm ? t.gap : g) < kHullGapShare * height) {
    const double follow_mm = arm ? kArmFollowMaxMm : max_mm;
    const int follow_slices = std::max(1, static_cast<int>(std::ceil(follow_mm / sl.step)));
    follow_labels(parts, a, b, std::min(top, s.slice0 + follow_slices), narrow_below_z, arm, s);
    return s;
  }
  std::vector<double> clearances = {0.5 * narrowest};
  bool held = false;  // the slice below said the surfaces had met
  for (int k = s.slice + 1; k <= std::min(top, s.slice0 + refine_slices); ++k) {
    std::vector<int> pos, neg;
    double clearance = std::numeric_limits<double>::infinity();
    for (int i : parts.slice_points(k, main_branch)) {
      const Eigen::Vector2d d = t.pt(i) - m;
      const double side = d.dot(s.axis);
      if (std::abs(d.dot(along)) > s.along || std::abs(side) > s.across) continue;
      clearance = std::min(clearance, std::abs(side));
      (side > 0 ? pos : neg).push_back(i);
    }
    // The tests relative to the gap hold inside a gap narrower than g (but a gap: where
    // the closest pair is under kTouchingMm the surfaces touch already) below
    // narrow_below_z (where a torso open at the back, its front crossing the line every
    // 10-15 mm, would look like one to them). There, one slice that says the surfaces have
    // met must be confirmed by the next: one slice is a stray point in the gap (an outlier,
    // a secondary reflection) or the noise of one ray. Elsewhere the tree merged the limbs
    // where they meet, and the first slice with skin on the line is the crotch (above it
    // the rays may miss the line for a slice or two).
    const bool narrow = narrowest < g && narrowest >= kTouchingMm && sl.z(k) < narrow_below_z;
    // The margin below the gap's clearance: the full one for a first slice, half of it for
    // the one that confirms (skin on the line shows nearer than the gap has been).
    const double margin = held ? 0.5 * kNoiseMarginMm : kNoiseMarginMm;
    const double eps =
        narrow ? std::min(kMidlineFraction * g, std::max(0.0, recent_median(clearances) - margin))
               : kMidlineFraction * g;
    bool met = clearance < eps || pos.empty() || neg.empty();
    Pair q;
    if (!met) {
      q = closest_pair(t, pos.begin(), pos.end(), neg.begin(), neg.end());
      const double closed = narrow ? std::min(kClosedGap * g, std::max(kClosedNarrowest * narrowest,
                                                                       narrowest - 2 * margin))
                                   : kClosedGap * g;
      met = q.d2 < closed * closed;
    }
    if (met) {
      if (held || !narrow) break;
      held = true;
      continue;
    }
    if (held) s.line_point.push_back(m);  // the slice passed over, on the same line
    held = false;
    clearances.push_back(clearance);
    narrowest = std::min(narrowest, std::sqrt(q.d2));
    s.line_point.push_back(m);  // the line that split slice k
    // Follow the gap sideways only: along the line it stays where the limbs met.
    m += (0.5 * (t.pt(q.a) + t.pt(q.b)) - m).dot(s.axis) * s.axis;
    s.point = Eigen::Vector3d(m.x(), m.y(), sl.z(k));
    s.slice = k;
  }
  return s;
}

Cuts refine_cuts(const Parts& parts, const Facing& facing, double height) {
  const Limbs& limbs = parts.limbs;
  Cuts c;
  const double inf = std::numeric_limits<double>::infinity();
  c.crotch = refine_split(parts, limbs.leg, kCrotchRefineMaxShare * height,
                          kNarrowCrotchTopShare * height, height, false);
  Split split0, split1;  // held out: find_held_out_arms
  if (!limbs.arms_held_out) {
    split0 = refine_split(parts, limbs.arms[0], kRefineMaxMm, inf, height, true);
    split1 = refine_split(parts, limbs.arms[1], kRefineMaxMm, inf, height, true);
  }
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
