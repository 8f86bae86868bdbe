// STEP and IGES export of the sample body (samples/neutral_scan.ply reconstructed: 5,146
// patches): the direct B-rep build (exporters/step_iges/brep.h) against the baseline it
// replaces, BRepBuilderAPI_Sewing of loose faces (target: direct >= 5x faster, measured
// in this run), then the writers and their file sizes.
//
//   bench_step_iges [--benchmark_filter=...]   (build in Release)
//
// BM_Build/direct is build_solid without its checks; BM_Build/direct_checked adds them
// (BRepCheck_Analyzer, closed shell, edge use, orientation); BM_Build/sewing makes the
// faces and sews them. The summary after the table prints the ratios, what the sewing
// produced (shells, free edges), and per writer the file size.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <BRepBuilderAPI_Sewing.hxx>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "exporters/step_iges/brep.h"
#include "exporters/step_iges/step_iges.h"
#include "io/scan_reader.h"
#include "reconstruct/reconstruct.h"

namespace {

namespace fs = std::filesystem;
using namespace bodyskin;

constexpr double kTargetRatio = 5.0;

struct Body {
  PatchSurface surface;
  SurfaceMeasures measures;
};

const Body& body() {
  static const std::optional<Body> b = []() -> std::optional<Body> {
    auto scan = read_scan(BODYSKIN_SAMPLES_DIR "/neutral_scan.ply");
    if (!scan.ok()) return std::nullopt;
    auto rec = reconstruct(std::move(scan).value(), {});
    if (!rec.ok()) return std::nullopt;
    return Body{std::move(rec->patches.surface), rec->measures};
  }();
  if (!b) {
    std::fprintf(stderr, "cannot reconstruct %s\n", BODYSKIN_SAMPLES_DIR "/neutral_scan.ply");
    std::exit(1);
  }
  return *b;
}

fs::path out_dir() {
  static const fs::path d = [] {
    fs::path p = fs::temp_directory_path() / ("bench_step_iges_" + std::to_string(::getpid()));
    fs::create_directories(p);
    return p;
  }();
  return d;
}

std::map<std::string, double> g_seconds;       // benchmark -> real seconds per iteration
std::map<std::string, std::uintmax_t> g_size;  // writer -> bytes
std::string g_sewing;                          // what the baseline made

void label(benchmark::State& state) {
  state.SetLabel(std::to_string(body().surface.patches.size()) + " patches");
}

void BM_BuildDirect(benchmark::State& state) {
  for (auto _ : state) {
    auto solid = brep::build_solid(body().surface, StepFaces::kPatch, brep::SolidCheck::kNone);
    if (!solid.ok()) state.SkipWithError(solid.error().message.c_str());
    benchmark::DoNotOptimize(solid);
  }
  label(state);
}

void BM_BuildDirectChecked(benchmark::State& state) {
  for (auto _ : state) {
    auto solid = brep::build_solid(body().surface, StepFaces::kPatch, brep::SolidCheck::kFull);
    if (!solid.ok()) state.SkipWithError(solid.error().message.c_str());
    benchmark::DoNotOptimize(solid);
  }
  label(state);
}

// What the writers build: the topology checks and the orientation, no BRepCheck_Analyzer.
void BM_BuildDirectWriterChecks(benchmark::State& state) {
  for (auto _ : state) {
    auto solid = brep::build_solid(body().surface, StepFaces::kPatch, brep::SolidCheck::kTopology);
    if (!solid.ok()) state.SkipWithError(solid.error().message.c_str());
    benchmark::DoNotOptimize(solid);
  }
  label(state);
}

void BM_BuildSewing(benchmark::State& state) {
  TopoDS_Shape sewn;
  for (auto _ : state) {
    sewn = brep::sew_faces_baseline(body().surface);
    benchmark::DoNotOptimize(sewn);
  }
  // The same checks as the direct solid's: one closed, valid shell, every edge in two faces.
  const Status valid = brep::check_solid(sewn);
  g_sewing = valid.ok() ? "one closed valid shell" : valid.error().message;
  label(state);
}

template <class Write>
void run_writer(benchmark::State& state, const std::string& name, const std::string& file,
                Write write) {
  const std::string path = (out_dir() / file).string();
  const ExportInput in{&body().surface, &body().measures, "neutral_scan", {}};
  for (auto _ : state) {
    const Status s = write(path, in);
    if (!s.ok()) state.SkipWithError(s.error().message.c_str());
  }
  g_size[name] = fs::exists(path) ? fs::file_size(path) : 0;
  label(state);
}

void BM_WriteStepPatch(benchmark::State& state) {
  run_writer(state, "BM_Write/step_patch_faces", "body.step", [](auto& p, auto& in) {
    return write_step(p, in, StepSchema::kAP214, StepFaces::kPatch);
  });
}
void BM_WriteStepPatchPcurves(benchmark::State& state) {
  run_writer(state, "BM_Write/step_patch_faces_pcurves", "body_pcurves.step",
             [](auto& p, auto& in) {
               return write_step(p, in, StepSchema::kAP214, StepFaces::kPatch, true);
             });
}
void BM_WriteStepSegment(benchmark::State& state) {
  run_writer(state, "BM_Write/step_segment_faces", "body_segments.step", [](auto& p, auto& in) {
    return write_step(p, in, StepSchema::kAP214, StepFaces::kSegment);
  });
}
void BM_WriteIgesFaces(benchmark::State& state) {
  run_writer(state, "BM_Write/iges_trimmed_faces", "body_faces.igs",
             [](auto& p, auto& in) { return write_iges(p, in, IgesForm::kTrimmedFaces); });
}
void BM_WriteIgesSolid(benchmark::State& state) {
  run_writer(state, "BM_Write/iges_brep_solid", "body_solid.igs",
             [](auto& p, auto& in) { return write_iges(p, in, IgesForm::kBrepSolid); });
}

BENCHMARK(BM_BuildDirect)->Name("BM_Build/direct")->Unit(benchmark::kMillisecond)->Iterations(10);
BENCHMARK(BM_BuildDirectChecked)
    ->Name("BM_Build/direct_checked")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);
