// bodyskin info SCAN: what is in a scan file, before any reconstruction.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "cli/cli_util.h"
#include "cli/commands.h"
#include "core/axes.h"
#include "core/json_text.h"
#include "core/tri_mesh.h"
#include "io/scan_reader.h"
#include "reconstruct/reconstruct.h"
#include "sample/surface_sample.h"

namespace bodyskin::cli {

namespace {

struct InfoOptions {
  std::string scan;
  AxesOptions axes;
  bool json = false;
};

struct IntensityStats {
  float min = 0, max = 0, median = 0;
  double mean = 0;
  std::vector<std::size_t> histogram;  // kHistogramBins equal bins over [min, max]
};
constexpr int kHistogramBins = 10;

IntensityStats intensity_stats(std::vector<float> v) {
  IntensityStats s;
  if (v.empty()) return s;
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  s.min = *lo;
  s.max = *hi;
  double sum = 0;
  for (float x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  s.histogram.assign(kHistogramBins, 0);
  const double width = std::max<double>(s.max - s.min, 1e-30);
  for (float x : v) {
    const int b =
        std::min(kHistogramBins - 1, static_cast<int>((x - s.min) / width * kHistogramBins));
    ++s.histogram[b];
  }
  auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  s.median = *mid;
  return s;
}

// A mesh's topology, area and volume (the units of its positions), and what reconstruct
// makes of it: its surface sampled at the default spacing (reconstruct.h).
struct MeshFigures {
  bool mesh = false;
  std::size_t triangles = 0;
  SurfaceEdges edges;
  double area = 0, volume = 0;
  double spacing_mm = 0;
  std::size_t samples = 0;  // about
};

MeshFigures mesh_figures(PointCloud& cloud) {
  MeshFigures f;
  if (!cloud.has_faces()) return f;
  f.mesh = true;
  f.triangles = cloud.triangles.size();
  f.edges = surface_edges(cloud.triangles);
  TriMesh mesh{std::move(cloud.positions), std::move(cloud.triangles)};
  f.area = mesh_area(mesh);
  f.volume = mesh_volume(mesh);
  cloud.positions = std::move(mesh.vertices);
  cloud.triangles = std::move(mesh.triangles);
  f.spacing_mm = mesh_sample_spacing(ReconstructOptions{});
  f.samples = static_cast<std::size_t>(
      std::min(static_cast<double>(kMaxSurfaceSamples), f.area / (f.spacing_mm * f.spacing_mm)));
  return f;
}

std::string describe_edges(const SurfaceEdges& e) {
  if (e.closed() && e.manifold()) return "closed";
  if (e.closed()) return "closed (" + std::to_string(e.non_manifold) + " pinched edges)";
  return "open: " + std::to_string(e.open) + " border, " + std::to_string(e.non_manifold) +
         " non-manifold and " + std::to_string(e.misoriented) + " misoriented edges";
}

// What info prints, the same for the table and the JSON: the scan in mm, Z up.
struct InfoFigures {
  ScanFormat format;
  const PcdStats* pcd;  // PCD only: the organization and the NaN points dropped; else null
  const PointCloud& cloud;
  const AxesDecision& axes;
  const Bounds& b;
  const IntensityStats& st;
  const MeshFigures& mesh;
};

void print_info_json(const InfoOptions& o, const InfoFigures& f) {
  const PointCloud& cloud = f.cloud;
  const AxesDecision& axes = f.axes;
  const MeshFigures& mesh = f.mesh;
  const Bounds& b = f.b;
  const IntensityStats& st = f.st;
  nlohmann::json j;
  j["scan"] = o.scan;
  j["format"] = to_string(f.format);
  j["points"] = cloud.size();
  if (mesh.mesh) {
    j["mesh"] = {
        {"triangles", mesh.triangles},
        {"closed", mesh.edges.closed()},
        {"open_edges", mesh.edges.open},
        {"non_manifold_edges", mesh.edges.non_manifold},
        {"misoriented_edges", mesh.edges.misoriented},
        {"area_m2", mesh.area / kMm2PerM2},
        {"volume_m3", mesh.edges.closed() ? nlohmann::json(mesh.volume / kMm3PerM3) : nullptr},
        {"reconstruct_samples", mesh.samples},
        {"sample_spacing_mm", mesh.spacing_mm}};
  } else {
    j["mesh"] = nullptr;
  }
  if (f.pcd) {
    const PcdStats& pcd = *f.pcd;
    j["pcd"] = {{"data", pcd.data},
                {"width", pcd.width},
                {"height", pcd.height},
                {"points_in_file", pcd.points_in_file},
                {"non_finite_dropped", pcd.non_finite}};
  }
  j["units_in"] = to_string(axes.units);
  j["up_in"] = to_string(axes.up);
  j["units_detected"] = axes.units_detected;
  j["up_detected"] = axes.up_detected;
  j["up_planes"] = {{"planes", axes.planes},
                    {"share", axes.plane_share},
                    {"floor_found", axes.floor_found},
                    {"floor_tilt_deg", axes.floor_tilt_deg}};
  j["bounds_mm"] = {{"min", {b.min.x(), b.min.y(), b.min.z()}},
                    {"max", {b.max.x(), b.max.y(), b.max.z()}}};
  j["height_mm"] = axes.height_in_units * millimetres_per_unit(axes.units);
  if (cloud.has_intensity()) {
    j["intensity"] = {{"min", st.min},
                      {"max", st.max},
                      {"mean", st.mean},
                      {"median", st.median},
                      {"histogram", st.histogram}};
  } else {
    j["intensity"] = nullptr;
  }
  std::printf("%s\n", dump_json(j, 2).c_str());
}

void print_info_table(const InfoOptions& o, const InfoFigures& f) {
  const PointCloud& cloud = f.cloud;
  const AxesDecision& axes = f.axes;
  const MeshFigures& mesh = f.mesh;
  const Bounds& b = f.b;
  const IntensityStats& st = f.st;
  std::printf("scan        %s\n", o.scan.c_str());
  std::printf("format      %s\n", to_string(f.format));
  std::printf("points      %zu\n", cloud.size());
  if (mesh.mesh) {
    std::printf("mesh        %zu triangles, %s; area %.4f m2", mesh.triangles,
                describe_edges(mesh.edges).c_str(), mesh.area / kMm2PerM2);
    if (mesh.edges.closed()) std::printf(", volume %.5f m3", mesh.volume / kMm3PerM3);
    std::printf("\n            reconstruct samples its surface: about %zu points %.2g mm apart\n",
                mesh.samples, mesh.spacing_mm);
  }
  if (f.pcd) {
    const PcdStats& pcd = *f.pcd;
    std::printf("pcd         DATA %s, %s %llu x %llu; %llu non-finite points dropped\n",
                pcd.data.c_str(), pcd.height > 1 ? "organized" : "unorganized",
                static_cast<unsigned long long>(pcd.width),
                static_cast<unsigned long long>(pcd.height),
                static_cast<unsigned long long>(pcd.non_finite));
  }
  std::printf("axes        %s\n", axes.describe().c_str());
  std::printf("bounds mm   x [%.1f, %.1f]  y [%.1f, %.1f]  z [%.1f, %.1f]  (Z up)\n", b.min.x(),
              b.max.x(), b.min.y(), b.max.y(), b.min.z(), b.max.z());
  const Eigen::Vector3d e = b.extent();
  std::printf("size mm     %.1f x %.1f x %.1f; robust height %.1f\n", e.x(), e.y(), e.z(),
              axes.height_in_units * millimetres_per_unit(axes.units));
  if (!cloud.has_intensity()) {
    std::printf("intensity   none\n");
    return;
  }
  std::printf("intensity   min %.4g  max %.4g  mean %.4g  median %.4g\n", st.min, st.max, st.mean,
              st.median);
  const double width = (st.max - st.min) / kHistogramBins;
  for (int i = 0; i < kHistogramBins; ++i) {
    const double share =
        100.0 * static_cast<double>(st.histogram[i]) / static_cast<double>(cloud.size());
    std::printf("  [%8.4g, %8.4g)  %9zu  %5.1f%%  %s\n", st.min + i * width,
                st.min + (i + 1) * width, st.histogram[i], share,
                std::string(static_cast<std::size_t>(share / 2 + 0.5), '#').c_str());
  }
}

int run(const InfoOptions& o) {
  auto format = detect_scan_format(o.scan);
  if (!format.ok()) return report(format.error());
  PcdStats pcd;  // PCD only: the organization and the NaN points dropped
  const bool is_pcd = *format == ScanFormat::kPcd;
  auto cloud = is_pcd ? read_pcd(o.scan, &pcd) : read_scan(o.scan, *format);
  if (!cloud.ok()) return report(cloud.error());
  auto axes = normalize_axes(cloud->positions, o.axes.parsed_units(), o.axes.parsed_up());
  if (!axes.ok()) return report(Error{axes.error().code, o.scan + ": " + axes.error().message});
  const Bounds b = bounds_of(cloud->positions);
  const IntensityStats st = intensity_stats(cloud->intensity);
  const MeshFigures mesh = mesh_figures(*cloud);  // mm: after the axes

  const InfoFigures figures{*format, is_pcd ? &pcd : nullptr, *cloud, *axes, b, st, mesh};
  if (o.json) {
    print_info_json(o, figures);
  } else {
    print_info_table(o, figures);
  }
  return 0;
}

}  // namespace

Runner add_info_command(CLI::App& app) {
  auto o = std::make_shared<InfoOptions>();
  CLI::App* cmd =
      app.add_subcommand("info", "Describe a scan: points, bounds, units, up axis, intensity");
  cmd->add_option("SCAN", o->scan, "Scan file: PLY, PCD, XYZ/ASC/PTS/CSV/TXT, OBJ or STL")
      ->required();
  add_axes_options(*cmd, o->axes);
  cmd->add_flag("--json", o->json, "Print one JSON object instead of the table");
  return [o] { return run(*o); };
}

}  // namespace bodyskin::cli
