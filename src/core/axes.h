// Units and up axis of an input: decide them (from the body's extent when asked
// for "auto") and convert positions to the internal convention: millimetres,
// Z up, right-handed. How "auto" decides, and why these constants: see the head of axes.cpp.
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
// kMinusY: x right, y down, z forward (depth cameras: see the head of axes.cpp).
enum class UpAxis { kAuto, kZ, kY, kMinusY, kMinusZ };

std::optional<Units> parse_units(std::string_view s);     // "mm" "cm" "m" "auto"
std::optional<UpAxis> parse_up_axis(std::string_view s);  // "z" "y" "-y" "-z" "auto"
const char* to_string(Units u);                           // "mm" "cm" "m" "auto"
const char* to_string(UpAxis u);                          // "z" "y" "-y" "-z" "auto"
double millimetres_per_unit(Units u);                     // Precondition: u != kAuto

// A standing adult's height range, mm (DESIGN.md; also used by the plausibility warnings).
inline constexpr double kMinBodyHeightMm = 500.0;
inline constexpr double kMaxBodyHeightMm = 2500.0;
// "auto" units: the unit giving an extent along up in [kMinScanExtentMm, kMaxScanExtentMm]
// (mm: a body plus a booth's floor and headroom; the range under a factor 10, axes.cpp).
inline constexpr double kMaxHeadroomMm = 500.0;
inline constexpr double kMinScanExtentMm = kMinBodyHeightMm;
inline constexpr double kMaxScanExtentMm = kMaxBodyHeightMm + kMaxHeadroomMm;
static_assert(kMaxScanExtentMm < 10.0 * kMinScanExtentMm,
              "the accepted extents of two units 10x apart must not overlap");
// Extents are taken between these quantiles (fractions of the points).
inline constexpr double kExtentLowQuantile = 0.001;
inline constexpr double kExtentHighQuantile = 0.999;

// "auto" up (see the head of axes.cpp, "Auto up"). A room's plane holds kMinPlaneShare of
// the points within kPlaneTolerance x the largest extent, at most kMaxBesidePlane of that
// out to kPlaneSweep tolerances, and spans kMinRoomPlaneSpan x the body; at most kMaxPlanes,
// in clouds of kMinPlanePoints or more. A floor's normal: within kMaxFloorTiltDeg of up.
inline constexpr double kMinPlaneShare = 0.02;
inline constexpr double kPlaneTolerance = 0.004;
inline constexpr double kPlaneSweep = 3.0;
inline constexpr double kMaxBesidePlane = 0.5;
inline constexpr double kMinRoomPlaneSpan = 1.5;
inline constexpr std::size_t kMinPlanePoints = 500;
inline constexpr int kMaxPlanes = 3;
inline constexpr double kMaxFloorTiltDeg = 12.0;
// With planes, the taller of y and z must be taller by this factor, or up cannot be told.
inline constexpr double kMinUpExtentRatio = 1.03;
// Without planes, y and z within kAmbiguousUpRatio of each other: up from the densest
// points, in cubes (kDenseCubes to the largest extent) holding one of kDenseCubeShares
// (fractions) of a typical cube's count, tried in order.
inline constexpr double kAmbiguousUpRatio = 1.15;
inline constexpr double kDenseCubes = 50.0;
inline constexpr double kDenseCubeShares[] = {0.3, 0.5, 0.7, 0.9};

struct AxesDecision {
  Units units = Units::kMillimetres;  // never kAuto
  UpAxis up = UpAxis::kZ;             // never kAuto
  bool units_detected = false;        // true when "auto" decided it
  bool up_detected = false;
  // Robust extent along the up axis, input units (without the planes "auto" set aside).
  double height_in_units = 0.0;
  int planes = 0;            // planes set aside by "auto" (a room's floor and walls)
  bool floor_found = false;  // one of them is the floor (it decided up's sign)
  // No floor told up's sign; the body did, turned over (set by reconstruct.cpp: segment).
  bool sign_from_body = false;
  double floor_tilt_deg = 0;  // the floor's normal from the up axis
  double plane_share = 0;     // of the points, on the planes
  // The kDenseCubeShares entry that decided up, else 0.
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
