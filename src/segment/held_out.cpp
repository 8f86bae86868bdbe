// Step 5, arms held out sideways (a T-pose). Such an arm leaves no branch in the merge
// tree: its slices are part of the torso's at the shoulders (limbs.cpp sees that and sets
// Limbs::arms_held_out). It is found by its shape instead:
//  - the lateral axis is the main direction of the points in the upper body's slices (the
//    arm span), its sign from the feet as for any scan (landmarks.cpp);
//  - going up from the waist, the main branch's points of each slice reach out on each side
//    (reach) about as far as the torso's side, a little further slice by slice, until the arm
//    joins it: from there its outline widens faster than kMinWideningPerMm per mm of
//    height (at once for a horizontal arm; an arm raised 45 degrees widens it 1 mm per mm,
//    the torso from waist to chest ~0.2). The slice below that run is the armpit's (the
//    highest where the arm is apart), its outline's reach the torso's side;
//  - the arm is what lies beyond the torso's side and beyond the plane through the armpit
//    across the arm's own axis (the main direction of the points beyond the side); below the
//    armpit (the forearm and hand of an arm tilted down), what lies beyond the torso's reach
//    in its slice and its side at the armpit by kReachStepGaps gaps (the hips, wider than
//    the chest on some bodies, are not; a scanner sees the torso's sides at a grazing angle,
//    sparsely, and its outermost points there may lie apart).
// The grid then follows the arm's own axis (grid/cylinder_field.h: FieldAxes::up).
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "segment/segment_steps.h"

