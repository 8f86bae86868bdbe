// clean_points: the three stages of paper section 3.3 in its order (clean_stages.h,
// one file each), and the report; clean_scan: those and the check that a body is left.
#include "clean/clean.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "clean/clean_stages.h"

namespace bodyskin {
namespace {

using clean_detail::Ids;

bool finite(const Eigen::Vector3d& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
}

}  // namespace

Result<CleanResult> clean_points(const PointCloud& scan, const CleanOptions& options) {
  if (scan.empty()) return reconstruct_error("clean: the scan is empty");
  const std::size_t n = scan.size();
  if (n > std::numeric_limits<std::uint32_t>::max()) {
    return reconstruct_error("clean: more than 2^32 points (" + std::to_string(n) + ")");
  }
  CleanResult out;
  CleanReport& report = out.report;
  report.input = n;

  // Points without a position cannot be placed by any stage: counted as outliers.
  Ids alive;
  alive.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (finite(scan.positions[i])) {
      alive.push_back(static_cast<std::uint32_t>(i));
    } else {
      ++report.outliers;
    }
  }

  // Stage 1: intensity.
  const bool has_intensity = scan.has_intensity() && scan.intensity.size() == n;
  if (has_intensity) {
    std::optional<double> threshold;
    if (options.min_intensity) {
      threshold = double(*options.min_intensity);
    } else {
      std::vector<float> values;
      values.reserve(alive.size());
      for (const std::uint32_t i : alive) values.push_back(scan.intensity[i]);
      threshold = clean_detail::intensity_valley_threshold(values);
    }
    if (threshold) {
      report.intensity_used = true;
      report.intensity_threshold = static_cast<float>(*threshold);
      Ids bright;
      bright.reserve(alive.size());
      for (const std::uint32_t i : alive) {
        // A reading without a valid intensity (NaN, infinite) cannot be told from a
        // secondary reflection: dropped with them. Kept, a third of NaN intensities let a
        // third of the secondaries through (area +5 % on the sample).
        const float v = scan.intensity[i];
        if (!std::isfinite(v) || double(v) < *threshold) {
          ++report.low_intensity;
        } else {
          bright.push_back(i);
        }
      }
      alive.swap(bright);
    }
  }

  // Stage 2: floor and walls.
  bool floor_found = false;
  if (options.spatial) {
    clean_detail::SpatialResult spatial =
        clean_detail::remove_walls_and_floor(scan.positions, alive);
    report.floor = spatial.floor;
    report.walls = spatial.walls;
    floor_found = spatial.floor_fit.found;
    report.floor_z_mm = spatial.floor_fit.z_mm;
    alive.swap(spatial.kept);
  }

  // Stage 3: proximity.
  if (options.proximity) {
    clean_detail::ProximityResult proximity = clean_detail::remove_outliers(scan.positions, alive);
    report.outliers += proximity.outliers;
    alive.swap(proximity.kept);
  }

  report.kept = alive.size();
  out.kept = std::move(alive);
  out.body.positions.reserve(out.kept.size());
  if (scan.has_intensity()) out.body.intensity.reserve(out.kept.size());
  double lowest = std::numeric_limits<double>::infinity();
  for (const std::uint32_t i : out.kept) {
    out.body.positions.push_back(scan.positions[i]);
    if (has_intensity) out.body.intensity.push_back(scan.intensity[i]);
    lowest = std::min(lowest, scan.positions[i].z());
  }
  if (!floor_found && !out.kept.empty()) report.floor_z_mm = lowest;
  return out;
}

Status check_body_points(const CleanReport& report) {
  if (report.kept >= kMinBodyPoints) return ok_status();
  return reconstruct_error(
      "clean: only " + std::to_string(report.kept) + " of " + std::to_string(report.input) +
      " points are left (" + std::to_string(report.low_intensity) + " low intensity, " +
      std::to_string(report.walls) + " walls, " + std::to_string(report.floor) + " floor, " +
      std::to_string(report.outliers) + " outliers); a body needs at least " +
      std::to_string(kMinBodyPoints));
}

Result<CleanResult> clean_scan(const PointCloud& scan, const CleanOptions& options) {
  auto cleaned = clean_points(scan, options);
  BODYSKIN_TRY(cleaned);
  BODYSKIN_RETURN_IF_ERROR(check_body_points(cleaned->report));
  return cleaned;
}

}  // namespace bodyskin
