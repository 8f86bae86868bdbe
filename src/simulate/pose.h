// Poses for the ground-truth bodies: the MakeHuman meshes stand with their legs well apart
// (the narrowest gap between the thighs, 40 mm or more below the crotch, 30-35 mm). Real subjects
// stand with their thighs 10-20 mm apart, or touching (issue 13, point 3): pose_legs brings the
// legs of a standing body mesh toward each other until the narrowest gap between them is a given
// width, so that scans of it (simulate --thigh-gap) test the crotch search on legs as close as a
// user's.
//
// The legs are moved sideways, each as a whole below kFullShiftBelowCrotchMm under the
// crotch, the shift fading smoothly to nothing kShiftFadeAboveCrotchMm above it, and, near
// the body's mid-plane, in proportion to the distance from it (so that the surface across
// the mid-plane, the perineum, is squeezed, not torn). The mesh keeps its vertices and
// triangles (closed stays closed); its area and volume change a little and are the new
// truth.
#pragma once

#include "core/result.h"
#include "core/tri_mesh.h"

namespace bodyskin {

struct LegPose {
  double crotch_z_mm = 0;  // the top of the gap between the legs (the lowest height where
                           // the surface crosses the body's mid-plane), from the floor
  double gap_mm = 0;       // the narrowest distance between the legs, from the feet up to
                           // kGapBelowCrotchMm under the crotch
  double gap_z_mm = 0;     // where it is narrowest
};

// The narrowest gap is measured up to this far below the crotch: above, the thighs meet.
inline constexpr double kGapBelowCrotchMm = 40.0;

// The legs of `mesh` as they are. Precondition: mm, Z up, standing on z = 0, the legs
// apart along x (stand_in_scanner before any turn).
Result<LegPose> measure_legs(const TriMesh& mesh);

// Moves the legs toward each other until their narrowest gap (LegPose::gap_mm) is `gap_mm`
// (within 0.5 mm). Fails, leaving `mesh` as it was, when the legs are not apart, are
// `gap_mm` or closer already (a usage error), or the gap cannot be reached without the
// surfaces crossing. Returns the legs after.
Result<LegPose> pose_legs(TriMesh& mesh, double gap_mm);

// Turns the arms of a standing body mesh `degrees` in the frontal plane about the shoulders
// (x = +-kShoulderXShare, z = kShoulderZShare of the height from the floor): positive brings
// them down toward the torso (the MakeHuman neutral body's arms, 40-45 degrees out, hang 14 mm from
// it at 28, 9 mm at 30), negative raises them (-50: about horizontal, a T-pose). The arm is
// every vertex further out than the shoulder and below kArmHighShare of the height that is
// joined by edges among such vertices to the upper arm (further out than the shoulder by
// kArmBlendMm, above kArmSeedShare of the height): the hands however low they hang, never the
// hips. The turn fades in over kArmBlendMm from the shoulder's x so that the surface does not
// tear. Precondition as measure_legs (the arms apart along x).
inline constexpr double kShoulderXShare = 0.11, kShoulderZShare = 0.80;
inline constexpr double kArmSeedShare = 0.60, kArmHighShare = 0.82, kArmBlendMm = 40.0;
void swing_arms(TriMesh& mesh, double degrees);

}  // namespace bodyskin
