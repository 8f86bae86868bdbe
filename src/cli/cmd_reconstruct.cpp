// bodyskin reconstruct SCAN -o OUT... --report REPORT.json: the whole pipeline, measured
// and exported.
#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "cli/cli_util.h"
#include "cli/commands.h"
#include "cli/debug_output.h"
#include "core/atomic_file.h"
#include "core/json_text.h"
#include "core/limits.h"
#include "core/source_date.h"
#include "core/temp_registry.h"
#include "exporters/export.h"
#include "exporters/render/render_views.h"
#include "io/scan_reader.h"
#include "reconstruct/plausibility.h"
#include "reconstruct/reconstruct.h"
#include "report/report.h"

namespace bodyskin::cli {

namespace {

struct ReconstructCliOptions {
  std::string scan, report, debug_dir, views_dir;
  std::vector<std::string> outputs;
  ExportOptions exports;
  bool no_draco = false;
  AxesOptions axes;
  ReconstructOptions pipeline;
  float min_intensity = -1;  // < 0: from the histogram
  bool verbose = false;
  bool no_fit = false;                 // --no-fit
  bool no_untangle = false;            // --no-untangle
  bool require_complete = false;       // --require-complete: coverage warnings are errors
  bool vertices_only = false;          // --vertices-only: a mesh's faces ignored
  std::optional<std::string> patches;  // --patches: the part to write (none: the whole body)
  std::vector<double> transform;       // --transform: 12 numbers, rigid (empty: none)
};

// "0-99,250,7": ascending, each once. Syntax only; the range is checked against the surface.
Result<std::vector<int>> parse_patch_list(const std::string& text) {
  std::vector<int> out;
  const auto bad = [&](const std::string& why) {
    return usage_error("--patches '" + text + "': " + why +
                       " (expected indices and ranges such as 0-99,250)");
  };
  std::size_t at = 0;
  while (at <= text.size()) {
    const std::size_t comma = std::min(text.find(',', at), text.size());
    const std::string item = text.substr(at, comma - at);
    const std::size_t dash = item.find('-');
    int first = 0, last = 0;
    const auto number = [](const std::string& t, int* v) {
      if (t.empty() || t.size() > 9 || t.find_first_not_of("0123456789") != std::string::npos)
        return false;
      *v = std::stoi(t);
      return true;
    };
    if (dash == std::string::npos
            ? !number(item, &first)
            : !number(item.substr(0, dash), &first) || !number(item.substr(dash + 1), &last)) {
      return bad("'" + item + "' is not an index or a range");
    }
    if (dash == std::string::npos) last = first;
    if (last < first) return bad("the range '" + item + "' runs backwards");
    if (static_cast<long long>(out.size()) + (last - first) > 10'000'000) return bad("too many");
    for (int p = first; p <= last; ++p) out.push_back(p);
    at = comma + 1;
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

// --transform: a rotation (orthonormal, determinant +1, within 1e-6) and a translation in
// mm, row-major 3 x 4 as FreeCAD's Placement.toMatrix() gives its first three rows.
Result<Eigen::Isometry3d> parse_transform(const std::vector<double>& m) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) t.matrix()(r, c) = m[static_cast<std::size_t>(4 * r + c)];
  }
  const Eigen::Matrix3d rot = t.linear();
  if (!t.matrix().allFinite() ||
      (rot.transpose() * rot - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 ||
      rot.determinant() < 0) {
    return usage_error(
        "--transform: not a rigid motion (the 3 x 3 part must be a rotation: orthonormal, "
        "determinant +1); the body's figures would change");
  }
  return t;
}

// One line for stderr: what a mesh input became.
std::string describe_mesh_input(const MeshInput& m) {
  const SurfaceEdges& e = m.edges;
  const std::string topology =
      !e.closed() ? "open (" + std::to_string(e.open) + " border, " +
                        std::to_string(e.misoriented) + " misoriented edges)"
      : e.manifold() ? std::string("closed")
                     : "closed (" + std::to_string(e.non_manifold) + " pinched edges)";
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "mesh of %zu vertices, %zu triangles, %s, %.4f m2; its surface sampled with %zu "
                "points %.2g mm apart%s",
                m.vertices, m.triangles, topology.c_str(), m.area_mm2 / kMm2PerM2, m.samples,
                m.spacing_mm,
                m.clean_skipped ? "; not cleaned (a closed surface has no booth in it)" : "");
  return buf;
}

// The report's figures of `run` (report/report.h) under these options.
nlohmann::json make_report(const ReconstructCliOptions& o, const ReconstructRun* run) {
  ReportContext c;
  c.scan = o.scan;
  c.outputs = o.outputs;
  if (!o.views_dir.empty()) c.views = body_view_paths(o.views_dir);
  c.patch_size_mm = o.pipeline.join.patch_size_mm;
  c.untangle_enabled = o.pipeline.untangle.enabled;
  return report_json(c, run);
}

// What a failed run leaves: its report and the debug files of the stages that ran.
struct Evidence {
  nlohmann::json report;           // make_report's, without the error
  std::vector<std::string> debug;  // the debug files written, to be put in place with it
  std::string lost;                // why some of them could not be written ("": all were)
};

// The evidence of a failed run (README, "Report"): the report with its `error` {stage,
// message, exit_code} and no outputs, and the debug files written, put in place without
// the other outputs, whose temporaries the set removes: every previous -o file stays as it
// was, and an earlier report is replaced (the report is the record of this run). Prints
// the error line and returns its exit code, also when the evidence cannot be written
// (the line then says why).
int fail_with_evidence(const ReconstructCliOptions& o, OutputSet& outputs, Evidence ev,
                       const std::string& stage, const Error& e) {
  std::vector<std::string> keep = std::move(ev.debug);
  if (!o.report.empty()) {
    report_error(stage, e, ev.report);
    if (Status s = write_report(o.report, ev.report); s.ok()) {
      keep.push_back(o.report);
    } else {
      ev.lost = s.error().message;
    }
  }
  if (!keep.empty()) {
    if (Status s = outputs.commit_only(keep); !s.ok()) ev.lost = s.error().message;
  }
  if (ev.lost.empty()) return report(e);
  return report(Error{e.code, e.message +
                                  " (the failed run's report or debug files were not "
                                  "written: " +
                                  ev.lost + ")"});
}

// Every file the run writes, each named by its option for the messages: -o (and a .gltf's
// buffer), --report, --debug-dir's files, --views' pictures.
std::vector<NamedOutput> outputs_of(const ReconstructCliOptions& o) {
  std::vector<NamedOutput> out;
  for (const std::string& path : o.outputs) {
    for (const std::string& file : files_of_output(path)) {
      out.push_back({file == path ? "-o" : "the buffer of -o " + path + ",", file});
    }
  }
  if (!o.report.empty()) out.push_back({"--report", o.report});
  if (!o.debug_dir.empty()) {
    for (const std::string& file : debug_output_paths(o.debug_dir)) {
      out.push_back({"--debug-dir", file});
    }
  }
  if (!o.views_dir.empty()) {
    for (const std::string& file : body_view_paths(o.views_dir)) out.push_back({"--views", file});
  }
  return out;
}

int reconstruct_and_write(ReconstructCliOptions& o,
                          const std::optional<Eigen::Isometry3d>& transform,
                          const std::vector<int>& selection, OutputSet& outputs);

int run(ReconstructCliOptions o) {
  install_interrupt_cleanup("reconstruct");
  o.exports.draco = !o.no_draco;
  o.pipeline.fit.enabled = !o.no_fit;
  o.pipeline.untangle.enabled = !o.no_untangle;
  o.pipeline.check_crossings = true;  // the report's self_intersections
  // Every output's format and directory are checked before the work starts.
  if (Status s = check_export_paths(o.outputs); !s.ok()) return report(s.error());
  if (auto epoch = source_date_epoch(); !epoch.ok()) return report(epoch.error());
  std::optional<Eigen::Isometry3d> transform;
  if (!o.transform.empty()) {
    auto t = parse_transform(o.transform);
    if (!t.ok()) return report(t.error());
    transform = *t;
  }
  std::vector<int> selection;  // its range is checked against the surface below
  if (o.patches) {
    auto p = parse_patch_list(*o.patches);
    if (!p.ok()) return report(p.error());
    selection = std::move(*p);
  }
  if (o.patches && o.exports.step_faces != StepFaces::kPatch) {
    return report(
        usage_error("--patches writes one face per patch: it cannot be combined with "
                    "--faces segment"));
  }
  const std::vector<NamedOutput> named = outputs_of(o);
  if (Status s = check_distinct_outputs({o.scan}, named); !s.ok()) return report(s.error());
  // The debug and views folders are made now, for their files' temporaries; removed again
  // if the run fails and they were new.
  std::vector<std::string> made_dirs;
  for (const auto& [dir, what] :
       {std::pair{o.debug_dir, "debug"}, std::pair{o.views_dir, "views"}}) {
    if (dir.empty()) continue;
    std::error_code ec;
    if (std::filesystem::create_directories(dir, ec)) made_dirs.push_back(dir);
    if (ec) {
      return report(output_error(std::string("cannot create the ") + what + " folder " + dir +
                                 ": " + ec.message()));
    }
  }
  std::vector<std::string> paths;
  for (const NamedOutput& n : named) paths.push_back(n.path);
  int code = 0;
  {
    // Each output's temporary now: an unwritable one fails before any work.
    auto set = OutputSet::open(paths);
    code = set.ok() ? reconstruct_and_write(o, transform, selection, **set) : report(set.error());
  }
  // A new folder that holds nothing after a failure (the set removed its files, and no
  // stage's files were kept) goes again.
  for (const std::string& dir : made_dirs) {
    std::error_code ec;
    if (code != 0 && std::filesystem::is_empty(dir, ec)) std::filesystem::remove(dir, ec);
  }
  return code;
}

// A stage failed: its report and the debug files of the stages that ran (fail_with_evidence).
int fail_in_stage(const ReconstructCliOptions& o, OutputSet& outputs, const ReconstructRun& run) {
  Evidence ev{make_report(o, &run), {}, ""};
  if (!o.debug_dir.empty()) {
    auto written = write_debug_outputs(o.debug_dir, run);
    if (written.ok()) {
      ev.debug = std::move(*written);
    } else {
      ev.lost = written.error().message;
    }
  }
  const Error& e = run.failure->error;
  return fail_with_evidence(o, outputs, std::move(ev), to_string(run.failure->stage),
                            Error{e.code, o.scan + ": " + e.message});
}

// The notes on stderr before the warnings: the axes taken, what a mesh input became, and
// an intensity threshold not applied.
void print_notes(const ReconstructCliOptions& o, const Reconstruction& r, bool has_intensity) {
  std::fprintf(stderr, "axes: %s\n", r.axes.describe().c_str());
  if (r.mesh_input.sampled)
    std::fprintf(stderr, "input: %s\n", describe_mesh_input(r.mesh_input).c_str());
  if (!r.clean.report.intensity_used && !r.mesh_input.sampled) {
    std::fprintf(stderr, "warning: %s: no intensity threshold was applied: %s\n", o.scan.c_str(),
                 has_intensity
                     ? "the intensity histogram has no clear valley; give --min-intensity "
                       "if the scan has secondary reflections"
                     : "the scan has no intensity, so secondary reflections, if the scanner "
                       "makes them, cannot be told from the body");
  }
}

// Every -o file, from the one surface, moved by `transform` when there is one; the figures
// of `part` when a selection is written.
Status write_surfaces(const ReconstructCliOptions& o, const Reconstruction& r,
                      const std::optional<Eigen::Isometry3d>& transform,
                      const std::vector<int>& selection, const SurfaceMeasures& part,
                      Progress& progress) {
  PatchSurface moved;
  if (transform) {
    moved = r.patches.surface;
    for (Patch& p : moved.patches) {
      for (auto& row : p.cp) {
        for (Eigen::Vector3d& q : row) q = *transform * q;
      }
    }
  }
  ExportInput in;
  in.surface = transform ? &moved : &r.patches.surface;
  in.measures = selection.empty() ? &r.measures : &part;
  in.selection = selection;
  in.product_name = std::filesystem::path(o.scan).stem().string();
  std::string names;
  for (const std::string& path : o.outputs) names += (names.empty() ? "" : ", ") + path;
  progress.begin("write " + names);
  Status s = write_exports(o.outputs, in, o.exports);
  progress.end();
  return s;
}

// The figures on stdout: the whole surface, each segment with its coverage, the selection.
void print_figures(const Reconstruction& r, const nlohmann::json& rep,
                   const std::vector<int>& selection, const SurfaceMeasures& part) {
  std::printf("patches %zu  area %.4f m2  volume %.5f m3  watertight %s  g1_max %.3g deg\n",
              r.patches.surface.patches.size(), rep["area_m2"].get<double>(),
              rep["volume_m3"].get<double>(), r.measures.watertight ? "yes" : "NO",
              r.measures.g1_max_deg);
  for (Segment s : kAllSegments) {
    const SegmentCoverage& c = r.coverage.segments[index_of(s)];
    std::printf("  %-10s %.4f m2  %.5f m3  coverage %3.0f%%", to_string(s),
                r.measures.segment_area_mm2[index_of(s)] / kMm2PerM2,
                r.measures.segment_volume_mm3[index_of(s)] / kMm3PerM3, 100 * c.fraction);
    if (c.largest_missing.patches > 0) {
      std::printf("  largest gap %.0f deg x %.0f mm", c.largest_missing.degrees,
                  c.largest_missing.height_mm);
    }
    std::printf("\n");
  }
  if (!selection.empty()) {
    std::printf("selection: %zu patches, area %.6f m2\n", selection.size(),
                part.area_mm2 / kMm2PerM2);
  }
}

// The pipeline and every output, written into `outputs`' temporaries and committed together
// at the end: a failure anywhere leaves no new file and every previous one as it was, but
// for the evidence of a failure after the work began (fail_with_evidence).
int reconstruct_and_write(ReconstructCliOptions& o,
                          const std::optional<Eigen::Isometry3d>& transform,
                          const std::vector<int>& selection, OutputSet& outputs) {
  Progress progress(o.verbose || stderr_is_terminal());
  progress.begin("read");
  auto cloud = read_scan(o.scan);
  progress.end();
  if (!cloud.ok()) {
    return fail_with_evidence(o, outputs, {make_report(o, nullptr), {}, ""}, "read", cloud.error());
  }
  const bool has_intensity = cloud->has_intensity();
  o.pipeline.units = o.axes.parsed_units();
  o.pipeline.up = o.axes.parsed_up();
  if (o.min_intensity >= 0) o.pipeline.clean.min_intensity = o.min_intensity;
  o.pipeline.sample.use_faces = !o.vertices_only;
  const StageCallback show = [&](const std::string& stage, bool done, double) {
    if (done) {
      progress.end();
    } else {
      progress.begin(stage);
    }
  };
  const ReconstructRun run = run_reconstruction(std::move(*cloud), o.pipeline, show);
  if (!run.ok()) return fail_in_stage(o, outputs, run);
  const Reconstruction* r = &run.result;
  if (Status s = check_selection({&r->patches.surface, nullptr, "", selection}); !s.ok()) {
    return report(usage_error("--patches: " + s.error().message));
  }
  print_notes(o, *r, has_intensity);

  const PlausibilityFigures figures = plausibility_figures(*r);
  std::vector<std::string> warnings = plausibility_warnings(figures);
  const std::vector<std::string> incomplete = coverage_warnings(r->coverage, o.pipeline.coverage);
  if (o.require_complete && !incomplete.empty()) {
    // A failed run like any other: its report (with the coverage) and no surface.
    Evidence ev{make_report(o, &run), {}, ""};
    ev.report["warnings"] = incomplete;
    return fail_with_evidence(
        o, outputs, std::move(ev), to_string(PipelineStage::kMeasure),
        reconstruct_error(o.scan + ": --require-complete: " + incomplete.front()));
  }
  warnings.insert(warnings.end(), incomplete.begin(), incomplete.end());
  if (r->crossings) {
    for (const std::string& w : crossing_warnings(*r->crossings, r->patches.surface))
      warnings.push_back(w);
  }
  for (const std::string& w : warnings)
    std::fprintf(stderr, "warning: %s: %s\n", o.scan.c_str(), w.c_str());

  const SurfaceMeasures part = measure_selection(r->patches.surface, r->measures, selection);
  nlohmann::json rep = make_report(o, &run);
  rep["warnings"] = warnings;  // [] when none
  rep["height_m"] = figures.height_mm / 1000;
  if (!selection.empty()) report_selection(selection, part, rep);
  if (!o.transform.empty()) rep["transform"] = o.transform;

  std::vector<std::string> debug_files;
  if (!o.debug_dir.empty()) {
    progress.begin("debug output");
    auto written = write_debug_outputs(o.debug_dir, run);
    progress.end();
    if (!written.ok()) {
      return fail_with_evidence(o, outputs, {rep, {}, ""}, "write", written.error());
    }
    debug_files = std::move(*written);
  }
  if (!o.outputs.empty()) {
    Status s = write_surfaces(o, *r, transform, selection, part, progress);
    if (!s.ok()) return fail_with_evidence(o, outputs, {rep, debug_files, ""}, "write", s.error());
  }
  if (!o.views_dir.empty()) {
    progress.begin("views " + o.views_dir);
    Status s =
        render_views(r->patches.surface, body_views(r->segmentation.landmarks, r->patches.surface),
                     body_view_paths(o.views_dir));
    progress.end();
    if (!s.ok()) return fail_with_evidence(o, outputs, {rep, debug_files, ""}, "write", s.error());
  }
  if (!o.report.empty()) {
    if (Status s = write_report(o.report, rep); !s.ok()) return report(s.error());
  }
  if (Status s = outputs.commit_all(); !s.ok()) return report(s.error());
  print_figures(*r, rep, selection, part);
  return 0;
}

}  // namespace

