// Stage 1 of the clean (paper section 3.3): "about 40% of all points given by the
// scanner are low intensity readings due to secondary reflection, and can therefore be
// easily removed by an intensity thresholding operation throughout the whole data set".
//
// Where the threshold comes from. Scanners write intensity in their own scale (0-1,
// 0-255, 0-65535), so it is taken from the data: the histogram over the range of the
// values (so scaling all intensities scales the threshold and keeps the result), then
// the deepest valley between its two main modes.
//
// Why a valley and not Otsu. Otsu's threshold maximises the between-class variance of
// a two-class split; it is biased towards the heavier or broader class, and a third
// population between the two moves it. A body-line scan has exactly that: besides the
// dark secondary reflections and the bright body there are the booth's walls and floor
// (the simulator puts them at 0.3-0.7, overlapping the body's 0.55-0.95), a quarter or
// more of the points. Otsu then lands inside the wall range or even the body's dim tail
// (grazing-incidence skin, which the later stages need), and the result depends on how
// much wall the booth shows. The valley between the two main modes of a smoothed
// histogram stays in the gap that separates the secondary reflections from every real
// return, whatever the mix on either side; and the depth of that valley is also the
// test for "is there a second mode at all" (none: the stage is skipped), which Otsu
// does not give.
//
// The histogram's range. Not [min, max]: one wild value (3e38 among 70,000 points, a
// scanner's saturation code) would put every other value into the first bin and switch
// the stage off. The range is the kRangeQuantile..(1 - kRangeQuantile) quantiles of the
// finite values; values beyond them count in the end bins. Quantiles scale with the data,
// so the threshold still does.
//
// The two main modes: the global maximum of the smoothed histogram, and the local
// maximum separated from it by the most prominent valley (largest drop below the lower
// of the two peaks). The threshold is the middle of the valley's floor, so that it sits
// in the empty gap rather than at its edge.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "clean/clean_stages.h"