BENCHMARK(BM_BuildDirectWriterChecks)
    ->Name("BM_Build/direct_writer_checks")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5);
BENCHMARK(BM_BuildSewing)->Name("BM_Build/sewing")->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_WriteStepPatch)
    ->Name("BM_Write/step_patch_faces")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK(BM_WriteStepPatchPcurves)
    ->Name("BM_Write/step_patch_faces_pcurves")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK(BM_WriteStepSegment)
    ->Name("BM_Write/step_segment_faces")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK(BM_WriteIgesFaces)
    ->Name("BM_Write/iges_trimmed_faces")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK(BM_WriteIgesSolid)
    ->Name("BM_Write/iges_brep_solid")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

// Keeps the console table and records each benchmark's real time per iteration.
class Recorder : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      std::string name = r.benchmark_name();
      name = name.substr(0, name.find("/iterations:"));  // as registered
      if (!r.error_occurred) g_seconds[name] = r.GetAdjustedRealTime() / 1e3;
    }
    ConsoleReporter::ReportRuns(runs);
  }
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  std::printf("sample body: %zu patches, %zu faces in segment mode\n",
              body().surface.patches.size(),
              brep::face_blocks(body().surface, StepFaces::kSegment).size());
  Recorder reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  auto sec = [](const char* name) {
    auto it = g_seconds.find(name);
    return it == g_seconds.end() ? 0.0 : it->second;
  };
  const double direct = sec("BM_Build/direct"), checked = sec("BM_Build/direct_checked");
  const double sewing = sec("BM_Build/sewing");
  if (direct > 0 && sewing > 0) {
    std::printf("\nsewing baseline: %s\n", g_sewing.c_str());
    std::printf("build: direct %.3f s, direct + checks %.3f s, sewing %.3f s\n", direct, checked,
                sewing);
    std::printf(
        "sewing / direct = %.1fx (target >= %.0fx: %s); sewing / (direct + checks) = %.1fx\n",
        sewing / direct, kTargetRatio, sewing / direct >= kTargetRatio ? "met" : "NOT met",
        checked > 0 ? sewing / checked : 0.0);
  }
  for (const auto& [name, bytes] : g_size) {
    std::printf("%-28s %8.3f s  %10.1f MB\n", name.c_str(), sec(name.c_str()),
                static_cast<double>(bytes) / 1e6);
  }
  const auto patch = g_size.find("BM_Write/step_patch_faces");
  const auto seg = g_size.find("BM_Write/step_segment_faces");
  if (patch != g_size.end() && seg != g_size.end() && patch->second > 0) {
    std::printf("STEP segment faces / patch faces size: %.2f\n",
                static_cast<double>(seg->second) / static_cast<double>(patch->second));
  }
  const auto pc = g_size.find("BM_Write/step_patch_faces_pcurves");
  if (patch != g_size.end() && pc != g_size.end() && pc->second > 0 &&
      g_seconds.count("BM_Write/step_patch_faces_pcurves") && g_seconds.count(patch->first)) {
    std::printf("STEP without / with pcurves: size %.2f, write time %.2f\n",
                static_cast<double>(patch->second) / static_cast<double>(pc->second),
                g_seconds[patch->first] / g_seconds["BM_Write/step_patch_faces_pcurves"]);
  }
  fs::remove_all(out_dir());
  benchmark::Shutdown();
  return 0;
}