namespace bodyskin::segment_steps {
namespace {

// The waist band (shares of the height, in slices): the torso's centre and side below the
// arms.
constexpr double kHeldWaistLow = 0.5, kHeldWaistHigh = 0.62;
// The waist band starts at least this share of the height above the crotch (the main
// branch is a leg below it).
constexpr double kAboveCrotchShare = 0.04;
// The upper body, where the arm span sets the lateral axis.
constexpr double kSpanLow = 0.65, kSpanHigh = 0.9;
// An arm joined: the outline reaches this many times as far out as the torso did below.
constexpr double kJoinedReach = 1.5;
// Points along the lateral axis this many gaps apart are apart (reach).
constexpr double kReachStepGaps = 2.0;
// ... than the least reach within this far below (mm).
constexpr double kJoinWindowMm = 100.0;
// The outline widens faster than this (mm per mm of height) while an arm joins it.
constexpr double kMinWideningPerMm = 1.0;
// The arm's axis from its points beyond the torso's side by at least this many gaps (the
// armpit's web left out).
constexpr double kAxisBeyondGaps = 2.0;
// Arms the tree found are cut along their own axes too when both are further than this
// from the vertical (degrees): a horizontal slice of an arm 60 degrees out is twice as long
// as it is wide, and the horizontal cut at the armpit leaves the top of the upper arm to the
// shoulders.
constexpr double kOwnAxisFromDeg = 60.0;
// An axis steeper than this from the horizontal is not an arm held out (degrees).
constexpr double kMaxTiltDeg = 60.0;

// How far out slice k's main-branch points reach from `centre` along +-`lateral` ([0]: +,
// [1]: -), without leaving the body: going out from the centre, the points' lateral
// coordinates are never more than kReachStepGaps gaps apart (a hand hanging beside the
// torso below the armpit is not reached). -inf for a side with nothing.
std::array<double, 2> reach(const Parts& parts, int k, const Eigen::Vector2d& centre,
                            const Eigen::Vector2d& lateral) {
  const Tree& t = parts.tree;
  std::vector<double> u;
  for (int i : parts.slice_points(k, parts.limbs.main))
    u.push_back((t.pt(i) - centre).dot(lateral));
  std::array<double, 2> r = {-kInf, -kInf};
  if (u.empty()) return r;
  std::sort(u.begin(), u.end());
  const double step = kReachStepGaps * t.gap_at(k);
  const auto mid = std::lower_bound(u.begin(), u.end(), 0.0);
  std::size_t i = static_cast<std::size_t>(
      std::min(mid - u.begin(), static_cast<std::ptrdiff_t>(u.size() - 1)));
  std::size_t j = i;
  while (j + 1 < u.size() && u[j + 1] - u[j] < step) ++j;
  while (i > 0 && u[i] - u[i - 1] < step) --i;
  r[0] = u[j];
  r[1] = -u[i];
  return r;
}

// The main direction (unit) of points added one by one: the eigenvector of their scatter
// with the largest eigenvalue.
template <int D>
struct MainDirection {
  using Vec = Eigen::Matrix<double, D, 1>;
  Vec sum = Vec::Zero();
  Eigen::Matrix<double, D, D> outer = Eigen::Matrix<double, D, D>::Zero();
  double n = 0;
  void add(const Vec& q) {
    sum += q;
    outer += q * q.transpose();
    n += 1;
  }
  Vec direction() const {
    const Vec mean = sum / n;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, D, D>> eig(outer / n -
                                                                         mean * mean.transpose());
    return eig.eigenvectors().col(D - 1).normalized();
  }
};

int slice_at(const Slicing& s, double share) {
  return std::clamp(static_cast<int>(share * s.count), 0, s.count - 1);
}

}  // namespace

Eigen::Vector2d held_out_lateral(const Parts& parts) {
  MainDirection<2> span;
  for (int k = slice_at(parts.slicing, kSpanLow); k <= slice_at(parts.slicing, kSpanHigh); ++k) {
    for (int i : parts.slice_points(k, parts.limbs.main)) span.add(parts.tree.pt(i));
  }
  return span.n < 2 ? Eigen::Vector2d(1, 0) : unit2(span.direction());
}

namespace {

// find_held_out_arms' steps, over the torso's waist band, its centre there and its reach.
struct HeldOutSearch {
  const Parts& parts;
  const Tree& t;
  const Slicing& s;
  Eigen::Vector2d left;                              // up x forward
  int w0 = 0, w1 = 0;                                // the waist band's slices
  int top = 0;                                       // the top of the upper body's (kSpanHigh)
  int first = 0;                                     // the lowest slice whose reach is measured
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // the torso's in the waist band
  std::vector<std::array<double, 2>> out_to = {};    // per slice and side: reach
};

// The waist band and the slices looked at, above the crotch's slice.
HeldOutSearch waist_band(const Parts& parts, const Facing& facing, int crotch_slice) {
  const Slicing& s = parts.slicing;
  HeldOutSearch h{parts, parts.tree, s, Eigen::Vector2d(-facing.forward.y(), facing.forward.x())};
  h.w0 = std::max(slice_at(s, kHeldWaistLow),
                  crotch_slice + static_cast<int>(std::ceil(kAboveCrotchShare * s.count)));
  h.w1 = std::max(h.w0, slice_at(s, kHeldWaistHigh));
  h.top = slice_at(s, kSpanHigh);
  h.first = std::min(crotch_slice + 1, h.w0);
  return h;
}

// The torso's centre in the waist band; false when the band holds none of its points.
bool torso_centre(HeldOutSearch& h) {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double n = 0;
  for (int k = h.w0; k <= h.w1; ++k) {
    for (int i : h.parts.slice_points(k, h.parts.limbs.main)) centre += h.t.pt(i), n += 1;
  }
  if (n == 0) return false;
  h.centre = centre / n;
  return true;
}

// The first slice reaching kJoinedReach times as far as the least within kJoinWindowMm
// below it (the hips, wider than the chest on some, are no reference for the arms); -1 for
// none.
int joined_slice(const HeldOutSearch& h, int side) {
  const int window = std::max(1, static_cast<int>(std::lround(kJoinWindowMm / h.s.step)));
  int joined = -1;
  for (int k = h.w0 + 1; k <= h.top && joined < 0; ++k) {
    double least = kInf;
    for (int j = std::max(h.w0, k - window); j < k; ++j) least = std::min(least, h.out_to[j][side]);
    if (std::isfinite(least) && least > 0 && h.out_to[k][side] > kJoinedReach * least) joined = k;
  }
  return joined;
}

// Down the run of fast widening: the slice below it (k, which k + 1 widens fast from) is
// the armpit's.
int armpit_slice(const HeldOutSearch& h, int side, int joined) {
  int k = joined;
  const double widening = kMinWideningPerMm * h.s.step;
  while (k - 1 > h.w0 && std::isfinite(h.out_to[k - 1][side]) &&
         h.out_to[k][side] - h.out_to[k - 1][side] > widening) {
    --k;
  }
  return k;
}

// The arm's torso side, armpit and reach below it, from the armpit's slice.
void place_armpit(const HeldOutSearch& h, int side, int armpit, const Eigen::Vector2d& lateral,
                  HeldOutArm& arm) {
  const Tree& t = h.t;
  const Slicing& s = h.s;
  const Eigen::Vector2d& centre = h.centre;
  arm.side_mm = h.out_to[armpit][side];
  arm.centre = centre;
  arm.lateral = lateral;
  // The armpit: the torso's side at the top of that slice (its points there, across).
  const double g = t.gap_at(armpit);
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  double m = 0;
  for (int i : h.parts.slice_points(armpit, h.parts.limbs.main)) {
    const double u = (t.pt(i) - centre).dot(lateral);
    if (u >= arm.side_mm - g && u <= arm.side_mm) sum += t.pt(i), m += 1;
  }
  const Eigen::Vector2d side_point = m > 0 ? Eigen::Vector2d(sum / m) : centre;
  const Eigen::Vector2d across = side_point - centre - (side_point - centre).dot(lateral) * lateral;
  const Eigen::Vector2d at = centre + arm.side_mm * lateral + across;
  const Eigen::Vector3d point(at.x(), at.y(), s.z(armpit) + 0.5 * s.step);
  arm.armpit.slice = armpit;
  arm.armpit.slice0 = armpit;
  arm.armpit.point = point;
  arm.armpit.axis = lateral;
  arm.first_slice = h.first;
  arm.apart_mm = kReachStepGaps * g;
  for (int kk = h.first; kk <= armpit; ++kk) arm.torso_reach.push_back(h.out_to[kk][side]);
}

// The arm's axis: the main direction of its points beyond the side (and its branch's).
MainDirection<3> arm_points(const HeldOutSearch& h, const HeldOutArm& arm) {
  const Tree& t = h.t;
  const Parts& parts = h.parts;
  const int armpit = arm.armpit.slice;
  const double g = t.gap_at(armpit);
  MainDirection<3> along;
  for (int i = 0; i < static_cast<int>(t.pts.size()); ++i) {
    const int part = parts.of_cluster(t.pt_cluster[i]);
    const int ki = t.clusters[t.pt_cluster[i]].slice;
    const double u = (t.pt(i) - arm.centre).dot(arm.lateral);
    const bool beyond = part == parts.limbs.main && ki >= arm.first_slice &&
                        (ki > armpit ? u >= arm.side_mm + kAxisBeyondGaps * g
                                     : held_out_arm_point(arm, parts.point(i), ki));
    if (beyond || (arm.branch >= 0 && part == arm.branch)) along.add(parts.point(i));
  }
  return along;
}

// The hand: the point furthest along the axis.
void find_hand(const HeldOutSearch& h, HeldOutArm& arm) {
  const Tree& t = h.t;
  const Parts& parts = h.parts;
  const Eigen::Vector3d& point = arm.armpit.point;
  double far = -kInf;
  for (int i = 0; i < static_cast<int>(t.pts.size()); ++i) {
    const int part = parts.of_cluster(t.pt_cluster[i]);
    if (!(arm.branch >= 0 && part == arm.branch) &&
        !(part == parts.limbs.main &&
          held_out_arm_point(arm, parts.point(i), t.clusters[t.pt_cluster[i]].slice)))
      continue;
    const double d = (parts.point(i) - point).dot(arm.axis);
    if (d > far) {
      far = d;
      arm.hand.point = parts.point(i);
      arm.hand.slice = t.clusters[t.pt_cluster[i]].slice;
    }
  }
}

// The arm on `side` (0: left, 1: right): its armpit, axis and hand; the failure, or empty.
// `branch`: the tree's arm branch on this side, when it found the arms (arms_steep; -1 for
// none).
std::string find_arm(const HeldOutSearch& h, int side, int branch, HeldOutArm& arm) {
  const char* name = side == 0 ? "left" : "right";
  const Eigen::Vector2d lateral = side == 0 ? h.left : Eigen::Vector2d(-h.left);
  const int joined = joined_slice(h, side);
  if (joined < 0) {
    return std::string("armpits not found: the arms are held out sideways, but the ") + name +
           " arm never joins the torso's outline between " + mm(h.s.z(h.w0)) + " and " +
           mm(h.s.z(h.top));
  }
  place_armpit(h, side, armpit_slice(h, side, joined), lateral, arm);
  arm.branch = branch;
  const MainDirection<3> along = arm_points(h, arm);
  const Eigen::Vector3d& point = arm.armpit.point;
  if (along.n < 10) {
    return std::string("armpits not found: the arms are held out sideways, but the ") + name +
           " arm has no points beyond the torso's side at z " + mm(point.z());
  }
  Eigen::Vector3d axis = along.direction();
  if (axis.head<2>().dot(lateral) < 0) axis = -axis;
  const double tilt =
      std::asin(std::clamp(std::abs(axis.z()), 0.0, 1.0)) * 180.0 / std::numbers::pi;
  if (tilt > kMaxTiltDeg) {
    return std::string("armpits not found: the ") + name + " arm is held " +
           std::to_string(std::lround(tilt)) + " degrees " + (axis.z() > 0 ? "up" : "down") +
           " from the horizontal (an arm held out " + "sideways is modelled up to " +
           std::to_string(std::lround(kMaxTiltDeg)) + " degrees)";
  }
  arm.axis = axis;
  find_hand(h, arm);
  return {};
}

}  // namespace

HeldOutArms find_held_out_arms(const Parts& parts, const Facing& facing, const Cuts& cuts) {
  HeldOutSearch h = waist_band(parts, facing, cuts.crotch.slice);
  HeldOutArms out;
  if (!torso_centre(h)) {
    out.failure =
        "armpits not found: the arms are held out sideways, but the scan has no torso "
        "below them (between " +
        percent(kHeldWaistLow) + " and " + percent(kHeldWaistHigh) + " of the height)";
    return out;
  }
  // Per slice and side, how far out the main branch reaches (reach).
  h.out_to.assign(static_cast<std::size_t>(h.s.count), std::array<double, 2>{-kInf, -kInf});
  for (int k = h.first; k <= h.top; ++k) h.out_to[k] = reach(parts, k, h.centre, h.left);
  out.failure = find_arm(h, 0, cuts.left_arm, out.left);
  if (out.failure.empty()) out.failure = find_arm(h, 1, cuts.right_arm, out.right);
  return out;
}

bool arms_steep(const Tree& t, const std::vector<Eigen::Vector3d>& p, const Limbs& limbs) {
  for (const int arm : limbs.arms) {
    if (arm < 0) return false;
    MainDirection<3> along;
    for (std::size_t c = 0; c < t.clusters.size(); ++c) {
      int b = t.clusters[c].branch;
      while (b >= 0 && b != arm && b != limbs.main) b = t.branches[b].parent;
      if (b != arm) continue;
      const auto [a0, a1] = t.points(static_cast<int>(c));
      for (auto it = a0; it != a1; ++it) along.add(p[t.pt_index[*it]]);
    }
    if (along.n < 10) return false;
    const double from_vertical = std::acos(std::clamp(std::abs(along.direction().z()), 0.0, 1.0));
    if (from_vertical * 180.0 / std::numbers::pi < kOwnAxisFromDeg) return false;
  }
  return true;
}

bool held_out_arm_point(const HeldOutArm& arm, const Eigen::Vector3d& p, int k) {
  if (k < arm.first_slice) return false;
  const double u = (Eigen::Vector2d(p.x(), p.y()) - arm.centre).dot(arm.lateral);
  if (k > arm.armpit.slice) return u > arm.side_mm && (p - arm.armpit.point).dot(arm.axis) > 0;
  if (arm.branch >= 0) return false;  // below the armpit the branch is the arm
  const double reach = arm.torso_reach[static_cast<std::size_t>(k - arm.first_slice)];
  return std::isfinite(reach) && u > std::max(reach, arm.side_mm) + arm.apart_mm;
}

}  // namespace bodyskin::segment_steps
