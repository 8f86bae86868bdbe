// The count of a typical point's cell: of cells holding `counts` points, the count at which
// the cells no fuller than it hold share `q` of all the points (each cell weighted by its
// own count). 0 for no cells. Used for the voxel thresholds of clean's wall filter and of
// the up axis's densest points (core/axes.cpp).
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

namespace bodyskin {

inline std::size_t point_weighted_quantile(std::vector<std::size_t> counts, double q) {
  std::size_t total = 0;
  for (const std::size_t n : counts) total += n;
  std::sort(counts.begin(), counts.end());
  std::size_t seen = 0;
  for (const std::size_t n : counts) {
    seen += n;
    if (static_cast<double>(seen) >= q * static_cast<double>(total)) return n;
  }
  return counts.empty() ? std::size_t{0} : counts.back();
}

}  // namespace bodyskin
