#include "grid/body_fields.h"

#include <algorithm>
#include <vector>

namespace bodyskin {

namespace {

using Vec3 = Eigen::Vector3d;

// Points a slice across a held-out arm should hold (build_fields).
constexpr double kArmSlicePoints = 16.0;
// The root of a held-out arm: its last kRootMm along its axis up to the plane through its
// armpit, and the reach of its points from the arm's line there, in its median radius
// (the 60 T-pose meshes of tools/evaluate_corpus within 1.5 % of area at 1.25 / 1.35 / 1.5 /
// 1.75 / 2: 48 / 52 / 56 / 55 / 53; a peak, not a plateau: many are near the limit).
constexpr double kRootMm = 50.0;
constexpr double kRootRadiusShare = 1.5;

// The points of each tube (body_fields.h) and the lowest height of each.
struct TubePoints {
  std::array<std::vector<Vec3>, kSegmentCount> pts;
  std::array<double, kSegmentCount> zmin;
};

TubePoints divide_points(const PointCloud& body, const Segmentation& seg, double zc, double za,
                         bool held_out) {
  TubePoints t;
  auto& pts = t.pts;
  auto& zmin = t.zmin;
  zmin.fill(1e300);
  for (std::size_t i = 0; i < body.size(); ++i) {
    const Vec3& p = body.positions[i];
    Segment s = seg.label[i];
    const bool arm = s == Segment::kLeftArm || s == Segment::kRightArm;
    if (held_out && arm) {
      // stays arm at any height
    } else if (p.z() >= za)
      s = Segment::kHead;
    else if (s == Segment::kHead)
      s = Segment::kTorso;
    if ((s == Segment::kLeftLeg || s == Segment::kRightLeg) && p.z() > zc) s = Segment::kTorso;
    if (s == Segment::kTorso && p.z() < zc) continue;  // stray: belongs to no tube here
    pts[index_of(s)].push_back(p);
    zmin[index_of(s)] = std::min(zmin[index_of(s)], p.z());
  }
  return t;
}

// Arms held out: the head's points at each arm's root go to the arm.
void give_roots_to_arms(const Landmarks& lm, TubePoints& t) {
  auto& pts = t.pts;
  // Above the armpit the segmentation leaves to the head what is not beyond the torso's
  // side: on an arm held forward, the plane across it passes in front of that side, and
  // the front of the arm's root (beyond the plane) was modelled twice, by the arm's tube
  // and by the head's field, a sheet inside the shoulder between them. The head's points
  // beyond an arm's plane and near the arm's line (within kRootRadiusShare of the arm's
  // median radius at its root) are the arm's.
  struct Root {
    Segment side;
    Vec3 armpit, axis;
  };
  for (const Root& root : {Root{Segment::kLeftArm, lm.left_armpit, lm.left_arm_axis},
                           Root{Segment::kRightArm, lm.right_armpit, lm.right_arm_axis}}) {
    const Segment side = root.side;
    const Vec3 armpit = root.armpit, axis = root.axis;
    std::vector<Vec3>& arm = pts[index_of(side)];
    const double top = -axis.dot(armpit);
    std::vector<Vec3> at_root;
    for (const Vec3& v : arm) {
      if (-axis.dot(v) > top - kRootMm) at_root.push_back(v);
    }
    if (at_root.size() < 8) continue;
    Vec3 c = Vec3::Zero();
    for (const Vec3& v : at_root) c += v;
    c /= static_cast<double>(at_root.size());
    const auto off_line = [&](const Vec3& v) {
      const Vec3 d = v - c;
      return (d - d.dot(axis) * axis).norm();
    };
    std::vector<double> radii;
    for (const Vec3& v : at_root) radii.push_back(off_line(v));
    std::nth_element(radii.begin(), radii.begin() + radii.size() / 2, radii.end());
    const double reach = kRootRadiusShare * radii[radii.size() / 2];
    std::vector<Vec3>& head = pts[index_of(Segment::kHead)];
    std::size_t kept = 0;
    for (const Vec3& v : head) {
      if (-axis.dot(v) < top && off_line(v) < reach)
        arm.push_back(v);
      else
        head[kept++] = v;
    }
    head.resize(kept);
  }
}

}  // namespace

Result<BodyFields> build_fields(const PointCloud& body, const Segmentation& seg,
                                const GridOptions& options) {
  const Landmarks& lm = seg.landmarks;
  const double zc = lm.crotch.z();
  const double za = std::min(lm.left_armpit.z(), lm.right_armpit.z());
  const double ztop = lm.head_top.z();
  if (!(zc < za && za < ztop)) {
    return reconstruct_error(
        "grid: the crotch, armpits and top of the head are not in that order from the floor up");
  }
  FieldAxes axes{lm.left};
  const bool held_out = lm.arms_held_out;
  TubePoints tubes = divide_points(body, seg, zc, za, held_out);
  if (held_out) give_roots_to_arms(lm, tubes);
  const auto& pts = tubes.pts;
  const auto& zmin = tubes.zmin;
  const double half = options.field.slice_mm;
  auto field = [&](Segment s, double z0, double z1, const FieldOptions& fo) {
    return CylinderField::build(pts[index_of(s)], z0, z1, axes, fo, to_string(s));
  };
  auto leg_l =
      field(Segment::kLeftLeg, zmin[index_of(Segment::kLeftLeg)], zc + half, options.field);
  BODYSKIN_TRY(leg_l);
  auto leg_r =
      field(Segment::kRightLeg, zmin[index_of(Segment::kRightLeg)], zc + half, options.field);
  BODYSKIN_TRY(leg_r);
  auto torso = field(Segment::kTorso, zc - half, za + half, options.field);
  BODYSKIN_TRY(torso);
  // Each arm is a tube from its hand up to its armpit: along Z (top at za) or, held out,
  // along its own axis (grid/cylinder_field.h), the top at the plane through its armpit.
  const ArmTube tube_l{Segment::kLeftArm, lm.left_armpit, lm.left_arm_axis,
                       held_out ? -lm.left_arm_axis.dot(lm.left_armpit) : za};
  const ArmTube tube_r{Segment::kRightArm, lm.right_armpit, lm.right_arm_axis,
                       held_out ? -lm.right_arm_axis.dot(lm.right_armpit) : za};
  const auto arm_field = [&](const ArmTube& t) {
    const std::vector<Vec3>& q = pts[index_of(t.segment)];
    if (!held_out) return field(t.segment, zmin[index_of(t.segment)], za + half, options.field);
    double lo = 1e300;
    for (const Vec3& v : q) lo = std::min(lo, -t.axis.dot(v));
    // A scanner's levels cross a held-out arm along its length, each a row of points some
    // spacing apart: slices across the arm as thin as the levels' catch a few points each
    // (the default scan: ~8), and the radii ripple from slice to slice. Thick enough for
    // kArmSlicePoints, at most 3x (measured on the four bodies x 2 seeds at arms -30 and -50
    // degrees: the arms' mean vertex distance 4.4 mm in 5 mm slices, 3.8 in 10 (~17 points),
    // 4.7 in 15).
    FieldOptions fo = options.field;
    const double per_mm = static_cast<double>(q.size()) / std::max(1.0, t.top - lo);
    fo.slice_mm = std::clamp(kArmSlicePoints / per_mm, fo.slice_mm, 3 * fo.slice_mm);
    return CylinderField::build(q, lo, t.top + half, FieldAxes{lm.forward, -t.axis}, fo,
                                to_string(t.segment));
  };
  auto arm_l = arm_field(tube_l);
  BODYSKIN_TRY(arm_l);
  auto arm_r = arm_field(tube_r);
  BODYSKIN_TRY(arm_r);
  FieldOptions head_options = options.field;
  head_options.fill_chords = held_out;
  auto head = field(Segment::kHead, za - half, ztop, head_options);
  BODYSKIN_TRY(head);

  BodyFields out;
  out.field[index_of(Segment::kLeftLeg)] = std::move(*leg_l);
  out.field[index_of(Segment::kRightLeg)] = std::move(*leg_r);
  out.field[index_of(Segment::kTorso)] = std::move(*torso);
  out.field[index_of(Segment::kLeftArm)] = std::move(*arm_l);
  out.field[index_of(Segment::kRightArm)] = std::move(*arm_r);
  out.field[index_of(Segment::kHead)] = std::move(*head);
  out.left_arm = tube_l;
  out.right_arm = tube_r;
  out.z_crotch = zc;
  out.z_armpit = za;
  out.z_top = ztop;
  out.arms_held_out = held_out;
  return out;
}

}  // namespace bodyskin
