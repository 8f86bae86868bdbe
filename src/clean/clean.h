// Clean (paper section 3.3): keep the points of the body's surface.
//
// Three stages, in the paper's order: (1) drop low-intensity points (secondary
// reflections, ~40 % of a body-line scan) below a threshold taken from the data's
// intensity histogram (scanners differ in scale), skipped when the scan has no
// intensity; (2) drop the scanner's walls and floor (spatial); (3) drop the remaining
// high-intensity outliers by proximity tests.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "core/point_cloud.h"
#include "core/result.h"

namespace bodyskin {

// A body is at least this many points after cleaning; fewer, and clean_scan fails.
// (The simulated scans of the MakeHuman bodies keep ~20 000 at the paper's 5 mm step,
// ~3 400 for a body scaled to 1.0 m at a 10 mm step: 500 is far below any real body,
// and well above what a stray cluster or a scan of the empty booth leaves.)
inline constexpr std::size_t kMinBodyPoints = 500;

struct CleanOptions {
  std::optional<float> min_intensity;  // overrides the histogram threshold
  bool spatial = true;                 // walls and floor
  bool proximity = true;               // outliers near the body
};

struct CleanReport {
  std::size_t input = 0;
  std::size_t low_intensity = 0;  // removed by stage 1 (below the threshold, or not finite)
  std::size_t walls = 0;          // removed by stage 2 (far from the body)
  std::size_t floor = 0;          // removed by stage 2 (the floor plane)
  std::size_t outliers = 0;       // removed by stage 3
  std::size_t kept = 0;
  bool intensity_used = false;
  float intensity_threshold = 0;  // when intensity_used
  double floor_z_mm = 0;          // height of the floor found (or the lowest body point)
};

struct CleanResult {
  PointCloud body;                  // the kept points, mm, Z up
  std::vector<std::uint32_t> kept;  // index in the input of each kept point
  CleanReport report;
};

// Precondition: `scan` is in mm, Z up (core/axes.h). Fails (kReconstruct, message
// starting "clean: ") when the scan is empty or fewer than kMinBodyPoints are left.
// Points with a non-finite position are counted as outliers; when stage 1 runs (a
// threshold from the histogram of the finite intensities, or min_intensity), a non-finite
// intensity is removed with the low ones. `min_intensity` is ignored when the scan has no
// intensity. `kept` is in increasing order; body.intensity is filled when the scan has one.
// = clean_points, then check_body_points.
Result<CleanResult> clean_scan(const PointCloud& scan, const CleanOptions& options = {});

// The three stages without the final check: the result however few points are left
// (report.kept may be below kMinBodyPoints), for a failed run to show what each stage
// removed and what was kept. Fails (kReconstruct) only as clean_scan does before any
// stage: an empty scan, more than 2^32 points.
Result<CleanResult> clean_points(const PointCloud& scan, const CleanOptions& options = {});

// kReconstruct ("clean: only K of N points are left (...); a body needs at least 500")
// when report.kept < kMinBodyPoints.
Status check_body_points(const CleanReport& report);

}  // namespace bodyskin