namespace bodyskin::clean_detail {
namespace {

// Fewer values than this make no histogram worth reading.
constexpr std::size_t kMinHistogramValues = 100;
// 128 bins resolve a gap of 1/100 of the range (the simulator's gap between the
// secondaries' 0.2 and the real returns' 0.3 is a tenth of it) and still hold ~500
// values per bin in a 64k-point scan.
constexpr int kBins = 128;
// Gaussian smoothing, sigma in bins: irons out the comb of integer-valued intensities
// (0-255 spread over 128 bins puts 1 or 2 levels in a bin) and the noise of a sparse
// histogram, while a gap of 10 bins keeps a valley near zero.
constexpr double kSmoothingBins = 2.0;
// A second mode counts when the valley between the two falls to at most this share of
// the lower peak. A clean split of secondary reflections has the valley near zero;
// 0.3 still tolerates some overlap but not the shoulder where the walls' flat range
// (0.3-0.7 in the simulator) meets the body's peak, which after smoothing is only a
// shallow dip (about half the lower peak).
constexpr double kMaxValleyRatio = 0.3;
// The floor of the valley: bins within this share of the peak-to-valley drop of its
// minimum, around the minimum. The threshold is its middle.
constexpr double kValleyFloorTolerance = 0.05;
// The share of values at either end left out of the histogram's range: up to 70 wild
// values in a 70k-point scan change nothing, while both modes (secondary reflections are
// about 40 % of a body-line scan, paper section 3.3) stay far inside it.
constexpr double kRangeQuantile = 1e-3;
// The body must stay: a split that would drop more than this share of the values is
// a bright minority (a reflector, a few outliers), not secondary reflections.
constexpr double kMaxLowFraction = 0.9;

std::vector<double> smooth(const std::vector<double>& h) {
  const int radius = static_cast<int>(std::ceil(3.0 * kSmoothingBins));
  std::vector<double> kernel;
  for (int d = -radius; d <= radius; ++d) {
    kernel.push_back(std::exp(-0.5 * d * d / (kSmoothingBins * kSmoothingBins)));
  }
  const int n = static_cast<int>(h.size());
  std::vector<double> s(h.size(), 0.0);
  for (int i = 0; i < n; ++i) {
    double sum = 0.0;
    for (int d = -radius; d <= radius; ++d) {
      const int j = i + d;
      if (j >= 0 && j < n)
        sum += kernel[static_cast<std::size_t>(d + radius)] * h[static_cast<std::size_t>(j)];
    }
    s[static_cast<std::size_t>(i)] = sum;
  }
  return s;
}

}  // namespace

std::optional<double> intensity_valley_threshold(std::span<const float> values) {
  std::vector<float> sorted;
  sorted.reserve(values.size());
  for (const float v : values) {
    if (std::isfinite(v)) sorted.push_back(v);
  }
  const std::size_t finite = sorted.size();
  if (finite < kMinHistogramValues) return std::nullopt;
  const auto quantile = [&](double q) {
    const auto k = static_cast<std::ptrdiff_t>(q * double(finite - 1));
    std::nth_element(sorted.begin(), sorted.begin() + k, sorted.end());
    return double(sorted[static_cast<std::size_t>(k)]);
  };
  const double lo = quantile(kRangeQuantile), hi = quantile(1.0 - kRangeQuantile);
  if (!(hi > lo)) return std::nullopt;

  const double width = (hi - lo) / kBins, per_width = kBins / (hi - lo);
  std::vector<double> h(kBins, 0.0);
  for (const float v : sorted) {
    const double x = std::clamp((double(v) - lo) * per_width, 0.0, double(kBins - 1));
    h[static_cast<std::size_t>(x)] += 1.0;
  }
  const std::vector<double> s = smooth(h);
  const auto at = [&](int i) { return s[static_cast<std::size_t>(i)]; };

  // Local maxima (a plateau counts once, at its left end).
  std::vector<int> peaks;
  for (int i = 0; i < kBins; ++i) {
    const bool left = i == 0 || at(i) > at(i - 1);
    int j = i;
    while (j + 1 < kBins && at(j + 1) == at(i)) ++j;
    const bool right = j + 1 == kBins || at(j + 1) < at(i);
    if (left && right && at(i) > 0.0) peaks.push_back(i);
    i = j;
  }
  if (peaks.size() < 2) return std::nullopt;
  const int top =
      *std::max_element(peaks.begin(), peaks.end(), [&](int a, int b) { return at(a) < at(b); });

  // The second mode: the peak with the most prominent valley towards the top one.
  int second = -1, valley = -1;
  double best_drop = 0.0;
  for (const int p : peaks) {
    if (p == top) continue;
    const int a = std::min(p, top), b = std::max(p, top);
    int v = a;
    for (int i = a; i <= b; ++i) {
      if (at(i) < at(v)) v = i;
    }
    const double drop = std::min(at(p), at(top)) - at(v);
    if (drop > best_drop) {
      best_drop = drop;
      second = p;
      valley = v;
    }
  }
  if (second < 0) return std::nullopt;
  const double lower_peak = std::min(at(second), at(top));
  if (at(valley) > kMaxValleyRatio * lower_peak) return std::nullopt;

  // Middle of the valley floor.
  const double floor_level = at(valley) + kValleyFloorTolerance * (lower_peak - at(valley));
  const int a = std::min(second, top), b = std::max(second, top);
  int first = valley, last = valley;
  while (first - 1 > a && at(first - 1) <= floor_level) --first;
  while (last + 1 < b && at(last + 1) <= floor_level) ++last;
  const double threshold = lo + 0.5 * (first + last + 1) * width;

  std::size_t below = 0;
  for (const float v : sorted) below += double(v) < threshold;
  if (double(below) > kMaxLowFraction * double(finite)) return std::nullopt;
  return threshold;
}

}  // namespace bodyskin::clean_detail
