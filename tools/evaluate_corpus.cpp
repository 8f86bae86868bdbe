// evaluate_corpus: the "done when" of issue 13 over generated real-like mesh inputs.
//
// Every input is one of the four MakeHuman bodies (tests/data/bodies) given one of
// kProportions (as they are, short, tall, long-legged, broad), one of kPoses (the thighs as
// they are, 30-37 mm apart, or brought to 20 or 12 mm by pose_legs; or the arms raised to a
// T-pose by swing_arms), and written as a body
// scanner's software writes it (tools/scanner_mesh.h: decimated to 10k or 15k vertices, or
// with long thin triangles; binary PLY, mm, Y up). Each is read back as `bodyskin
// reconstruct` reads a file (units and up axis automatic), reconstructed with default
// options, and compared with its own mesh: pass when watertight, within kAreaTolerance of
// its area and kVolumeTolerance of its volume. The crotch found is compared with the posed
// mesh's (measure_legs: the lowest height where the surface crosses the mid-plane).
//
//   build/tools/evaluate_corpus [--rows] [--keep DIR] [--only TEXT]
//
// Prints a table per pose and proportion (passes, worst errors, crotch error range) and the
// total; --rows adds a row per input, --keep writes the inputs into DIR, --only takes the
// inputs whose name holds TEXT (e.g. "_t_": the T-poses). Exit 1 when fewer
// than kRequiredShare of the inputs pass.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/axes.h"
#include "core/tri_mesh.h"
#include "io/mesh_reader.h"
#include "io/scan_reader.h"
#include "mesh_targets.h"
#include "reconstruct/reconstruct.h"
#include "scanner_mesh.h"
#include "simulate/placement.h"
#include "simulate/pose.h"

using namespace bodyskin;
using namespace bodyskin::tools;
namespace fs = std::filesystem;

namespace {

// Issue 13: at least this share of the inputs meets the targets (tools/mesh_targets.h).
constexpr double kRequiredShare = 0.98;

// Proportions, on the body standing in mm, Z up, feet on z = 0.
struct Proportion {
  const char* name;
  std::function<void(TriMesh&)> apply;
};

// The legs lengthened: heights below the crotch stretched by kLegStretch (the torso above
// moved up by as much), a body with long legs for its torso.
constexpr double kLegStretch = 1.10;
void long_legs(TriMesh& m) {
  auto legs = measure_legs(m);
  const double top = legs.ok() ? legs->crotch_z_mm : 0.45 * bounds_of(m.vertices).extent().z();
  for (auto& v : m.vertices) v.z() += (kLegStretch - 1) * std::min(v.z(), top);
}

const std::vector<Proportion>& proportions() {
  static const std::vector<Proportion> kProportions = {
      {"as is", [](TriMesh&) {}},
      {"short (1.50 m)",
       [](TriMesh& m) {
         stand_in_scanner(m, {0, 0, 0, 1500});
       }},
      {"tall (1.95 m)",
       [](TriMesh& m) {
         stand_in_scanner(m, {0, 0, 0, 1950});
       }},
      {"long legs (+10 %)", long_legs},
      {"broad (girth +12 %)",
       [](TriMesh& m) {
         for (auto& v : m.vertices) v.head<2>() *= 1.12;
       }},
  };
  return kProportions;
}

// The thighs brought to a gap (mm) by pose_legs (0: as they are), then the arms turned by
// swing_arms (degrees toward the torso; -50: a T-pose).
struct Pose {
  double thigh_gap_mm, arms_deg;
  const char* name;
};
constexpr Pose kPoses[] = {{0, 0, "thighs as they are"},
                           {20, 0, "thighs 20 mm"},
                           {12, 0, "thighs 12 mm"},
                           {0, -50, "T-pose"}};

struct Row {
  std::string name;
  int proportion = 0, pose = 0;
  bool pass = false, watertight = false, ok = false;
  double area_error = 0, volume_error = 0, crotch_error_mm = 0, ms = 0;
  std::string error;
};

double share(int n, int of) { return of ? static_cast<double>(n) / of : 0; }

}  // namespace

