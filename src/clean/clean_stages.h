// The three stages of clean_scan (clean.h), one file each, declared here so that the
// tests can drive each on its own (private to src/clean and tests/clean).
//
// Every stage takes the ids of the points still alive (indices into the scan, in
// increasing order), returns the ids it keeps (same order) and says how many it
// removed in which category.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace bodyskin::clean_detail {

// The median absolute deviation of a normal distribution times this is its sigma.
inline constexpr double kMadToSigma = 1.4826;

using Ids = std::vector<std::uint32_t>;

// ---- Stage 1: intensity (intensity.cpp) ----------------------------------------

// The threshold between the two main modes of the histogram of `values` (in their own
// scale), or nullopt when the histogram has no clear second mode (unimodal, constant,
// fewer than kMinHistogramValues finite values). Non-finite values are ignored.
std::optional<double> intensity_valley_threshold(std::span<const float> values);

// ---- Stage 2: spatial (spatial.cpp) --------------------------------------------

struct FloorFit {
  bool found = false;
  double z_mm = 0;     // height of the floor plane
  double band_mm = 0;  // half-thickness removed around it
};

struct SpatialResult {
  Ids kept;
  std::size_t floor = 0;  // removed as floor
  std::size_t walls = 0;  // removed as far from the body
  FloorFit floor_fit;
};

// Floor, then everything not connected to the body. Precondition: the positions of
// `alive` are finite (mm, Z up).
SpatialResult remove_walls_and_floor(const std::vector<Eigen::Vector3d>& positions,
                                     const Ids& alive);

// ---- Stage 3: proximity (proximity.cpp) ----------------------------------------

struct ProximityResult {
  Ids kept;
  std::size_t outliers = 0;
  double spacing_mm = 0;     // median distance of a point to its nearest neighbour
  double radius_mm = 0;      // neighbourhood of the plane test
  std::size_t suspects = 0;  // points tested against their neighbours' plane
  std::size_t thinning = 1;  // the reference holds one point in this many
  // Of the reference: the median count of neighbours within tau and within R, and the
  // counts a point needs (fewer within tau: a suspect; fewer within R: too few for a plane).
  std::size_t typical_neighbours = 0, typical_plane_neighbours = 0;
  std::size_t suspect_neighbours = 0, min_plane_neighbours = 0;
};

// The tolerances of stage 3 (proximity.cpp says why each default). "spacing" is the
// scan's median nearest-neighbour distance.
struct ProximityParams {
  double min_radius_mm = 15.0;  // R = max(min_radius_mm, radius_spacings x spacing)
  double radius_spacings = 5.0;
  double min_suspect_mm = 6.0;  // tau = max(min_suspect_mm, suspect_spacings x spacing)
  double suspect_spacings = 1.5;
  // A suspect has fewer than this share of the typical count of neighbours within tau
  // (at least one).
  double suspect_count_share = 0.1;
  std::size_t min_neighbours = 5;  // for a plane, and at least...
  double plane_count_share = 0.1;  // ...this share of the typical count within R
  // A denser scan is judged against a thinned reference with about this many points
  // within R of a typical point.
  std::size_t plane_neighbours = 80;
  double min_offset_mm = 6.0;  // an outlier is farther from the plane than this...
  double offset_sigmas = 3.5;  // ...and than this many RMS residuals of the plane
};

// Points off the local surface of their neighbours. Precondition as for stage 2.
ProximityResult remove_outliers(const std::vector<Eigen::Vector3d>& positions, const Ids& alive,
                                const ProximityParams& params = {});

}  // namespace bodyskin::clean_detail
