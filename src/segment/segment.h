// Landmarks and segments (paper section 3.3): find the top of the head, the seventh
// cervical vertebra, both armpits, the crotch and the ends of the arms and legs, and
// label every body point head (head and shoulders), torso, left/right arm or
// left/right leg.
//
// Assumptions (paper section 3.2): a standing human, arms clear of the torso below
// the armpits, legs apart below the crotch. The body may face any horizontal
// direction and stand anywhere on the floor. When an assumption fails the result is
// an Error (kReconstruct) that names the landmark that could not be found.
//
// Method (segment.cpp has the details): the points are binned into horizontal slices;
// each slice's points are clustered in 2D (single linkage with a gap scaled to the
// point spacing); clusters of neighbouring slices that touch are linked, and a sweep
// from the floor up builds the merge tree of the body (a Reeb graph of the height):
// each leg is born at the floor and the two merge at the crotch, each arm is born at
// its hand tip and merges with the torso at its armpit. Short branches (fingers,
// occlusion fragments) fold into the branch they join.
//
// Segment boundaries (all cuts are horizontal, between slices):
//   legs       slices <= crotch_slice (each leg's own branch of the tree);
//   torso      crotch_slice < slice <= torso_top_slice = min(left, right armpit slice),
//              the torso branch only (arm points are never torso);
//   arms       each arm's branch, slices <= its own armpit slice (the highest slice in
//              which the arm is still separate from the torso); a hand hanging below
//              the crotch is still arm. Arms held out sideways (a T-pose,
//              Landmarks::arms_held_out): what lies beyond the torso's side and beyond the
//              plane through the armpit across the arm's own axis;
//   head       (head and shoulders) every other point: slices > torso_top_slice, less
//              the arm whose armpit is higher, up to its armpit slice.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <vector>

#include "core/point_cloud.h"
#include "core/result.h"
#include "core/segments.h"

namespace bodyskin {

struct Landmarks {
  Eigen::Vector3d head_top, c7;  // top of the head; seventh cervical vertebra
  Eigen::Vector3d left_armpit, right_armpit, crotch;
  Eigen::Vector3d left_hand, right_hand;  // ends of the arms
  Eigen::Vector3d left_foot, right_foot;  // ends of the legs (lowest points)
  Eigen::Vector3d forward;                // unit, horizontal: the way the subject faces
  Eigen::Vector3d left;                   // unit, horizontal: the subject's left (= up x forward)
  bool facing_found = true;               // false: forward is a convention (see segment.cpp)
  // The axis along which each arm is cut from the shoulders and gridded, unit, from the
  // armpit toward the hand: -Z for arms down (horizontal cuts at the armpit). Arms held out
  // sideways (a T-pose): their own axis, each cut by the plane through its armpit across it.
  bool arms_held_out = false;
  Eigen::Vector3d left_arm_axis{0, 0, -1}, right_arm_axis{0, 0, -1};
};

// Slice index of each landmark (slice k has its centre at Segmentation::slice_z(k)).
struct LandmarkSlices {
  int head_top = 0, c7 = 0;
  int left_armpit = 0, right_armpit = 0;  // highest slice where the arm is separate
  int crotch = 0;                         // highest slice where the legs are separate
  int left_hand = 0, right_hand = 0;      // lowest slice of each arm
  int left_foot = 0, right_foot = 0;      // lowest slice of each leg
};

// Inclusive slice range of a segment's points (first <= last when it has points).
struct SliceRange {
  int first = 0, last = -1;
};

struct SegmentOptions {
  double slice_mm = 0;  // slice thickness; 0: from the data (the scanner's own levels, else
                        // 5 mm, and 10 or 15 mm when 5 mm slices fall apart: segment.cpp)
  double gap_mm = 0;    // 2D single-linkage gap in a slice; 0: from the point spacing
};

struct Segmentation {
  std::vector<Segment> label;  // per input point
  Landmarks landmarks;
  double slice_mm = 0;  // the slice thickness used

  // The slices: point i lies in slice[i], 0 = lowest; slice k is centred at
  // slice_z(k) and covers slice_z(k) -+ slice_mm / 2.
  std::vector<int> slice;  // per input point
  int slices = 0;          // number of slices (max index + 1)
  double slice_z0 = 0;     // centre of slice 0, mm
  double gap_mm = 0;       // the in-slice linkage gap used
  double slice_z(int k) const { return slice_z0 + k * slice_mm; }

  LandmarkSlices landmark_slices;
  int torso_top_slice = 0;                        // = min(left_armpit, right_armpit) slice
  std::array<SliceRange, kSegmentCount> range{};  // by index_of(Segment)
};

// What segment_body measured on its way, as far as it got: on success, and on failure the
// figures a failed run reports (reconstruct.h). Zero where it did not get to.
struct SegmentFigures {
  double height_mm = 0, span_mm = 0;  // robust extents: vertical, widest horizontal
  int slices = 0;
  double slice_mm = 0;
  double gap_mm = 0;              // the in-slice linkage gap of the last clustering
  int clusterings = 0;            // clusterings run (each a wider gap, when the body fell apart)
  std::size_t clusters = 0;       // in all slices, at the last gap
  std::size_t branches = 0;       // of the merge tree at the last gap, short ones included
  std::size_t long_branches = 0;  // those long enough to be a limb, a torso or a part
};

// Precondition: `body` is cleaned (clean/clean.h), mm, Z up. O(n log n). `figures`, when
// given, is filled as far as the function gets, also when it fails.
Result<Segmentation> segment_body(const PointCloud& body, const SegmentOptions& options = {},
                                  SegmentFigures* figures = nullptr);

}  // namespace bodyskin
