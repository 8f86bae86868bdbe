// The whole conversion's export step on the bundled sample: the four formats of the
// README's first command (STEP, IGES, GLB with Draco, STL) written by write_exports, as
// `bodyskin reconstruct -o ...` writes them, each timed, with its file size; then the
// total against the target of 3 s. The per-format detail (direct B-rep build against
// sewing, Draco against plain) is in bench_step_iges and bench_mesh_export.
//
//   bench_export [RUNS]   (build in Release; default 3 runs, the fastest is printed)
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

}  // namespace

int main(int argc, char** argv) {
  using namespace bodyskin;
  const int runs = argc > 1 ? std::max(1, std::atoi(argv[1])) : 3;
  auto scan = read_scan(std::string(BODYSKIN_SAMPLES_DIR) + "/neutral_scan.ply");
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
  ExportInput in{&r->patches.surface, &r->measures, "neutral_scan"};
  std::vector<double> best(names.size(), 1e300);
  double best_total = 1e300;
  for (int run = 0; run < runs; ++run) {
    std::vector<double> ms(names.size());
    const auto t_all = std::chrono::steady_clock::now();
    for (std::size_t k = 0; k < names.size(); ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      // One write_exports call per file, so that each format carries its own share;
      // the GLB and STL then each tessellate (one call for both would share it).
      Status s = write_exports({(dir / names[k]).string()}, in, ExportOptions{});
      ms[k] = ms_since(t0);
      if (!s.ok()) {
        std::fprintf(stderr, "error: %s\n", s.error().message.c_str());
        return 1;
      }
    }
    const double total = ms_since(t_all);
    for (std::size_t k = 0; k < names.size(); ++k) best[k] = std::min(best[k], ms[k]);
    best_total = std::min(best_total, total);
  }
  // The same four in one call, as the CLI does it: the mesh formats share a tessellation.
  double best_shared = 1e300;
  for (int run = 0; run < runs; ++run) {
    std::vector<std::string> paths;
    for (const auto& n : names) paths.push_back((dir / ("shared_" + n)).string());
    const auto t0 = std::chrono::steady_clock::now();
    if (!write_exports(paths, in, ExportOptions{}).ok()) return 1;
    best_shared = std::min(best_shared, ms_since(t0));
  }
  std::printf("sample body: %zu patches; fastest of %d runs\n", r->patches.surface.patches.size(),
              runs);
  for (std::size_t k = 0; k < names.size(); ++k) {
    std::printf("  %-10s %8.1f ms  %10.1f kB\n", names[k].c_str(), best[k],
                static_cast<double>(fs::file_size(dir / names[k])) / 1e3);
  }
  std::printf("  total, one call per file        %8.1f ms\n", best_total);
  std::printf("  total, one call (as the CLI)    %8.1f ms  (target < %.0f ms: %s)\n", best_shared,
              kTargetTotalMs, best_shared < kTargetTotalMs ? "met" : "NOT met");
  fs::remove_all(dir);
  return 0;
}