Runner add_reconstruct_command(CLI::App& app) {
  auto o = std::make_shared<ReconstructCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "reconstruct", "Scan to a watertight, G1 surface of bicubic patches, measured");
  cmd->add_option("SCAN", o->scan, "Scan file: PLY, PCD, XYZ/ASC/PTS/CSV/TXT, OBJ or STL")
      ->required();
  cmd->add_option("-o,--output", o->outputs,
                  "Write the surface here; repeat for several. Format by extension: .step/.stp, "
                  ".iges/.igs (exact B-spline faces), .glb/.gltf (Draco-compressed), .stl, .obj");
  cmd->add_option("--report", o->report,
                  "Write the figures as one JSON object; a failed run's too, with its error");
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
                  "IGES: trimmed B-spline faces (type 144/128) or a B-rep solid (MSBO; a "
                  "--patches part is an open shell of its faces either way)")
      ->transform(CLI::CheckedTransformer(forms, CLI::ignore_case))
      ->default_str("faces");
  cmd->add_option("--tolerance", o->exports.tolerance_mm,
                  "Chordal tolerance of the glTF/STL/OBJ tessellation, mm")
      ->check(finite_number())
      ->check(CLI::Range(kMinToleranceMm, kMaxToleranceMm))
      ->capture_default_str();
  cmd->add_option("--draco-bits", o->exports.draco_bits, "glTF: Draco position quantization bits")
      ->check(CLI::Range(8, 30))
      ->capture_default_str();
  cmd->add_flag("--no-draco", o->no_draco, "glTF: write plain, uncompressed buffers");
  cmd->add_option("--patches", o->patches,
                  "Write only these patches (indices as in the report's patch_segments, e.g. "
                  "0-99,250): an open surface of the same faces or triangles as the whole");
  cmd->add_option("--transform", o->transform,
                  "Move the written surface by a rigid motion: 12 numbers, the rows of a 3 x 4 "
                  "matrix [R | t] (t in mm), comma-separated; the figures are unchanged")
      ->delimiter(',')
      ->expected(12)
      ->check(finite_number());
  add_axes_options(*cmd, o->axes);
  cmd->add_flag("--vertices-only", o->vertices_only,
                "A mesh (OBJ, STL, PLY with faces): reconstruct from its vertices alone, not "
                "from points sampled on its surface");
  cmd->add_option("--patch-size", o->pipeline.join.patch_size_mm, "Target patch edge length, mm")
      ->check(finite_number())
      ->check(CLI::Range(kMinPatchSizeMm, kMaxPatchSizeMm))
      ->capture_default_str();
  cmd->add_option("--min-intensity", o->min_intensity,
                  "Drop points below this intensity (default: from the histogram)")
      ->check(finite_number());
  // The grid stage's (grid/body_fields.h); --slice, --sectors and --smooth as before.
  cmd->add_option("--grid-slice,--slice", o->pipeline.grid.field.slice_mm,
                  "Grid stage: slice thickness of the segments' cylinders, mm")
      ->check(finite_number())
      ->check(CLI::Range(0.5, 50.0))
      ->capture_default_str();
  cmd->add_option("--grid-sectors,--sectors", o->pipeline.grid.field.sectors,
                  "Grid stage: sectors per slice, at most")
      ->check(CLI::Range(8, 1024))
      ->capture_default_str();
  cmd->add_option("--grid-smooth,--smooth", o->pipeline.grid.field.smooth_passes,
                  "Grid stage: mean-filter passes (-1: from the measured noise)")
      ->check(CLI::Range(-1, 20))
      ->capture_default_str();
  cmd->add_option("--fit-fairness", o->pipeline.fit.fairness,
                  "Fit stage: weight of the smoothness of the vertices' displacements against "
                  "the points (larger: smoother, less close to the points)")
      ->check(finite_number())
      ->check(CLI::Range(0.01, 1000.0))
      ->capture_default_str();
  cmd->add_flag("--no-fit", o->no_fit,
                "Leave the vertices where the grid put them (no least-squares fit to the points)");
  cmd->add_flag("--no-untangle", o->no_untangle,
                "Leave the surface as the patch stage built it where it crosses itself (no "
                "smoothing of the folds; they are still found and reported)");
  cmd->add_flag("--require-complete", o->require_complete,
                "Fail (exit 5) when the scan misses a region of the torso or a leg over 90 deg "
                "x 100 mm (a capture from one side), instead of warning");
  cmd->add_option("--debug-dir", o->debug_dir,
                  "Write every stage's output (PLY, OBJ) here; after a failure, those of the "
                  "stages that ran");
  cmd->add_option("--views", o->views_dir,
                  "Write PNG pictures of the surface here: the whole body from three sides and "
                  "close-ups of the armpits, shoulders and crotch (OpenGL offscreen; an Xvfb is "
                  "started when DISPLAY is not set)");
  cmd->add_flag("-v,--verbose", o->verbose,
                "Progress per stage even when stderr is not a terminal");
  return [o] { return run(*o); };
}

}  // namespace bodyskin::cli
