// Is the reconstruction a plausible standing human? Checks that turn a wrong figure that
// would otherwise pass as success into a warning (issue 11: a 2.3 m body whose booth
// walls were merged into it came out 13.8 m2 and "watertight"). Warnings, not errors:
// real subjects can be far from average (an amputee's legs differ), and the figures are
// still the surface's own.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "core/segments.h"

namespace bodyskin {

struct Reconstruction;

// The figures the checks read, mm.
struct PlausibilityFigures {
  double height_mm = 0;  // top of the head above the floor (or the lowest body point)
  double area_mm2 = 0;
  double volume_mm3 = 0;  // 0 when the surface is not watertight: not checked then
  std::array<double, kSegmentCount> segment_area_mm2{};
};

// Standing adults and children: 0.5 to 2.5 m.
inline constexpr double kMinHeightMm = 500, kMaxHeightMm = 2500;
// Body-mass index at the extremes seen in clinics (severe anorexia, super-obesity): with
// the height it bounds the weight, the weight bounds the volume (body density
// 0.9-1.1 kg/L) and, by Mosteller's BSA = sqrt(height_cm * weight_kg / 3600) with a
// 15 % margin for that formula's own error, the area.
inline constexpr double kMinBmi = 12, kMaxBmi = 60;
inline constexpr double kMinDensityKgPerL = 0.9, kMaxDensityKgPerL = 1.1;
inline constexpr double kBsaMargin = 0.15;
// Left against right (legs, arms): the larger area over the smaller. Healthy bodies differ
// by a few per cent, the reconstructed MakeHuman bodies by under 5 %; a dense scan whose
// walls leaked into one leg gave 1.23.
inline constexpr double kMaxLimbAreaRatio = 1.2;

PlausibilityFigures plausibility_figures(const Reconstruction& r);

// One sentence per failed check (empty: plausible), each naming the figure and the range.
std::vector<std::string> plausibility_warnings(const PlausibilityFigures& f);

}  // namespace bodyskin
