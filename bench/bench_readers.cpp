// Reader throughput: read_scan on a 1M-point binary PLY and on the same points as
// 4-column text, against plain iostream baselines over the same files.
//
//   bench_readers [--benchmark_filter=...]       (build in Release)
//
// The scan (seeded, body-scale, mm, with intensity) is generated once into a
// temporary folder and removed at exit. After the table, the ratio of each
// reader to its baseline is printed.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <Eigen/Core>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "core/point_cloud.h"
#include "io/ply_writer.h"
#include "io/scan_reader.h"

namespace {

namespace fs = std::filesystem;
using bodyskin::PointCloud;

constexpr std::size_t kPoints = 1'000'000;

struct Files {
  fs::path dir;
  std::string ply, text;
  std::uint64_t ply_bytes = 0, text_bytes = 0;
  bool ok = false;
};

Files& files() {
  static Files f = [] {
    Files out;
    out.dir = fs::temp_directory_path() / ("bodyskin_bench_readers_" + std::to_string(::getpid()));
    fs::create_directories(out.dir);
    out.ply = (out.dir / "scan_1m.ply").string();
    out.text = (out.dir / "scan_1m.xyz").string();

    std::mt19937 rng(42);
    std::uniform_real_distribution<double> xy(-400.0, 400.0), z(0.0, 1900.0);
    std::uniform_real_distribution<float> in(0.0f, 1.0f);
    PointCloud c;
    c.positions.reserve(kPoints);
    c.intensity.reserve(kPoints);
    for (std::size_t i = 0; i < kPoints; ++i) {
      c.positions.emplace_back(xy(rng), xy(rng), z(rng));
      c.intensity.push_back(in(rng));
    }
    const bodyskin::Status st = bodyskin::write_ply(out.ply, c);
    if (!st.ok()) {
      std::fprintf(stderr, "cannot write %s: %s\n", out.ply.c_str(), st.error().message.c_str());
      return out;
    }
    std::FILE* t = std::fopen(out.text.c_str(), "wb");
    if (!t) return out;
    for (std::size_t i = 0; i < kPoints; ++i) {
      const Eigen::Vector3d& p = c.positions[i];
      std::fprintf(t, "%.4f %.4f %.4f %.5f\n", p.x(), p.y(), p.z(),
                   static_cast<double>(c.intensity[i]));
    }
    std::fclose(t);
    out.ply_bytes = fs::file_size(out.ply);
    out.text_bytes = fs::file_size(out.text);
    out.ok = true;
    return out;
  }();
  return f;
}

void finish(benchmark::State& state, std::uint64_t bytes, std::size_t points) {
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes) * state.iterations());
  state.counters["points/s"] =
      benchmark::Counter(static_cast<double>(points) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
}

void BM_ReadScan_PlyBinary(benchmark::State& state) {
  const Files& f = files();
  if (!f.ok) return state.SkipWithError("could not generate the scan");
  std::size_t n = 0;
  for (auto _ : state) {
    auto r = bodyskin::read_scan(f.ply);
    if (!r.ok()) return state.SkipWithError(r.error().message.c_str());
    n = r->size();
    benchmark::DoNotOptimize(r->positions.data());
  }
  finish(state, f.ply_bytes, n);
}

void BM_ReadScan_Text(benchmark::State& state) {
  const Files& f = files();
  if (!f.ok) return state.SkipWithError("could not generate the scan");
  std::size_t n = 0;
  for (auto _ : state) {
    auto r = bodyskin::read_scan(f.text);
    if (!r.ok()) return state.SkipWithError(r.error().message.c_str());
    n = r->size();
    benchmark::DoNotOptimize(r->positions.data());
  }
  finish(state, f.text_bytes, n);
}

// Baseline: the obvious iostream loop over the same text.
void BM_Baseline_IfstreamText(benchmark::State& state) {
  const Files& f = files();
  if (!f.ok) return state.SkipWithError("could not generate the scan");
  std::size_t n = 0;
  for (auto _ : state) {
    std::ifstream in(f.text);
    PointCloud c;
    double x, y, z, i;
    while (in >> x >> y >> z >> i) {
      c.positions.emplace_back(x, y, z);
      c.intensity.push_back(static_cast<float>(i));
    }
    n = c.size();
    benchmark::DoNotOptimize(c.positions.data());
  }
  finish(state, f.text_bytes, n);
}

// Baseline: header by getline, then one ifstream::read per 28-byte vertex.
void BM_Baseline_IfstreamBinary(benchmark::State& state) {
  const Files& f = files();
  if (!f.ok) return state.SkipWithError("could not generate the scan");
  std::size_t n = 0;
  for (auto _ : state) {
    std::ifstream in(f.ply, std::ios::binary);
    std::string line;
    std::size_t count = 0;
    while (std::getline(in, line) && line != "end_header") {
      if (line.rfind("element vertex ", 0) == 0) count = std::stoull(line.substr(15));
    }
    PointCloud c;
    c.positions.reserve(count);
    c.intensity.reserve(count);
    char rec[28];
    for (std::size_t k = 0; k < count && in.read(rec, sizeof rec); ++k) {
      double xyz[3];
      float i;
      std::memcpy(xyz, rec, 24);
      std::memcpy(&i, rec + 24, 4);
      c.positions.emplace_back(xyz[0], xyz[1], xyz[2]);
      c.intensity.push_back(i);
    }
    n = c.size();
    benchmark::DoNotOptimize(c.positions.data());
  }
  finish(state, f.ply_bytes, n);
}

BENCHMARK(BM_ReadScan_PlyBinary)->Unit(benchmark::kMillisecond)->Iterations(5)->UseRealTime();
BENCHMARK(BM_Baseline_IfstreamBinary)->Unit(benchmark::kMillisecond)->Iterations(5)->UseRealTime();
BENCHMARK(BM_ReadScan_Text)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();
BENCHMARK(BM_Baseline_IfstreamText)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

// Console output plus the seconds per iteration of each benchmark, for the ratios.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (!r.error_occurred && r.iterations > 0) {
        seconds_[r.run_name.function_name] =
            r.real_accumulated_time / static_cast<double>(r.iterations);
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
  void print_ratio(const char* reader, const char* baseline, std::uint64_t bytes) const {
    const auto a = seconds_.find(reader), b = seconds_.find(baseline);
    if (a == seconds_.end() || b == seconds_.end()) return;
    std::printf("%-22s %8.1f MB/s   %-27s %8.1f MB/s   reader/baseline speed %.2fx\n", reader,
                static_cast<double>(bytes) / a->second / 1e6, baseline,
                static_cast<double>(bytes) / b->second / 1e6, b->second / a->second);
  }

 private:
  std::map<std::string, double> seconds_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const Files& f = files();
  std::printf("\n1M points: binary PLY %.1f MB, text %.1f MB (MB = 10^6 bytes)\n",
              static_cast<double>(f.ply_bytes) / 1e6, static_cast<double>(f.text_bytes) / 1e6);
  reporter.print_ratio("BM_ReadScan_PlyBinary", "BM_Baseline_IfstreamBinary", f.ply_bytes);
  reporter.print_ratio("BM_ReadScan_Text", "BM_Baseline_IfstreamText", f.text_bytes);
  std::error_code ec;
  fs::remove_all(f.dir, ec);
  benchmark::Shutdown();
  return 0;
}
