// Step 1 of segment_body: slices. A body-line scanner measures in horizontal slices, so
// the z values of a scan take a few discrete levels; their spacing is the slice
// thickness, or as many levels as fit in kDefaultSliceMm are one slice when they are
// closer (issue 13: a dense scan thinned to a tenth of its points in one region kept its
// 1.5 mm levels, each holding a tenth of a ring there, whose outlines broke up). A scan
// whose z values are not discrete is binned into slices of kDefaultSliceMm.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "segment/segment_steps.h"

namespace bodyskin::segment_steps {
namespace {

// Slice thickness when the data has no discrete levels (the paper's 5 mm).
constexpr double kDefaultSliceMm = 5.0;
// z values are "discrete levels" when a sample holds at most this share of distinct
// values (a body-line scan has one level per ~60..3000 points) ...
constexpr double kMaxDistinctShare = 0.25;
// ... and 99% of all points lie within this share of the spacing from a level.
constexpr double kLevelTolerance = 0.1;
constexpr double kMinLevelSpacingMm = 0.1, kMaxLevelSpacingMm = 50.0;

}  // namespace

Slicing make_slices(const std::vector<Eigen::Vector3d>& p, double slice_mm) {
  Slicing s;
  double zmin = kInf;
  for (const auto& q : p) zmin = std::min(zmin, q.z());
  s.index.resize(p.size());
  const auto bin = [&](double step) {
    s.step = step;
    s.z0 = zmin + 0.5 * step;
    for (std::size_t i = 0; i < p.size(); ++i) {
      s.index[i] = static_cast<int>(std::floor((p[i].z() - zmin) / step));
    }
  };
  bool done = false;
  if (slice_mm > 0) {
    bin(slice_mm);
    done = true;
  } else {
    // Discrete levels? Look at a sample of the z values.
    const std::size_t stride = std::max<std::size_t>(1, p.size() / 65536);
    std::vector<double> z;
    for (std::size_t i = 0; i < p.size(); i += stride) z.push_back(p[i].z());
    std::sort(z.begin(), z.end());
    std::vector<double> levels;
    for (double v : z) {
      if (levels.empty() || v - levels.back() > 1e-9 * (1.0 + std::abs(v))) levels.push_back(v);
    }
    if (levels.size() >= 3 &&
        static_cast<double>(levels.size()) <= kMaxDistinctShare * static_cast<double>(z.size())) {
      std::vector<double> d;
      for (std::size_t i = 1; i < levels.size(); ++i) d.push_back(levels[i] - levels[i - 1]);
      const auto mid = d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2);
      std::nth_element(d.begin(), mid, d.end());
      const double step = *mid;
      if (step >= kMinLevelSpacingMm && step <= kMaxLevelSpacingMm) {
        std::size_t on_level = 0;
        for (std::size_t i = 0; i < p.size(); ++i) {
          const double k = std::round((p[i].z() - zmin) / step);
          s.index[i] = static_cast<int>(k);
          if (std::abs(p[i].z() - (zmin + k * step)) <= kLevelTolerance * step) ++on_level;
        }
        if (static_cast<double>(on_level) >= 0.99 * static_cast<double>(p.size())) {
          // Levels closer than kDefaultSliceMm are taken together, as many as fit in it.
          const int per_slice =
              std::max(1, static_cast<int>(std::floor(kDefaultSliceMm / step + 1e-9)));
          if (per_slice > 1) {
            for (int& k : s.index) k /= per_slice;
          }
          s.step = step * per_slice;
          s.z0 = zmin + 0.5 * (per_slice - 1) * step;
          s.levels = true;
          done = true;
        }
      }
    }
  }
  if (!done) bin(kDefaultSliceMm);
  s.count = 1 + *std::max_element(s.index.begin(), s.index.end());
  return s;
}

}  // namespace bodyskin::segment_steps
