// Steps 6 and 7 of segment_body: facing, and the landmarks at the ends of the limbs and on
// the main branch.
//
// Facing: the arms give the lateral axis (their centroids; held out, the upper body's main
// direction), the feet its sign: in the
// lowest kFootMm of each leg the foot reaches forward of the shin kShinLowMm..kShinHighMm
// up (the heel is short, the toes long). When the feet do not tell (their offset is under
// kMinFootOffsetMm), `found` is false and forward is the one of the two that points to
// -Y, the direction a MakeHuman body faces after a Y-up to Z-up conversion (core/axes.h).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include "segment/segment_steps.h"

namespace bodyskin::segment_steps {
namespace {

// Foot cue, for a body kReferenceHeightMm tall; scaled with the height.
constexpr double kReferenceHeightMm = 1700.0;
constexpr double kFootMm = 60.0, kShinLowMm = 100.0, kShinHighMm = 150.0;
constexpr double kMinFootOffsetMm = 8.0;
// C7: the neck is the run of slices no wider (across the body) than this times its
// narrowest; the head's widest slice is looked for in this top share of the height.
constexpr double kNeckWidthSlack = 1.15;
constexpr double kHeadFraction = 0.1;
// C7 is the rearmost point within this share of the neck's width of its middle.
constexpr double kC7LateralShare = 0.25;

// Centroid (2D, by cluster centroids weighted by their points) of part b's clusters in
// slices [k0, k1]; the number of points in w.
Eigen::Vector2d part_centroid(const Parts& parts, int b, int k0, int k1, double& w) {
  const Tree& t = parts.tree;
  const int slices = parts.slicing.count;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  w = 0;
  for (int c = t.slice_first_cluster[std::clamp(k0, 0, slices)];
       c < t.slice_first_cluster[std::clamp(k1 + 1, 0, slices)]; ++c) {
    if (parts.of_cluster(c) != b) continue;
    sum += t.clusters[c].count * t.clusters[c].centroid;
    w += t.clusters[c].count;
  }
  return w > 0 ? Eigen::Vector2d(sum / w) : sum;
}

Eigen::Vector3d centroid3(const Parts& parts, const std::vector<int>& v) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int i : v) c += parts.point(i);
  return v.empty() ? c : Eigen::Vector3d(c / static_cast<double>(v.size()));
}

}  // namespace

End lowest_end(const Parts& parts, int part) {
  const Tree& t = parts.tree;
  End e;
  e.slice = parts.slicing.count - 1;
  for (int c = 0; c < static_cast<int>(t.clusters.size()); ++c) {
    if (parts.of_cluster(c) == part) {
      e.slice = t.clusters[c].slice;  // clusters are sorted by slice: the first is the lowest
      break;
    }
  }
  const auto v = parts.slice_points(e.slice, part);
  e.point = centroid3(parts, v);
  for (int i : v) e.point.z() = std::min(e.point.z(), parts.point(i).z());
  return e;
}

