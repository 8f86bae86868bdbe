// Units and up axis of an input: decide them (from the body's extent when asked
// for "auto") and convert positions to the internal convention: millimetres,
// Z up, right-handed.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/result.h"

namespace bodyskin {

enum class Units { kAuto, kMillimetres, kCentimetres, kMetres };
// kMinusY: depth cameras and the clouds fused from them (OpenCV, PCL, KinectFusion)
// write x right, y down, z forward.
enum class UpAxis { kAuto, kZ, kY, kMinusY, kMinusZ };

std::optional<Units> parse_units(std::string_view s);     // "mm" "cm" "m" "auto"
std::optional<UpAxis> parse_up_axis(std::string_view s);  // "z" "y" "-y" "-z" "auto"
const char* to_string(Units u);                           // "mm" "cm" "m" "auto"
const char* to_string(UpAxis u);                          // "z" "y" "-y" "-z" "auto"
double millimetres_per_unit(Units u);                     // Precondition: u != kAuto

// A standing adult is 0.5-2.5 m tall (DESIGN.md; the plausibility warnings for the
// body itself use this range).
inline constexpr double kMinBodyHeightMm = 500.0;
inline constexpr double kMaxBodyHeightMm = 2500.0;
// "auto" looks for the unit in which the extent of the scan along the up axis falls
// in [kMinScanExtentMm, kMaxScanExtentMm]: a body plus what a booth adds to it (the
// floor, up to kMaxHeadroomMm of headroom above the head; the simulator leaves
// 100 mm). The range must stay narrower than a factor 10 (max/min = 6 here) so that
// mm, cm and m cannot both fit one extent.
inline constexpr double kMaxHeadroomMm = 500.0;
inline constexpr double kMinScanExtentMm = kMinBodyHeightMm;
inline constexpr double kMaxScanExtentMm = kMaxBodyHeightMm + kMaxHeadroomMm;
static_assert(kMaxScanExtentMm < 10.0 * kMinScanExtentMm,
              "the accepted extents of two units 10x apart must not overlap");
// Extents are taken between these quantiles so that a few stray points (outliers,
// a far wall) do not decide the units or the up axis.
inline constexpr double kExtentLowQuantile = 0.001;
inline constexpr double kExtentHighQuantile = 0.999;

// "auto" up, on a capture of a room (a depth camera's frame: a wall behind the body, the
// floor under it): planes holding at least kMinPlaneShare of the points within
// kPlaneTolerance of the largest extent, and little beside them, are found (RANSAC) and
// set aside; of the rest
// (the body), the taller of y and z is up, and a floor among the planes (normal within
// kMaxFloorTiltDeg of that axis) tells its sign: the body stands above it. Without a
// floor the axis is taken positive, as mesh formats and scanners write it.
inline constexpr double kMinPlaneShare = 0.02;
inline constexpr double kPlaneTolerance = 0.004;
// A plane is a wall or a floor when the band from kPlaneTolerance to kPlaneSweep times it
// on either side holds at most kMaxBesidePlane of its inliers (a slab through a body
// holds as much beside it as in it); its points within kPlaneSweep times the tolerance
// are set aside.
inline constexpr double kPlaneSweep = 3.0;
inline constexpr double kMaxBesidePlane = 0.5;
// And a room's plane reaches beyond the body: along its longest direction it spans
// kMinRoomPlaneSpan times the largest extent of the points off the planes, or more (a
// box's own faces are no room). Clouds of fewer points have no planes looked for.
inline constexpr double kMinRoomPlaneSpan = 1.5;
inline constexpr std::size_t kMinPlanePoints = 500;
inline constexpr int kMaxPlanes = 3;
inline constexpr double kMaxFloorTiltDeg = 12.0;
// The taller of y and z must be taller by this factor, or up cannot be told.
inline constexpr double kMinUpExtentRatio = 1.03;
// Without a room's planes, up is the taller of y and z of the whole cloud; where the two
// are within kAmbiguousUpRatio of each other (a booth's cylindrical wall, no plane, as wide
// as it is tall: heads 1 m from the axis, the wall 2.2 m across and 2.1 m high), of its
// densest points instead: those in cubes (kDenseCubes to the largest extent) holding at
// least a share of a typical cube's count (the point-weighted 90th percentile), the share
// the first of kDenseCubeShares whose points are kAmbiguousUpRatio taller one way than the
// other. Rays that miss the body see such a wall more sparsely than the body (1.6k
// against 8.5k points per m2), but unevenly: at 30 % or 50 % of the typical count its
// cubes near the heads stay, at 70 % the body alone (y 750 mm, z 1620 mm).
inline constexpr double kAmbiguousUpRatio = 1.15;
inline constexpr double kDenseCubes = 50.0;
inline constexpr double kDenseCubeShares[] = {0.3, 0.5, 0.7, 0.9};

struct AxesDecision {
  Units units = Units::kMillimetres;  // never kAuto
  UpAxis up = UpAxis::kZ;             // never kAuto
  bool units_detected = false;        // true when "auto" decided it
  bool up_detected = false;
  // Robust extent along the up axis, input units: of the body, without the planes set
  // aside (the floor, walls) when "auto" found some.
  double height_in_units = 0.0;
  int planes = 0;            // planes set aside by "auto" (a room's floor and walls)
  bool floor_found = false;  // one of them is the floor (it decided up's sign)
  // No floor told the sign; the body did: it is no standing body the + way up, and is,
  // turned over (reconstruct.cpp: segment).
  bool sign_from_body = false;
  double floor_tilt_deg = 0;  // the floor's normal from the up axis
  double plane_share = 0;     // of the points, on the planes
  // No planes, y and z as tall: up from the points in cubes holding this share of a
  // typical cube's count (kDenseCubeShares), else 0.
  double dense_share = 0;

  // e.g. "units m (auto, extent along up 1.666 m), up y (auto: tallest of y and z)"
  std::string describe() const;
};

// Decide units and up axis for `points` (input coordinates). Fails (kInput) on an
// empty cloud, when "auto" units find no unit giving a scan extent in range, and when
// "auto" up cannot tell y from z (both as tall, or the floor tilted from both): the
// messages ask for --units or --up.
Result<AxesDecision> decide_axes(const std::vector<Eigen::Vector3d>& points, Units units,
                                 UpAxis up);

// Convert in place to millimetres, Z up, by proper rotations about X (handedness kept):
// y up (x, y, z) -> (x, -z, y); -y up (x, z, -y); -z up (x, -y, -z).
void apply_axes(std::vector<Eigen::Vector3d>& points, const AxesDecision& decision);

// decide_axes + apply_axes.
Result<AxesDecision> normalize_axes(std::vector<Eigen::Vector3d>& points, Units units, UpAxis up);

// Robust extent [q_low, q_high] quantiles of coordinate `axis` (0, 1, 2).
// Precondition: !points.empty().
double robust_extent(const std::vector<Eigen::Vector3d>& points, int axis);

// The coordinate axis (0, 1, 2) of `up` and its sign. Precondition: up != kAuto.
int up_axis_index(UpAxis up);
double up_axis_sign(UpAxis up);

}  // namespace bodyskin
