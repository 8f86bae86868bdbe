// Grid stage (paper section 3.3): one body segment as a deformed cylinder.
//
// The segment's points are cut into horizontal slices. Each slice gets a frame (a
// centre on the medial axis and a horizontal core segment of half-length h along the
// body's left-right axis e, or its front-back axis f where the section is longer that
// way (feet, hands); h = 0 for round sections) and every point gets capsule
// coordinates (sigma, r): sigma in [0, 1) runs once around the core counter-clockwise
// seen from above, r is the distance from the core. For h = 0 these are the paper's
// local cylindrical coordinates (sigma = theta / 2 pi); h > 0 keeps wide sections
// (shoulders with the upper arms) single-valued in sigma where a polar ray would graze
// them. Then, as in the paper: theta-sector binning, the median radius per sector,
// gaps (occlusions) filled by linear interpolation around the slice and between
// slices ("data complement"), and mean-filter smoothing.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/result.h"

namespace bodyskin {

struct FieldOptions {
  double slice_mm = 5.0;   // slice thickness
  int sectors = 64;        // sigma bins per slice, at most (fewer where the data are sparse)
  int smooth_passes = -1;  // 3 x 3 mean filter passes over (sigma, z); -1: from the noise
  // Sectors without points take the radius where their ray meets the straight chord
  // between the sectors with points either side, in the slice's plane, rather than the
  // radii interpolated along sigma: a gap cut by a plane (a held-out arm's) fills along
  // the plane.
  bool fill_chords = false;
};

// The left-right axis e (unit, horizontal) and f = up x e... here f = z x e rotated so
// that (e, f, z) is right-handed: f = z.cross(e).
// `up` is the tube's axis: its slices are across it, "z" (heights, z0, z1) is p . up. Z for
// every segment but an arm held out sideways (a T-pose: its axis from the hand to the
// armpit); e is then taken across `up` (e - (e . up) up, which must not be ~0).
struct FieldAxes {
  Eigen::Vector3d e{1, 0, 0};
  Eigen::Vector3d up{0, 0, 1};
};

class CylinderField {
 public:
  // Points of one segment, mm, Z up, kept where z0 <= p . axes.up <= z1. Fails
  // (kReconstruct) when fewer than three slices hold enough points. Points in and out are
  // the body's (world) coordinates; heights are along axes.up.
  static Result<CylinderField> build(const std::vector<Eigen::Vector3d>& points, double z0,
                                     double z1, const FieldAxes& axes, const FieldOptions& options,
                                     const char* name);

  // The surface point at (sigma, z); sigma wraps, z is clamped to [z0, z1].
  Eigen::Vector3d eval(double sigma, double z) const;
  // The sigma of a point, in the frame of the slice at its height.
  double sigma_of(const Eigen::Vector3d& p) const;
  // The medial axis at z (a point of the body).
  Eigen::Vector3d centre(double z) const;
  // The sigmas of `cols` grid columns around the section at z, the first at sigma0,
  // increasing. Even steps of sigma (arc length of the capsule) on round sections; on
  // elongated ones (a foot: heel to toe two or three times its width) `share` of the
  // columns are placed by the outline's turning instead, so that the toes' round front,
  // where the outline turns fastest, gets the columns an even spacing spends on the
  // nearly straight sides.
  std::vector<double> column_sigmas(double z, int cols, double sigma0, double share) const;
  // Mean circumference at z, mm.
  double perimeter(double z) const;

  // Heights of the rows of a grid from z0 to z1 (both included, z0 < z1), spaced
  // about `spacing` apart along the surface rather than in z: where the outline
  // changes fast with height (the top of the foot, under the chin, the top of the
  // head) rows come closer together, so that patches are about as long as they are
  // wide and follow the profile. At least min_rows + 1 rows.
  std::vector<double> row_heights(double z0, double z1, double spacing, int min_rows) const;

  double z0() const { return z0_; }
  double z1() const { return z1_; }
  double filled_fraction() const { return filled_fraction_; }  // sectors with data
  double noise_mm() const { return noise_mm_; }                // estimated range noise, 1 sigma
  int smooth_passes() const { return smooth_passes_; }         // mean-filter passes applied

 private:
  struct Builder;  // build's steps and the state they share (cylinder_field.cpp)
  struct Frame {
    Eigen::Vector2d centre;
    double half_length = 0;  // h: > 0 core along e, < 0 along f (see cylinder_field.cpp)
    double ref_radius = 1;   // rho: the caps' share of sigma
  };
  Frame frame_at(double z) const;
  // Tube coordinates (slices across z) of a body point and back: the identity for a Z axis.
  Eigen::Vector3d to_local(const Eigen::Vector3d& p) const {
    return rotated_ ? Eigen::Vector3d(to_local_ * p) : p;
  }
  Eigen::Vector3d to_body(const Eigen::Vector3d& q) const {
    return rotated_ ? Eigen::Vector3d(to_local_.transpose() * q) : q;
  }
  Eigen::Vector3d eval_local(double sigma, double z) const;
  // The slices a, b = a or a + 1 around z and the weight t of b.
  void slice_position(double z, int* a, int* b, double* t) const;
  double radius_at(double sigma, double z) const;

  double z0_ = 0, z1_ = 0, step_ = 5;
  int sectors_ = 64;
  Eigen::Vector2d e_{1, 0}, f_{0, 1};
  bool rotated_ = false;                                    // axes.up is not Z
  Eigen::Matrix3d to_local_ = Eigen::Matrix3d::Identity();  // rows: the tube's x, y, z
  std::vector<Frame> frames_;
  std::vector<double> slice_z_;  // per slice, increasing
  std::vector<double> radius_;   // slices x sectors, row-major
  double filled_fraction_ = 0;
  double noise_mm_ = 0;
  int smooth_passes_ = 0;
};

}  // namespace bodyskin