Facing find_facing(const Parts& parts, double height) {
  const Limbs& limbs = parts.limbs;
  const int top = parts.slicing.count - 1;
  const double step = parts.slicing.step;
  Facing f;
  double w = 0;
  const Eigen::Vector2d arm0 = part_centroid(parts, limbs.arms[0], 0, top, w);
  const Eigen::Vector2d arm1 = part_centroid(parts, limbs.arms[1], 0, top, w);
  const Eigen::Vector2d lateral = limbs.arms[0] < 0 ? held_out_lateral(parts) : unit2(arm0 - arm1);
  const Eigen::Vector2d perp(-lateral.y(), lateral.x());  // up x lateral
  const double scale = height / kReferenceHeightMm;
  Eigen::Vector2d foot_cue = Eigen::Vector2d::Zero();
  f.main_foot = lowest_end(parts, limbs.main);
  f.leg_foot = lowest_end(parts, limbs.leg);
  for (const auto& [leg, kf] :
       {std::pair(limbs.main, f.main_foot.slice), std::pair(limbs.leg, f.leg_foot.slice)}) {
    // kf passed in: clang before 16 cannot capture a structured binding.
    const auto up = [&, foot_k = kf](double mm_up) {
      return foot_k + static_cast<int>(std::floor(mm_up * scale / step));
    };
    double nf = 0, ns = 0;
    const Eigen::Vector2d foot = part_centroid(parts, leg, kf, up(kFootMm), nf);
    const Eigen::Vector2d shin = part_centroid(parts, leg, up(kShinLowMm), up(kShinHighMm), ns);
    if (nf > 0 && ns > 0) foot_cue += foot - shin;
  }
  const double cue = foot_cue.dot(perp);
  f.found = std::abs(cue) >= kMinFootOffsetMm * scale;
  Eigen::Vector2d fwd = cue > 0 ? perp : Eigen::Vector2d(-perp);
  if (!f.found)
    fwd = (perp.y() < 0 || (perp.y() == 0 && perp.x() > 0)) ? perp : Eigen::Vector2d(-perp);
  f.forward = fwd;
  const Eigen::Vector3d left(-fwd.y(), fwd.x(), 0.0);  // up x forward
  f.arm0_left = (arm0 - arm1).dot(left.head<2>()) > 0;
  f.main_left = (f.main_foot.point - f.leg_foot.point).dot(left) > 0;
  return f;
}

End head_top(const Parts& parts) {
  const int main_branch = parts.limbs.main;
  End e;
  int k = parts.slicing.count - 1;
  while (k > 0 && parts.slice_points(k, main_branch).empty()) --k;
  const auto v = parts.slice_points(k, main_branch);
  e.point = centroid3(parts, v);
  for (int i : v) e.point.z() = std::max(e.point.z(), parts.point(i).z());
  e.slice = k;
  return e;
}

// The base of the neck is the narrowest stretch (across the body) between the shoulders
// and the head.
End find_c7(const Parts& parts, const Eigen::Vector2d& forward, int torso_top, int head_top_slice) {
  const Tree& t = parts.tree;
  const int slices = parts.slicing.count;
  const int main_branch = parts.limbs.main;
  const Eigen::Vector2d left2(-forward.y(), forward.x());  // up x forward
  std::vector<double> width(static_cast<std::size_t>(slices), kInf);
  std::vector<Eigen::Vector2d> middle(static_cast<std::size_t>(slices), Eigen::Vector2d::Zero());
  for (int k = torso_top + 1; k <= head_top_slice; ++k) {
    const auto v = parts.slice_points(k, main_branch);
    if (v.empty()) continue;
    double lo = kInf, hi = -kInf;
    for (int i : v) {
      lo = std::min(lo, t.pt(i).dot(left2));
      hi = std::max(hi, t.pt(i).dot(left2));
    }
    width[k] = hi - lo;
    middle[k] = centroid2(t, v);
  }
  const int head_low =
      std::max(torso_top + 1, head_top_slice - static_cast<int>(std::ceil(kHeadFraction * slices)));
  int widest = head_top_slice;
  for (int k = head_low; k <= head_top_slice; ++k) {
    if (std::isfinite(width[k]) && (!std::isfinite(width[widest]) || width[k] > width[widest]))
      widest = k;
  }
  int neck = widest;
  for (int k = torso_top + 1; k <= widest; ++k) {
    if (width[k] < width[neck]) neck = k;
  }
  int base = neck;
  while (base - 1 > torso_top && width[base - 1] <= kNeckWidthSlack * width[neck]) --base;
  const Eigen::Vector2d mid = middle[base];
  End e;
  e.point = Eigen::Vector3d(mid.x(), mid.y(), parts.slicing.z(base));
  double best = kInf;
  for (int i : parts.slice_points(base, main_branch)) {
    const Eigen::Vector2d d = t.pt(i) - mid;
    if (std::abs(d.dot(left2)) > kC7LateralShare * width[base]) continue;
    const double f = d.dot(forward);
    if (f < best) {
      best = f;
      e.point = parts.point(i);
    }
  }
  e.slice = base;
  return e;
}

}  // namespace bodyskin::segment_steps