int main(int argc, char** argv) {
  bool rows = false;
  std::string keep, only;
  // As `bodyskin reconstruct` runs it: the crossings checked and smoothed (the untangle
  // stage); --no-untangle leaves them, --library runs the library's defaults (no check).
  ReconstructOptions options;
  options.check_crossings = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--rows") {
      rows = true;
    } else if (a == "--keep" && i + 1 < argc) {
      keep = argv[++i];
    } else if (a == "--only" && i + 1 < argc) {
      only = argv[++i];
    } else if (a == "--no-untangle") {
      options.untangle.enabled = false;
    } else if (a == "--library") {
      options = ReconstructOptions{};
    } else {
      std::fprintf(stderr,
                   "usage: evaluate_corpus [--rows] [--keep DIR] [--only TEXT] [--no-untangle] "
                   "[--library]\n");
      return 2;
    }
  }
  const fs::path dir =
      keep.empty() ? fs::temp_directory_path() / "bodyskin_evaluate_corpus" : fs::path(keep);
  fs::create_directories(dir);
  std::vector<Row> all;
  if (rows) {
    std::printf(
        "| input | area error | volume error | watertight | crotch error mm | ms | pass |\n"
        "|---|---|---|---|---|---|---|\n");
  }
  for (const char* body : {"raw", "neutral", "female", "male"}) {
    auto read = read_mesh(std::string(BODYSKIN_DEFAULT_BODIES_DIR) + "/mh_body_" + body + ".obj");
    if (!read.ok()) {
      std::fprintf(stderr, "error: %s\n", read.error().message.c_str());
      return 3;
    }
    TriMesh standing = *read;
    if (auto axes = normalize_axes(standing.vertices, Units::kMetres, UpAxis::kY); !axes.ok()) {
      std::fprintf(stderr, "error: %s\n", axes.error().message.c_str());
      return 3;
    }
    stand_in_scanner(standing, {});
    for (int pr = 0; pr < static_cast<int>(proportions().size()); ++pr) {
      for (int po = 0; po < static_cast<int>(std::size(kPoses)); ++po) {
        TriMesh m = standing;
        proportions()[pr].apply(m);
        stand_in_scanner(m, {});
        const Pose& pose = kPoses[po];
        auto legs = pose.thigh_gap_mm > 0 ? pose_legs(m, pose.thigh_gap_mm) : measure_legs(m);
        if (!legs.ok()) {
          std::fprintf(stderr, "skipped: %s, %s, %s: %s\n", body, proportions()[pr].name, pose.name,
                       legs.error().message.c_str());
          continue;
        }
        if (pose.arms_deg != 0) swing_arms(m, pose.arms_deg);
        const std::vector<TriMesh> variants = scanner_meshes(m);
        for (std::size_t v = 0; v < variants.size(); ++v) {
          Row row;
          row.proportion = pr, row.pose = po;
          char name[160];
          std::snprintf(name, sizeof name, "%s_p%d_g%02.0f%s_%s", body, pr, pose.thigh_gap_mm,
                        pose.arms_deg != 0 ? "_t" : "", kScannerVariants[v].suffix);
          row.name = name;
          if (!only.empty() && row.name.find(only) == std::string::npos) continue;
          // Written as the scanner's software writes it: mm, Y up ((x, y, z) -> (x, z, -y)).
          TriMesh out = variants[v];
          for (auto& p : out.vertices) p = Eigen::Vector3d(p.x(), p.z(), -p.y());
          const double area = mesh_area(out), volume = mesh_volume(out);
          const fs::path path = dir / (row.name + ".ply");
          if (!write_ply_mesh(path.string(), out, "bodyskin tools/evaluate_corpus: mm, Y up")) {
            std::fprintf(stderr, "error: cannot write %s\n", path.c_str());
            return 4;
          }
          auto scan = read_scan(path.string());
          if (keep.empty()) fs::remove(path);
          if (!scan.ok()) {
            std::fprintf(stderr, "error: %s\n", scan.error().message.c_str());
            return 3;
          }
          const auto t0 = std::chrono::steady_clock::now();
          auto r = reconstruct(std::move(*scan), options);
          row.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                       .count();
          if (r.ok()) {
            const SurfaceMeasures& s = r->measures;
            row.ok = true;
            row.watertight = s.watertight;
            row.area_error = s.area_mm2 / area - 1;
            row.volume_error = s.volume_mm3 / volume - 1;
            // Both stand on the floor: the reconstruction's z is from its lowest point.
            row.crotch_error_mm = r->segmentation.landmarks.crotch.z() - legs->crotch_z_mm;
            row.pass = row.watertight && within_mesh_targets(row.area_error, row.volume_error);
          } else {
            row.error = r.error().message;
          }
          if (rows) {
            if (row.ok) {
              std::printf("| %s | %+.2f %% | %+.2f %% | %s | %+.0f | %.0f | %s |\n", name,
                          100 * row.area_error, 100 * row.volume_error,
                          row.watertight ? "yes" : "NO", row.crotch_error_mm, row.ms,
                          row.pass ? "pass" : "FAIL");
            } else {
              std::printf("| %s | | | | | %.0f | FAIL: %s |\n", name, row.ms, row.error.c_str());
            }
            std::fflush(stdout);
          }
          all.push_back(std::move(row));
        }
      }
    }
  }
  if (keep.empty()) fs::remove_all(dir);

  // The summary: a row per proportion and pose, over the bodies and decimations.
  std::printf(
      "\n| proportion | pose | inputs | pass | area error | volume error | crotch error mm | "
      "failures |\n|---|---|---|---|---|---|---|---|\n");
  int passed = 0;
  for (int pr = 0; pr < static_cast<int>(proportions().size()); ++pr) {
    for (int po = 0; po < static_cast<int>(std::size(kPoses)); ++po) {
      int n = 0, p = 0;
      double a0 = 1e9, a1 = -1e9, v0 = 1e9, v1 = -1e9, c0 = 1e9, c1 = -1e9;
      std::string failures;
      for (const Row& r : all) {
        if (r.proportion != pr || r.pose != po) continue;
        ++n;
        p += r.pass;
        if (r.ok) {
          a0 = std::min(a0, r.area_error), a1 = std::max(a1, r.area_error);
          v0 = std::min(v0, r.volume_error), v1 = std::max(v1, r.volume_error);
          c0 = std::min(c0, r.crotch_error_mm), c1 = std::max(c1, r.crotch_error_mm);
        }
        if (!r.pass)
          failures +=
              (failures.empty() ? "" : "; ") + r.name + (r.error.empty() ? "" : ": " + r.error);
      }
      passed += p;
      if (n == 0) continue;
      std::printf(
          "| %s | %s | %d | %d | %+.2f … %+.2f %% | %+.2f … %+.2f %% | %+.0f … %+.0f | %s |\n",
          proportions()[pr].name, kPoses[po].name, n, p, 100 * a0, 100 * a1, 100 * v0, 100 * v1, c0,
          c1, failures.empty() ? "" : failures.c_str());
    }
  }
  const int total = static_cast<int>(all.size());
  std::printf(
      "\n%d inputs, %d pass (%.1f %%; watertight, area within %.1f %%, volume within %.1f %%)\n",
      total, passed, 100 * share(passed, total), 100 * kAreaTolerance, 100 * kVolumeTolerance);
  return share(passed, total) >= kRequiredShare ? 0 : 1;
}
