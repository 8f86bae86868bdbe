// evaluate_meshes: the reconstruction of mesh inputs against the meshes' own figures.
//
// Each file (default: the scanner-like meshes of tests/data/meshes, made by
// tools/make_scanner_meshes) is read as `bodyskin reconstruct` reads it (read_scan, units
// and up axis automatic), reconstructed with default options, and compared with the
// area and volume of its own triangles: pass when the surface is watertight and within
// kAreaTolerance and kVolumeTolerance of them (tools/mesh_targets.h, issue 13).
//
//   build/tools/evaluate_meshes [--vertices-only] [--spacing MM] [--seed N] [--clean]
//                               [--segments] [FILE...]
//
// --vertices-only reconstructs from the vertices alone (the behaviour before issue 13),
// --spacing and --seed set the sampling's mean spacing and seed, --clean runs the clean stage's
// filters on closed meshes too.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "core/axes.h"
#include "core/tri_mesh.h"
#include "io/scan_reader.h"
#include "mesh_targets.h"
#include "reconstruct/reconstruct.h"
#include "sample/surface_sample.h"

using namespace bodyskin;
using namespace bodyskin::tools;

int main(int argc, char** argv) {
  ReconstructOptions opts;
  std::vector<std::string> files;
  bool segments = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--vertices-only") {
      opts.sample.use_faces = false;
    } else if (a == "--clean") {
      opts.sample.skip_clean_when_closed = false;
    } else if (a == "--segments") {
      segments = true;
    } else if (a == "--seed" && i + 1 < argc) {
      opts.sample.seed = std::stoull(argv[++i]);
    } else if (a == "--spacing" && i + 1 < argc) {
      opts.sample.spacing_mm = std::stod(argv[++i]);
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr,
                   "usage: evaluate_meshes [--vertices-only] [--spacing MM] [--seed N] [--clean] "
                   "[--segments] [FILE...]\n");
      return 2;
    } else {
      files.push_back(a);
    }
  }
  if (files.empty()) {
    for (const auto& e : std::filesystem::directory_iterator(BODYSKIN_DEFAULT_MESHES_DIR)) {
      if (e.path().extension() == ".ply") files.push_back(e.path().string());
    }
    std::sort(files.begin(), files.end());
  }
  std::printf(
      "| mesh | mesh area m² | area error | mesh volume m³ | volume error | watertight | "
      "points | ms | pass |\n|---|---|---|---|---|---|---|---|---|\n");
  int failed = 0;
  for (const std::string& path : files) {
    const std::string name = std::filesystem::path(path).filename().string();
    auto scan = read_scan(path);
    if (!scan.ok()) {
      std::fprintf(stderr, "error: %s\n", scan.error().message.c_str());
      return 3;
    }
    // The mesh's own figures, in mm (the axes stage's units, decided on the same vertices).
    TriMesh mesh{scan->positions, scan->triangles};
    auto axes = normalize_axes(mesh.vertices, opts.units, opts.up);
    if (!axes.ok() || mesh.triangles.empty()) {
      std::fprintf(stderr, "error: %s: %s\n", path.c_str(),
                   axes.ok() ? "no faces" : axes.error().message.c_str());
      return 3;
    }
    const double area = mesh_area(mesh), volume = mesh_volume(mesh);
    const bool closed = surface_edges(mesh.triangles).closed();
    const auto t0 = std::chrono::steady_clock::now();
    auto r = reconstruct(std::move(*scan), opts);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (!r.ok()) {
      std::printf("| %s | %.4f | | %.5f | | | | | FAIL: %s |\n", name.c_str(), area / 1e6,
                  volume / 1e9, r.error().message.c_str());
      ++failed;
      continue;
    }
    const SurfaceMeasures& m = r->measures;
    const double da = m.area_mm2 / area - 1, dv = m.volume_mm3 / volume - 1;
    const bool pass = closed && m.watertight && within_mesh_targets(da, dv);
    failed += !pass;
    std::printf("| %s | %.4f | %+.2f %% | %.5f | %+.2f %% | %s | %zu | %.0f | %s |\n", name.c_str(),
                area / 1e6, 100 * da, volume / 1e9, 100 * dv, m.watertight ? "yes" : "NO",
                r->clean.body.size(), ms, pass ? "pass" : "FAIL");
    if (segments) {
      std::printf("|   |");
      for (Segment sg : kAllSegments) {
        std::printf(" %s %.4f m² %.5f m³ (%d x %d);", to_string(sg),
                    m.segment_area_mm2[index_of(sg)] / 1e6,
                    m.segment_volume_mm3[index_of(sg)] / 1e9, r->body_mesh.grid[index_of(sg)].rows,
                    r->body_mesh.grid[index_of(sg)].columns);
      }
      std::printf(" crotch z %.0f, armpits z %.0f mm |\n", r->segmentation.landmarks.crotch.z(),
                  r->body_mesh.z_armpit);
    }
  }
  std::printf("\n%zu meshes, %d failed (area within %.1f %%, volume within %.1f %%)\n",
              files.size(), failed, 100 * kAreaTolerance, 100 * kVolumeTolerance);
  return failed ? 1 : 0;
}
