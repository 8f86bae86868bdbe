// The whole conversion's export step on the bundled sample: the four formats of the
// README's first command (STEP, IGES, GLB with Draco, STL).
//  1. Each format alone, in this process (write_exports with one path): its time and
//     file size; their sum is the export done one format after another.
//  2. The four in one write_exports call, as the CLI makes it: three lanes at once
//     (STEP; IGES in a child process; glTF and STL on a thread, one tessellation).
//  3. The command itself, `bodyskin reconstruct SAMPLE -o body.step -o body.igs -o
//     body.glb -o body.stl`, against the same command without outputs, both run here:
//     the difference is the export as a user sees it (process start-up, the first use
//     of the translators and the exit included), checked against the target of 3 s.
// Times are the fastest and the median of RUNS (this machine is a shared 2-core VM:
// one run can take half as long again as the next).
//
//   bench_export [RUNS]   (build in Release; default 5 runs)
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "exporters/export.h"
#include "io/scan_reader.h"
#include "reconstruct/reconstruct.h"

namespace {

namespace fs = std::filesystem;
constexpr double kTargetTotalMs = 3000.0;

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

struct Times {
  std::vector<double> ms;
  void add(double t) { ms.push_back(t); }
  double best() const { return *std::min_element(ms.begin(), ms.end()); }
  double median() const {
    std::vector<double> v = ms;
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  }
};

// Wall time of one shell command, ms; a failed command ends the benchmark.
double run_ms(const std::string& cmd) {
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = std::system((cmd + " >/dev/null 2>&1").c_str());
  const double ms = ms_since(t0);
  if (rc != 0) {
    std::fprintf(stderr, "error: failed (%d): %s\n", rc, cmd.c_str());
    std::exit(1);
  }
  return ms;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace bodyskin;
  const int runs = argc > 1 ? std::max(1, std::atoi(argv[1])) : 5;
  const std::string sample = std::string(BODYSKIN_SAMPLES_DIR) + "/neutral_scan.ply";
  auto scan = read_scan(sample);
  if (!scan.ok()) {
    std::fprintf(stderr, "error: %s\n", scan.error().message.c_str());
    return 1;
  }
  auto r = reconstruct(std::move(*scan), {});
  if (!r.ok()) {
    std::fprintf(stderr, "error: %s\n", r.error().message.c_str());
    return 1;
  }
  const fs::path dir = fs::temp_directory_path() / ("bench_export_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::vector<std::string> names = {"body.step", "body.igs", "body.glb", "body.stl"};
  ExportInput in{&r->patches.surface, &r->measures, "neutral_scan", {}};
  const auto write = [&](const std::vector<std::string>& paths) {
    const auto t0 = std::chrono::steady_clock::now();
    Status s = write_exports(paths, in, ExportOptions{});
    if (!s.ok()) {
      std::fprintf(stderr, "error: %s\n", s.error().message.c_str());
      std::exit(1);
    }
    return ms_since(t0);
  };
  // 3 first, before this process' heap has grown: the command.
  std::string outputs;
  for (const auto& n : names) outputs += " -o " + (dir / ("cli_" + n)).string();
  const std::string cli = std::string(BODYSKIN_CLI) + " reconstruct " + sample;
  Times bare, full;
  for (int run = 0; run < runs; ++run) {
    bare.add(run_ms(cli));
    full.add(run_ms(cli + outputs));
  }
  // 1: one format per call (the GLB and STL then each tessellate).
  std::vector<Times> alone(names.size());
  Times sequential, lanes;
  for (int run = 0; run < runs; ++run) {
    double sum = 0;
    for (std::size_t k = 0; k < names.size(); ++k) {
      const double ms = write({(dir / names[k]).string()});
      alone[k].add(ms);
      sum += ms;
    }
    sequential.add(sum);
  }
  // 2: the four in one call.
  for (int run = 0; run < runs; ++run) {
    std::vector<std::string> paths;
    for (const auto& n : names) paths.push_back((dir / ("lanes_" + n)).string());
    lanes.add(write(paths));
  }
  std::printf("sample body: %zu patches; fastest and median of %d runs, ms\n",
              r->patches.surface.patches.size(), runs);
  for (std::size_t k = 0; k < names.size(); ++k) {
    std::printf("  %-10s %8.1f %8.1f  %10.1f kB\n", names[k].c_str(), alone[k].best(),
                alone[k].median(), static_cast<double>(fs::file_size(dir / names[k])) / 1e3);
  }
  std::printf("  one after another (sum)         %8.1f %8.1f\n", sequential.best(),
              sequential.median());
  std::printf("  one call, three lanes           %8.1f %8.1f  (%.2fx)\n", lanes.best(),
              lanes.median(), sequential.median() / lanes.median());
  std::printf("command: reconstruct alone       %8.1f %8.1f\n", bare.best(), bare.median());
  std::printf("         with the four outputs   %8.1f %8.1f\n", full.best(), full.median());
  const double export_best = full.best() - bare.best(),
               export_median = full.median() - bare.median();
  std::printf("         export (difference)     %8.1f %8.1f  (target < %.0f ms: %s)\n", export_best,
              export_median, kTargetTotalMs,
              export_median < kTargetTotalMs ? "met"
              : export_best < kTargetTotalMs ? "met by the fastest run, not the median"
                                             : "NOT met");
  fs::remove_all(dir);
  return 0;
}
