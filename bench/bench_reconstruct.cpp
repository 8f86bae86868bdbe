// Whole-pipeline cost: reconstruct() on three simulated scans of the bundled body
// (samples/mh_body_neutral.obj): the sample-like scan (default scanner, ~70k points),
// a dense one (~200k) and a 1M-point one. Target: a 1M-point scan in under 1.5 s on
// one core, with cost growing linearly in the number of points. Then two mesh inputs as a
// body scanner's software writes them (tests/data/meshes/mh_neutral_10k.ply and _15k, read
// by read_scan as the CLI reads them): their cost is the surface sampled (~250k points),
// not the vertices, so they stay out of the per-point fit.
//
//   bench_reconstruct [--benchmark_filter=...]   (build in Release)
//
// Each scan is simulated once, on first use, outside the timed region; every
// iteration reconstructs a fresh copy of it (copied while the timer is paused). The
// counters are the per-stage means of Reconstruction::timings_ms over the
// iterations, the input point count and points/s. After the table a summary prints,
// per scan, the total, points/s and ms per point relative to the smallest scan.
// The pipeline starts no threads: everything runs on one core.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/axes.h"
#include "core/point_cloud.h"
#include "core/tri_mesh.h"
#include "io/mesh_reader.h"
#include "io/scan_reader.h"
#include "reconstruct/reconstruct.h"
#include "simulate/body_line_scanner.h"
#include "simulate/placement.h"

namespace {

using bodyskin::PointCloud;
using bodyskin::ScannerOptions;

constexpr double kTargetMsPer1M = 1500.0;

struct ScanSpec {
  const char* name;
  int leds;
  double step_mm;
  int iterations;
  const char* mesh = nullptr;  // a mesh file of tests/data/meshes instead of a simulated scan
};

// Point counts (seed 1): 69,720; 199,095; 997,557.
constexpr ScanSpec kScans[] = {
    {"sample_70k", ScannerOptions{}.leds, ScannerOptions{}.step_mm, 10},  // default scanner
    {"dense_200k", 64, 3.5, 10},
    {"dense_1M", 160, 1.75, 5},
    {"mesh_10k", 0, 0, 10, "mh_neutral_10k.ply"},
    {"mesh_15k", 0, 0, 10, "mh_neutral_15k.ply"},
};
constexpr std::size_t kScanCount = sizeof kScans / sizeof kScans[0];

std::string benchmark_name(const ScanSpec& s) { return std::string("BM_Reconstruct/") + s.name; }

struct Body {
  bodyskin::TriMesh mesh;
  std::string error;  // empty when the mesh is ready
};

const Body& body() {
  static const Body b = [] {
    Body out;
    const std::string path = std::string(BODYSKIN_SAMPLES_DIR) + "/mh_body_neutral.obj";
    auto m = bodyskin::read_mesh(path);
    if (!m.ok()) {
      out.error = m.error().message;
      return out;
    }
    out.mesh = std::move(*m);
    auto ax =
        bodyskin::normalize_axes(out.mesh.vertices, bodyskin::Units::kMetres, bodyskin::UpAxis::kY);
    if (!ax.ok()) {
      out.error = path + ": " + ax.error().message;
      return out;
    }
    bodyskin::stand_in_scanner(out.mesh, {});
    return out;
  }();
  return b;
}

struct Scan {
  PointCloud cloud;
  std::string error;  // a mesh input that could not be read
  double simulate_ms = 0;
  // From the last reconstruction, to show that every size did the same work.
  std::size_t body_points = 0, patches = 0;
  double volume_l = 0;
};

// Simulated once per process, on first use (outside the timed loop).
Scan& scan(std::size_t i) {
  static std::optional<Scan> scans[kScanCount];
  if (!scans[i] && kScans[i].mesh) {
    auto read = bodyskin::read_scan(std::string(BODYSKIN_MESHES_DIR) + "/" + kScans[i].mesh);
    Scan out;
    if (read.ok()) {
      out.cloud = std::move(*read);
    } else {
      out.error = read.error().message;
    }
    scans[i] = std::move(out);
  }
  if (!scans[i]) {
    ScannerOptions o;
    o.leds = kScans[i].leds;
    o.step_mm = kScans[i].step_mm;
    const auto t0 = std::chrono::steady_clock::now();
    bodyskin::SimulatedScan s = bodyskin::simulate_scan(body().mesh, o);
    Scan out;
    out.simulate_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    out.cloud = std::move(s.cloud);
    scans[i] = std::move(out);
  }
  return *scans[i];
}

// Stage names in pipeline order as first reported, a stage first seen later at the end.
std::vector<std::string>& stage_order() {
  static std::vector<std::string> order;
  return order;
}

std::string counter_name(std::string stage) {
  for (char& c : stage) {
    if (c == '+') c = '_';
  }
  return stage + "_ms";
}

// The pipeline before issue 14's additions (no fit stage, no untangle stage and its
// crossings checks, no shoulder blend): the baseline its cost is measured against in the same run
// (at most 1.5x asked).
bodyskin::ReconstructOptions baseline_options() {
  bodyskin::ReconstructOptions o;
  o.fit.enabled = false;
  o.check_crossings = false;
  o.join.shoulder_blend_mm = 0;
  return o;
}

std::string baseline_name(const ScanSpec& s) { return std::string("BM_Baseline/") + s.name; }

void BM_Reconstruct(benchmark::State& state, std::size_t index, bool baseline) {
  bodyskin::ReconstructOptions options = baseline_options();
  if (!baseline) {  // as `bodyskin reconstruct` runs it
    options = bodyskin::ReconstructOptions{};
    options.check_crossings = true;
  }
  if (!body().error.empty()) return state.SkipWithError(body().error.c_str());
  Scan& s = scan(index);
  if (!s.error.empty()) return state.SkipWithError(s.error.c_str());
  const auto points = static_cast<double>(s.cloud.size());
  std::map<std::string, double> stage_ms;  // summed over iterations
  for (auto _ : state) {
    state.PauseTiming();
    PointCloud copy = s.cloud;
    std::optional<bodyskin::Result<bodyskin::Reconstruction>> r;
    state.ResumeTiming();
    r.emplace(bodyskin::reconstruct(std::move(copy), options));
    state.PauseTiming();
    if (!r->ok()) {
      state.ResumeTiming();
      state.SkipWithError(r->error().message.c_str());
      break;
    }
    const bodyskin::Reconstruction& rec = **r;
    if (baseline) {  // the baseline's own figures do not enter the per-stage table
      r.reset();
      state.ResumeTiming();
      continue;
    }
    for (const auto& [stage, ms] : rec.timings_ms) {  // a mesh input adds its sample stage
      auto& order = stage_order();
      if (std::find(order.begin(), order.end(), stage) == order.end()) order.push_back(stage);
    }
    for (const auto& [stage, ms] : rec.timings_ms) stage_ms[stage] += ms;
    benchmark::DoNotOptimize(rec.measures);
    s.body_points = rec.clean.body.size();
    s.patches = rec.patches.surface.patches.size();
    s.volume_l = rec.measures.volume_mm3 / 1e6;
    r.reset();  // free the reconstruction outside the timed region
    state.ResumeTiming();
  }
  if (state.error_occurred() || baseline) return;
  for (const auto& [stage, ms] : stage_ms) {
    state.counters[counter_name(stage)] =
        benchmark::Counter(ms, benchmark::Counter::kAvgIterations);
  }
  state.counters["input_points"] = points;
  state.counters["points/s"] = benchmark::Counter(points * static_cast<double>(state.iterations()),
                                                  benchmark::Counter::kIsRate);
}

// Console output plus, per benchmark, the real time and the stage counters.
class SummaryReporter : public benchmark::ConsoleReporter {
 public:
  struct Entry {
    double seconds = 0;  // real time summed over iterations (and repetitions)
    double cpu_seconds = 0;
    double iterations = 0;
    double points = 0;
    std::map<std::string, double> stage_ms;  // mean per iteration (last run)
  };

  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.error_occurred || r.iterations <= 0 || r.run_type != Run::RT_Iteration) continue;
      Entry& e = entries_[r.run_name.function_name];
      e.seconds += r.real_accumulated_time;
      e.cpu_seconds += r.cpu_accumulated_time;
      e.iterations += static_cast<double>(r.iterations);
      for (const auto& [name, counter] : r.counters) {
        if (name == "input_points") {
          e.points = counter.value;
        } else if (name.size() > 3 && name.compare(name.size() - 3, 3, "_ms") == 0) {
          e.stage_ms[name] = counter.value;
        }
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }

