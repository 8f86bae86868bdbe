// Grid stage (paper section 3.3): one body segment as a deformed cylinder, a radius (mm)
// per (sigma, z), sigma in [0, 1) once around the section counter-clockwise seen from
// above, z the height along the tube's axis; occlusions filled, noise smoothed.
// Slices, capsule coordinates, filling and smoothing: see the head of cylinder_field.cpp.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/result.h"

namespace bodyskin {

struct FieldOptions {
  double slice_mm = 5.0;   // slice thickness
  int sectors = 64;        // sigma bins per slice, at most (fewer where the data are sparse)
  int smooth_passes = -1;  // 3 x 3 mean filter passes over (sigma, z); -1: from the noise
  // Fill empty sectors along the straight chord between their neighbours with points
  // rather than by radii interpolated along sigma (cylinder_field.cpp, "Filling").
  bool fill_chords = false;
};

// e: the body's left-right axis (unit); f = up x e, so (e, f, up) is right-handed.
// up: the tube's axis (unit); slices are across it and heights (z, z0, z1) are p . up. Z but
// for an arm held out sideways; e is then taken across up, and e - (e . up) up must not be ~0.
struct FieldAxes {
  Eigen::Vector3d e{1, 0, 0};
  Eigen::Vector3d up{0, 0, 1};
};

class CylinderField {
 public:
  // Points of one segment, mm, body (world) coordinates, kept where z0 <= p . axes.up <= z1.
  // Fails (kReconstruct) when fewer than three slices hold enough points.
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
  // increasing: even steps on round sections; on elongated ones (a foot) up to `share`
  // (0..1) of the columns placed by the outline's turning (cylinder_field.cpp, "Columns").
  std::vector<double> column_sigmas(double z, int cols, double sigma0, double share) const;
  // Mean circumference at z, mm.
  double perimeter(double z) const;

  // Heights of the rows of a grid from z0 to z1 (both included, z0 < z1), about `spacing`
  // (mm) apart along the surface rather than in z; at least min_rows + 1 rows.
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
