// Benchmark of clean_scan on dense scans of the neutral MakeHuman body (the clean
// stage is sized for 1M points in well under 300 ms on one core; clean.h).
//
//   bench_clean [--benchmark_filter=...]
//
// Each case simulates the scan once (not timed), then times clean_scan. The counters
// give the scan's size and what each source kept, from the simulator's ground truth:
// body_lost_pct, walls_kept, floor_kept, secondary_kept, outliers_kept (all outliers,
// those within ~6 mm of the skin included: they are kept by design).
#include <benchmark/benchmark.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <utility>

#include "clean/clean.h"
#include "core/axes.h"
#include "io/mesh_reader.h"
#include "neutral_body.h"
#include "simulate/body_line_scanner.h"
#include "simulate/placement.h"

namespace bodyskin {
namespace {

const SimulatedScan* scan_for(int leds, double step_mm) {
  static std::map<std::pair<int, double>, SimulatedScan> scans;
  static const std::optional<TriMesh> body = load_neutral_body();
  if (!body) return nullptr;
  auto it = scans.find({leds, step_mm});
  if (it == scans.end()) {
    ScannerOptions o;
    o.leds = leds;
    o.step_mm = step_mm;
    it = scans.emplace(std::make_pair(leds, step_mm), simulate_scan(*body, o)).first;
  }
  return &it->second;
}

void BM_CleanScan(benchmark::State& state) {
  const int leds = static_cast<int>(state.range(0));
  const double step = static_cast<double>(state.range(1));
  const SimulatedScan* scan = scan_for(leds, step);
  if (!scan) {
    state.SkipWithError("mh_body_neutral.obj not found");
    return;
  }
  std::optional<CleanResult> last;
  for (auto _ : state) {
    Result<CleanResult> r = clean_scan(scan->cloud);
    if (!r.ok()) {
      state.SkipWithError(r.error().message.c_str());
      return;
    }
    benchmark::DoNotOptimize(r.value().kept.data());
    last = std::move(r).value();
  }
  std::array<double, 5> total{}, kept{};
  for (const PointSource s : scan->source) total[static_cast<std::size_t>(s)] += 1;
  for (const std::uint32_t i : last->kept) kept[static_cast<std::size_t>(scan->source[i])] += 1;
  const auto at = [](PointSource s) { return static_cast<std::size_t>(s); };
  state.counters["points"] = double(scan->cloud.size());
  state.counters["kept"] = double(last->kept.size());
  state.counters["body_lost_pct"] =
      100.0 * (1.0 - kept[at(PointSource::kBody)] / total[at(PointSource::kBody)]);
  state.counters["secondary_kept"] = kept[at(PointSource::kSecondary)];
  state.counters["walls_kept"] = kept[at(PointSource::kWall)];
  state.counters["floor_kept"] = kept[at(PointSource::kFloor)];
  state.counters["outliers_kept"] = kept[at(PointSource::kOutlier)];
  state.counters["outliers"] = total[at(PointSource::kOutlier)];
}

// {leds, step_mm}: the paper's scanner (70k points), and two dense ones (0.7M, 1.05M).
BENCHMARK(BM_CleanScan)
    ->Args({32, 5})
    ->Args({128, 2})
    ->Args({192, 2})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace bodyskin

BENCHMARK_MAIN();
