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
enum class UpAxis { kAuto, kZ, kY };

std::optional<Units> parse_units(std::string_view s);     // "mm" "cm" "m" "auto"
std::optional<UpAxis> parse_up_axis(std::string_view s);  // "z" "y" "auto"
const char* to_string(Units u);                           // "mm" "cm" "m" "auto"
const char* to_string(UpAxis u);                          // "z" "y" "auto"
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

struct AxesDecision {
  Units units = Units::kMillimetres;  // never kAuto
  UpAxis up = UpAxis::kZ;             // never kAuto
  bool units_detected = false;        // true when "auto" decided it
  bool up_detected = false;
  double height_in_units = 0.0;  // robust extent along the up axis, input units

  // e.g. "units m (auto, extent along up 1.666 m), up y (auto: tallest of y and z)"
  std::string describe() const;
};

// Decide units and up axis for `points` (input coordinates). Fails (kInput) on an
// empty cloud, and when "auto" units find no unit giving a scan extent in range.
Result<AxesDecision> decide_axes(const std::vector<Eigen::Vector3d>& points, Units units,
                                 UpAxis up);

// Convert in place to millimetres, Z up. Y up becomes Z up by a +90 degree rotation
// about X: (x, y, z) -> (x, -z, y), a proper rotation, so handedness is kept.
void apply_axes(std::vector<Eigen::Vector3d>& points, const AxesDecision& decision);

// decide_axes + apply_axes.
Result<AxesDecision> normalize_axes(std::vector<Eigen::Vector3d>& points, Units units, UpAxis up);

// Robust extent [q_low, q_high] quantiles of coordinate `axis` (0, 1, 2).
// Precondition: !points.empty().
double robust_extent(const std::vector<Eigen::Vector3d>& points, int axis);

}  // namespace bodyskin
