// bodyskin reconstruct SCAN -o OUT... --report REPORT.json: the whole pipeline, measured
// and exported.
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "cli/cli_util.h"
#include "cli/commands.h"
#include "cli/debug_output.h"
#include "core/atomic_file.h"
#include "exporters/export.h"
#include "io/scan_reader.h"
#include "reconstruct/reconstruct.h"

namespace bodyskin::cli {

namespace {

struct ReconstructCliOptions {
  std::string scan, report, debug_dir;
  std::vector<std::string> outputs;
  ExportOptions exports;
  bool no_draco = false;
  AxesOptions axes;
  ReconstructOptions pipeline;
  float min_intensity = -1;  // < 0: from the histogram
  bool verbose = false;
};

constexpr double kMm2PerM2 = 1e6;
constexpr double kMm3PerM3 = 1e9;

nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json make_report(const ReconstructCliOptions& o, const Reconstruction& r) {
  const SurfaceMeasures& m = r.measures;
  nlohmann::json j;
  j["scan"] = o.scan;
  j["area_m2"] = m.area_mm2 / kMm2PerM2;
  j["volume_m3"] = m.volume_mm3 / kMm3PerM3;
  j["patch_count"] = r.patches.surface.patches.size();
  j["watertight"] = m.watertight;
  j["g1_max_deg"] = m.g1_max_deg;
  j["pole_max_deg"] = m.pole_max_deg;  // largest angle between the limit normals at a pole
  j["shared_edges"] = m.shared_edges;
  j["cusp_edges"] = m.cusp_edges;
  j["degenerate_sides"] = m.degenerate_sides;
  j["open_sides"] = m.open_sides;
  j["mismatched_edges"] = m.mismatched_edges;
  nlohmann::json seg = nlohmann::json::object();
  for (Segment s : kAllSegments) {
    const auto& g = r.body_mesh.grid[index_of(s)];
    seg[to_string(s)] = {{"area_m2", m.segment_area_mm2[index_of(s)] / kMm2PerM2},
                         {"volume_m3", m.segment_volume_mm3[index_of(s)] / kMm3PerM3},
                         {"grid_rows", g.rows},
                         {"grid_columns", g.columns},
                         {"data_coverage", g.filled_fraction},
                         {"noise_mm", g.noise_mm},
                         {"smooth_passes", g.smooth_passes}};
  }
  j["segments"] = seg;
  // The segment of every patch, in patch order: the face order of the per-patch STEP and
  // IGES files, so that receivers can group the faces by segment.
  nlohmann::json patch_segments = nlohmann::json::array();
  for (const Patch& p : r.patches.surface.patches) patch_segments.push_back(to_string(p.segment));
  j["patch_segments"] = patch_segments;
  j["units_in"] = to_string(r.axes.units);
  j["up_in"] = to_string(r.axes.up);
  j["units_detected"] = r.axes.units_detected;
  j["up_detected"] = r.axes.up_detected;
  j["input_points"] = r.input_points;
  j["body_points"] = r.clean.body.size();
  const CleanReport& c = r.clean.report;
  j["clean"] = {{"low_intensity", c.low_intensity},
                {"walls", c.walls},
                {"floor", c.floor},
                {"outliers", c.outliers},
                {"kept", c.kept},
                {"intensity_used", c.intensity_used},
                {"intensity_threshold", c.intensity_threshold},
                {"floor_z_mm", c.floor_z_mm}};
  const Landmarks& l = r.segmentation.landmarks;
  j["landmarks_mm"] = {{"head_top", vec(l.head_top)},
                       {"c7", vec(l.c7)},
                       {"left_armpit", vec(l.left_armpit)},
                       {"right_armpit", vec(l.right_armpit)},
                       {"crotch", vec(l.crotch)},
                       {"left_hand", vec(l.left_hand)},
                       {"right_hand", vec(l.right_hand)},
                       {"left_foot", vec(l.left_foot)},
                       {"right_foot", vec(l.right_foot)},
                       {"forward", vec(l.forward)},
                       {"left", vec(l.left)}};
  j["facing_found"] = l.facing_found;
  const PatchStats& ps = r.patches.stats;
  j["mesh"] = {{"extraordinary_vertices", ps.extraordinary_vertices},
               {"poles", ps.poles},
               {"crease_vertices", ps.crease_vertices},
               {"moved_spoke_ends", ps.moved_spoke_ends},
               {"max_spoke_move_mm", ps.max_spoke_move_mm},
               {"crotch_seam_edges", r.body_mesh.crotch_seam_edges},
               {"armpit_seam_edges", r.body_mesh.armpit_seam_edges}};
  j["patch_size_mm"] = o.pipeline.join.patch_size_mm;
  j["outputs"] = o.outputs;
  nlohmann::json t = nlohmann::json::object();
  for (const auto& [stage, ms] : r.timings_ms) t[stage] = ms;
  j["timings_ms"] = t;
  return j;
}

int run(ReconstructCliOptions o) {
  o.exports.draco = !o.no_draco;
  // Every output's format and directory are checked before the work starts.
  if (Status s = check_export_paths(o.outputs); !s.ok()) return report(s.error());
  Progress progress(o.verbose || stderr_is_terminal());
  progress.begin("read");
  auto cloud = read_scan(o.scan);
  progress.end();
  if (!cloud.ok()) return report(cloud.error());
  const bool has_intensity = cloud->has_intensity();
  o.pipeline.units = o.axes.parsed_units();
  o.pipeline.up = o.axes.parsed_up();
  if (o.min_intensity >= 0) o.pipeline.clean.min_intensity = o.min_intensity;
  auto r =
      reconstruct(std::move(*cloud), o.pipeline, [&](const std::string& stage, bool done, double) {
        if (done)
          progress.end();
        else
          progress.begin(stage);
      });
  if (!r.ok()) return report(Error{r.error().code, o.scan + ": " + r.error().message});
  std::fprintf(stderr, "axes: %s\n", r->axes.describe().c_str());
  if (!r->clean.report.intensity_used) {
    std::fprintf(stderr, "warning: %s: no intensity threshold was applied: %s\n", o.scan.c_str(),
                 has_intensity
                     ? "the intensity histogram has no clear valley; give --min-intensity "
                       "if the scan has secondary reflections"
                     : "the scan has no intensity, so secondary reflections, if the scanner "
                       "makes them, cannot be told from the body");
  }

  if (!o.debug_dir.empty()) {
    progress.begin("debug output");
    Status s = write_debug_outputs(o.debug_dir, *r);
    progress.end();
    if (!s.ok()) return report(s.error());
  }
  if (!o.outputs.empty()) {
    ExportInput in;
    in.surface = &r->patches.surface;
    in.measures = &r->measures;
    in.product_name = std::filesystem::path(o.scan).stem().string();
    std::string names;
    for (const std::string& path : o.outputs) names += (names.empty() ? "" : ", ") + path;
    progress.begin("write " + names);
    Status s = write_exports(o.outputs, in, o.exports);
    progress.end();
    if (!s.ok()) return report(s.error());
  }
  const nlohmann::json rep = make_report(o, *r);
  if (!o.report.empty()) {
    auto f = AtomicOutput::create(o.report);
    if (!f.ok()) return report(f.error());
    f->write(rep.dump(2) + "\n");
    Status s = f->commit();
    if (!s.ok()) return report(s.error());
  }
  std::printf("patches %zu  area %.4f m2  volume %.5f m3  watertight %s  g1_max %.3g deg\n",
              r->patches.surface.patches.size(), rep["area_m2"].get<double>(),
              rep["volume_m3"].get<double>(), r->measures.watertight ? "yes" : "NO",
              r->measures.g1_max_deg);
  for (Segment s : kAllSegments) {
    std::printf("  %-10s %.4f m2  %.5f m3\n", to_string(s),
                r->measures.segment_area_mm2[index_of(s)] / kMm2PerM2,
                r->measures.segment_volume_mm3[index_of(s)] / kMm3PerM3);
  }
  return 0;
}

}  // namespace

Runner add_reconstruct_command(CLI::App& app) {
  auto o = std::make_shared<ReconstructCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "reconstruct", "Scan to a watertight, G1 surface of bicubic patches, measured");
  cmd->add_option("SCAN", o->scan, "Scan file: PLY, XYZ/ASC/PTS/CSV/TXT, OBJ or STL")->required();
  cmd->add_option("-o,--output", o->outputs,
                  "Write the surface here; repeat for several. Format by extension: .step/.stp, "
                  ".iges/.igs (exact B-spline faces), .glb/.gltf (Draco-compressed), .stl, .obj");
  cmd->add_option("--report", o->report, "Write the figures as one JSON object");
  const std::map<std::string, StepSchema> schemas = {
      {"ap214", StepSchema::kAP214}, {"ap242", StepSchema::kAP242}, {"ap203", StepSchema::kAP203}};
  cmd->add_option("--step-schema", o->exports.step_schema, "STEP application protocol")
      ->transform(CLI::CheckedTransformer(schemas, CLI::ignore_case))
      ->default_str("ap214");
  const std::map<std::string, StepFaces> faces = {{"patch", StepFaces::kPatch},
                                                  {"segment", StepFaces::kSegment}};
  cmd->add_option("--faces", o->exports.step_faces,
                  "STEP faces: one per patch, or patches merged per segment region")
      ->transform(CLI::CheckedTransformer(faces, CLI::ignore_case))
      ->default_str("patch");
  cmd->add_flag("--step-pcurves", o->exports.step_pcurves,
                "STEP: write each edge's parameter-space curves too (SURFACE_CURVE; 1.5x the "
                "file), for receivers that do not make them");
  const std::map<std::string, IgesForm> forms = {{"faces", IgesForm::kTrimmedFaces},
                                                 {"brep", IgesForm::kBrepSolid}};
  cmd->add_option("--iges-form", o->exports.iges_form,
                  "IGES: trimmed B-spline faces (type 144/128) or a B-rep solid (MSBO)")
      ->transform(CLI::CheckedTransformer(forms, CLI::ignore_case))
      ->default_str("faces");
  cmd->add_option("--tolerance", o->exports.tolerance_mm,
                  "Chordal tolerance of the glTF/STL/OBJ tessellation, mm")
      ->check(CLI::Range(0.001, 10.0))
      ->capture_default_str();
  cmd->add_option("--draco-bits", o->exports.draco_bits, "glTF: Draco position quantization bits")
      ->check(CLI::Range(8, 30))
      ->capture_default_str();
  cmd->add_flag("--no-draco", o->no_draco, "glTF: write plain, uncompressed buffers");
  add_axes_options(*cmd, o->axes);
  cmd->add_option("--patch-size", o->pipeline.join.patch_size_mm, "Target patch edge length, mm")
      ->check(CLI::Range(5.0, 200.0))
      ->capture_default_str();
  cmd->add_option("--min-intensity", o->min_intensity,
                  "Drop points below this intensity (default: from the histogram)");
  cmd->add_option("--slice", o->pipeline.join.field.slice_mm, "Grid slice thickness, mm")
      ->check(CLI::Range(0.5, 50.0))
      ->capture_default_str();
  cmd->add_option("--sectors", o->pipeline.join.field.sectors, "Grid sectors per slice")
      ->check(CLI::Range(8, 1024))
      ->capture_default_str();
  cmd->add_option("--smooth", o->pipeline.join.field.smooth_passes,
                  "Grid mean-filter passes (-1: from the measured noise)")
      ->check(CLI::Range(-1, 20))
      ->capture_default_str();
  cmd->add_option("--debug-dir", o->debug_dir, "Write every stage's output (PLY, OBJ) here");
  cmd->add_flag("-v,--verbose", o->verbose,
                "Progress per stage even when stderr is not a terminal");
  return [o] { return run(*o); };
}

}  // namespace bodyskin::cli
