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

struct CleanOptions {
  std::optional<float> min_intensity;  // overrides the histogram threshold
  bool spatial = true;                 // walls and floor
  bool proximity = true;               // outliers near the body
};

struct CleanReport {
  std::size_t input = 0;
  std::size_t low_intensity = 0;  // removed by stage 1
  std::size_t walls = 0;          // removed by stage 2 (far from the body)
  std::size_t floor = 0;          // removed by stage 2 (the floor plane)
  std::size_t outliers = 0;       // removed by stage 3
  std::size_t kept = 0;
  bool intensity_used = false;
  float intensity_threshold = 0;  // when intensity_used
  double floor_z_mm = 0;          // height of the floor found (or the lowest body point)
};

struct CleanResult {
  PointCloud body;                    // the kept points, mm, Z up
  std::vector<std::uint32_t> kept;    // index in the input of each kept point
  CleanReport report;
};

// Precondition: `scan` is in mm, Z up (core/axes.h). Fails (kReconstruct, stage
// "clean") when too few points are left to be a body.
Result<CleanResult> clean_scan(const PointCloud& scan, const CleanOptions& options = {});

}  // namespace bodyskin
