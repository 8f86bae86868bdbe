// Grid stage (paper section 3.3): the six deformed cylinders of a segmented body, one
// CylinderField per tube, for the join stage to sample.
//
// The tubes divide the body as the join meets them, which is not quite how segment.h
// labels it (there the cuts follow the merge tree; here they are the join's planes):
//  - legs: the legs' points below the crotch (above it they are torso);
//  - torso: between the crotch and the lower armpit; the head's points below the armpit are
//    torso, and torso points below the crotch belong to no tube (strays);
//  - arms: the arms' points below the lower armpit, arms down; held out sideways (a T-pose)
//    each arm as labelled (beyond the plane through its armpit across its axis) and the
//    head's points at its root (give_roots_to_arms in body_fields.cpp);
//  - head (and shoulders): everything at or above the lower armpit.
// Each tube's slices are across its axis: Z for all but a held-out arm (from its hand
// toward its armpit). The legs, torso and arms reach one slice past their join, the head one
// slice below it, so that the join samples each field inside its data.
#pragma once

#include <array>

#include "core/point_cloud.h"
#include "core/result.h"
#include "core/segments.h"
#include "grid/cylinder_field.h"
#include "segment/segment.h"

namespace bodyskin {

struct GridOptions {
  // slice_mm, sectors, smooth_passes for every tube; fill_chords is set for the head when
  // the arms are held out. A held-out arm's slices are thicker where its points are few
  // (body_fields.cpp).
  FieldOptions field;
};

// An arm's tube: where it meets the body. Along Z (top at the lower armpit's height) or,
// held out, along the arm's own axis (top: the plane through its armpit across it).
struct ArmTube {
  Segment segment = Segment::kLeftArm;
  Eigen::Vector3d armpit = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis{0, 0, -1};  // from the armpit toward the hand
  double top = 0;                  // the join's height along the tube (-axis . p)
};

struct BodyFields {
  std::array<CylinderField, kSegmentCount> field;  // indexed by index_of(Segment)
  ArmTube left_arm, right_arm;
  double z_crotch = 0, z_armpit = 0, z_top = 0;  // the cuts (z_armpit: the lower armpit)
  bool arms_held_out = false;                    // Landmarks::arms_held_out
  const CylinderField& of(Segment s) const { return field[index_of(s)]; }
};

// Precondition: `body` cleaned and labelled by `seg` (mm, Z up). Fails (kReconstruct) when
// the landmarks are out of order or a tube has too few slices with points.
Result<BodyFields> build_fields(const PointCloud& body, const Segmentation& seg,
                                const GridOptions& options = {});

}  // namespace bodyskin
