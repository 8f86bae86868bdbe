// Tessellation and mesh export cost on the sample body (samples/neutral_scan.ply,
// reconstructed once outside the timed regions): tessellate_adaptive at the export
// default tolerance (0.1 mm), then GLB (Draco and plain), STL and OBJ writes into a
// scratch directory. After the table a summary prints the triangle count, file sizes
// and the GLB size ratio plain / Draco (target >= 8x).
//
//   bench_mesh_export [--benchmark_filter=...]   (build in Release)
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <string>

#include "exporters/gltf/gltf_export.h"
#include "exporters/mesh/mesh_export.h"
#include "io/scan_reader.h"
#include "reconstruct/reconstruct.h"
#include "tessellate/tessellate.h"

namespace {

using namespace bodyskin;
namespace fs = std::filesystem;

struct Sample {
  PatchSurface surface;
  SurfaceMeasures measures;
  Tessellation tess;
  fs::path dir;
};

const Sample& sample() {
  static const Sample s = [] {
    auto scan = read_scan(BODYSKIN_SAMPLES_DIR "/neutral_scan.ply");
    if (!scan.ok()) throw std::runtime_error(scan.error().message);
    auto rec = reconstruct(std::move(scan).value(), {});
    if (!rec.ok()) throw std::runtime_error(rec.error().message);
    Sample out{rec->patches.surface, rec->measures, {}, {}};
    out.tess = tessellate_adaptive(out.surface, ExportOptions{}.tolerance_mm);
    out.dir = fs::temp_directory_path() / ("bodyskin_bench_mesh_" + std::to_string(::getpid()));
    fs::create_directories(out.dir);
    return out;
  }();
  return s;
}

std::map<std::string, std::uintmax_t>& sizes() {
  static std::map<std::string, std::uintmax_t> m;
  return m;
}

void BM_Tessellate(benchmark::State& state) {
  const Sample& s = sample();
  std::size_t triangles = 0;
  for (auto _ : state) {
    const Tessellation t = tessellate_adaptive(s.surface, ExportOptions{}.tolerance_mm);
    triangles = t.mesh.triangles.size();
    benchmark::DoNotOptimize(triangles);
  }
  state.counters["patches"] = static_cast<double>(s.surface.patches.size());
  state.counters["triangles"] = static_cast<double>(triangles);
}

template <class Write>
void run_write(benchmark::State& state, const std::string& name, Write write) {
  const Sample& s = sample();
  const std::string path = (s.dir / name).string();
  for (auto _ : state) {
    const Status st = write(path, s);
    if (!st.ok()) {
      state.SkipWithError(st.error().message.c_str());
      return;
    }
  }
  sizes()[name] = fs::file_size(path);
  state.counters["MB"] = static_cast<double>(sizes()[name]) / 1e6;
}

void BM_WriteGlbDraco(benchmark::State& state) {
  run_write(state, "body_draco.glb", [](const std::string& p, const Sample& s) {
    const ExportInput in{&s.surface, &s.measures, "neutral_scan", {}};
    return write_gltf(p, s.tess, s.surface, in, {true, true, ExportOptions{}.draco_bits});
  });
}
void BM_WriteGlbPlain(benchmark::State& state) {
  run_write(state, "body_plain.glb", [](const std::string& p, const Sample& s) {
    const ExportInput in{&s.surface, &s.measures, "neutral_scan", {}};
    return write_gltf(p, s.tess, s.surface, in, {true, false, ExportOptions{}.draco_bits});
  });
}
void BM_WriteStl(benchmark::State& state) {
  run_write(state, "body.stl", [](const std::string& p, const Sample& s) {
    return write_stl(p, s.tess, "neutral_scan");
  });
}
void BM_WriteObj(benchmark::State& state) {
  run_write(state, "body.obj",
            [](const std::string& p, const Sample& s) { return write_obj(p, s.tess, s.surface); });
}

BENCHMARK(BM_Tessellate)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WriteGlbDraco)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WriteGlbPlain)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WriteStl)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WriteObj)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  const Sample& s = sample();
  std::printf("\nsample body: %zu patches, tolerance %.2f mm: %zu triangles, %zu vertices\n",
              s.surface.patches.size(), ExportOptions{}.tolerance_mm, s.tess.mesh.triangles.size(),
              s.tess.mesh.vertices.size());
  for (const auto& [name, bytes] : sizes()) {
    std::printf("%-16s %12ju bytes\n", name.c_str(), bytes);
  }
  const auto& m = sizes();
  if (m.count("body_plain.glb") && m.count("body_draco.glb")) {
    std::printf(
        "GLB plain / Draco: %.1fx (target >= 8x)\n",
        static_cast<double>(m.at("body_plain.glb")) / static_cast<double>(m.at("body_draco.glb")));
  }
  fs::remove_all(s.dir);
  return 0;
}