  const Entry* find(const std::string& name) const {
    const auto it = entries_.find(name);
    return it == entries_.end() ? nullptr : &it->second;
  }

 private:
  std::map<std::string, Entry> entries_;
};

void print_summary(const SummaryReporter& reporter) {
  std::printf(
      "\nSingle-threaded: the pipeline starts no threads, so every figure is one core's.\n"
      "Real time per reconstruct(), the scan copied in while the timer is paused.\n\n");
  std::printf("%-11s %5s %5s %9s %7s %9s %9s %10s %8s %8s %8s %6s\n", "scan", "leds", "step",
              "points", "sim ms", "total ms", "cpu ms", "points/s", "ms/pt x", "kept", "patches",
              "vol L");
  double base_ms_per_point = 0;
  const SummaryReporter::Entry* largest = nullptr;
  std::vector<std::pair<double, double>> fit;  // (points, ms)
  for (std::size_t i = 0; i < kScanCount; ++i) {
    const SummaryReporter::Entry* e = reporter.find(benchmark_name(kScans[i]));
    if (!e || e->iterations <= 0 || e->points <= 0) continue;
    const double ms = e->seconds * 1e3 / e->iterations;
    const double ms_per_point = ms / e->points;
    if (base_ms_per_point == 0) base_ms_per_point = ms_per_point;
    const Scan& s = scan(i);
    if (kScans[i].mesh) {  // vertices in, a sampled surface reconstructed: no per-point figure
      std::printf("%-11s %5s %5s %9.0f %7s %9.1f %9.1f %10s %8s %8zu %8zu %6.2f\n", kScans[i].name,
                  "-", "-", e->points, "-", ms, e->cpu_seconds * 1e3 / e->iterations, "-", "-",
                  s.body_points, s.patches, s.volume_l);
      continue;
    }
    std::printf("%-11s %5d %5.2f %9.0f %7.0f %9.1f %9.1f %10.0f %8.2f %8zu %8zu %6.2f\n",
                kScans[i].name, kScans[i].leds, kScans[i].step_mm, e->points, s.simulate_ms, ms,
                e->cpu_seconds * 1e3 / e->iterations, e->points / (ms / 1e3),
                ms_per_point / base_ms_per_point, s.body_points, s.patches, s.volume_l);
    if (!largest || e->points > largest->points) largest = e;
    fit.emplace_back(e->points, ms);
  }
  if (base_ms_per_point == 0) return;
  std::printf(
      "(total and points/s: real time; ms/pt x: ms per point relative to the first scan listed,\n"
      " 1.00 = proportional; kept: body points after clean, for a mesh the surface samples;\n"
      " sim ms: simulation, not timed; mesh_*: points are the file's vertices)\n");

  // Least-squares line total = a + b * points: a is the cost that does not grow with
  // the scan, b the cost per point; linear growth shows as small residuals.
  if (fit.size() >= 2) {
    double mx = 0, my = 0;
    for (const auto& [x, y] : fit) mx += x, my += y;
    mx /= static_cast<double>(fit.size());
    my /= static_cast<double>(fit.size());
    double sxx = 0, sxy = 0;
    for (const auto& [x, y] : fit) sxx += (x - mx) * (x - mx), sxy += (x - mx) * (y - my);
    const double b = sxy / sxx, a = my - b * mx;
    std::printf("fit: total ms = %.1f + %.4f us/point * points; residuals", a, b * 1e3);
    for (const auto& [x, y] : fit) std::printf(" %+.1f", y - (a + b * x));
    std::printf(" ms\n");
  }

  // Per-stage means, ms and share of the stages' sum.
  std::printf("\nper-stage mean ms (share of the stages' sum)\n%-11s", "scan");
  for (const std::string& stage : stage_order()) std::printf(" %17s", stage.c_str());
  std::printf("\n");
  for (std::size_t i = 0; i < kScanCount; ++i) {
    const SummaryReporter::Entry* e = reporter.find(benchmark_name(kScans[i]));
    if (!e || e->iterations <= 0) continue;
    double sum = 0;
    for (const auto& [name, ms] : e->stage_ms) sum += ms;
    std::printf("%-11s", kScans[i].name);
    for (const std::string& stage : stage_order()) {
      const auto it = e->stage_ms.find(counter_name(stage));
      const double ms = it == e->stage_ms.end() ? 0.0 : it->second;
      std::printf(" %9.1f (%4.1f%%)", ms, sum > 0 ? 100.0 * ms / sum : 0.0);
    }
    std::printf("\n");
  }

  // Against the baseline of the same run.
  std::printf(
      "\nagainst the pipeline without the fit stage, the untangle stage (its crossings checks "
      "too) and the shoulder blend (issue 14: at most 1.5x)\n");
  for (std::size_t i = 0; i < kScanCount; ++i) {
    const SummaryReporter::Entry* e = reporter.find(benchmark_name(kScans[i]));
    const SummaryReporter::Entry* b = reporter.find(baseline_name(kScans[i]));
    if (!e || !b || e->iterations <= 0 || b->iterations <= 0) continue;
    const double ms = e->seconds * 1e3 / e->iterations, base = b->seconds * 1e3 / b->iterations;
    std::printf("%-11s %9.1f ms vs %9.1f ms: x%.2f -> %s\n", kScans[i].name, ms, base, ms / base,
                ms / base <= 1.5 ? "met" : "NOT met");
  }

  if (largest) {
    const double ms = largest->seconds * 1e3 / largest->iterations;
    const double per_1m = ms * 1e6 / largest->points;
    std::printf(
        "\ntarget: 1M points in < %.0f ms on one core; largest scan %.0f points: %.1f ms"
        " (%.1f ms scaled to 1M points) -> %s\n",
        kTargetMsPer1M, largest->points, ms, per_1m, per_1m < kTargetMsPer1M ? "met" : "NOT met");
  }
}

}  // namespace

int main(int argc, char** argv) {
  for (std::size_t i = 0; i < kScanCount; ++i) {
    for (const bool baseline : {false, true}) {
      const std::string name = baseline ? baseline_name(kScans[i]) : benchmark_name(kScans[i]);
      benchmark::RegisterBenchmark(name.c_str(), BM_Reconstruct, i, baseline)
          ->Unit(benchmark::kMillisecond)
          ->Iterations(kScans[i].iterations)
          ->UseRealTime();
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  SummaryReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  print_summary(reporter);
  benchmark::Shutdown();
  return 0;
}
