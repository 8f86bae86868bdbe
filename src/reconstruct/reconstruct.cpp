#include "reconstruct/reconstruct.h"

#include <algorithm>
#include <chrono>
#include <string>

#include "core/tri_mesh.h"

// How reconstruct.h's pipeline is put together (the contracts are in the header).
//
// Mesh inputs. A scan with faces (a mesh: PointCloud::triangles) is a surface: after the
// axes its surface is sampled uniformly by area (sample/surface_sample.h) and the samples
// go on in place of its vertices (before issue 13 a mesh was read as its vertices alone:
// MeshSampleOptions::use_faces false). The spacing follows what the later stages resolve:
// the grid's slices (grid.field.slice_mm) and the patches (join.patch_size_mm); by default
// the smaller of kSpacingPerSlice x the slice thickness and kSpacingPerPatch x the patch
// size (2.5 mm at the defaults; the figures are at kSpacingPerSlice below).
//
// Closed meshes (skip_clean_when_closed). A closed mesh (surface_edges) is taken for the
// body's own surface: nothing of the scanner's booth is in it, and the clean stage's
// filters (walls, floor, outliers: designed for the clouds of a scanner) are skipped; on
// the test meshes they removed no sample. An open mesh (holes, flipped triangles) is
// cleaned like a cloud. Closed pieces beside the body, say a closed floor slab, are not
// told apart: the mesh counts as closed.
//
// Untangle (check_crossings). The stage takes 0.3-0.5 s a body; `bodyskin reconstruct`
// turns it on, the library's callers (tests, tools) when they want it.

namespace bodyskin {

namespace {

// The samples' mean spacing against what the later stages resolve. The grid takes the
// median radius of each (slice, sector) cell: 5 mm slices and up to 64 sectors, 2.5 mm
// wide round a wrist of 160 mm, 15 mm round a torso; at 2.5 mm spacing a wrist cell holds
// about two samples, a torso cell twelve. The patches (25 mm) are ten spacings long.
// (tools/evaluate_meshes measures the effect of the spacing.)
constexpr double kSpacingPerSlice = 0.5;
constexpr double kSpacingPerPatch = 0.1;

class StageTimer {
 public:
  StageTimer(Reconstruction& r, const StageCallback& cb) : r_(r), cb_(cb) {}
  void begin(PipelineStage stage) {
    stage_ = to_string(stage);
    t0_ = std::chrono::steady_clock::now();
    if (cb_) cb_(stage_, false, 0);
  }
  void end() {
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0_).count();
    r_.timings_ms.emplace_back(stage_, ms);
    if (cb_) cb_(stage_, true, ms);
  }

 private:
  Reconstruction& r_;
  const StageCallback& cb_;
  std::string stage_;
  std::chrono::steady_clock::time_point t0_;
};

// The steps: each fills its part of `r`, as far as it gets when it fails.

Status decide_axes_step(PointCloud& scan, const ReconstructOptions& o, Reconstruction& r) {
  if (scan.empty()) return reconstruct_error("the scan has no points");
  auto axes = normalize_axes(scan.positions, o.units, o.up);
  BODYSKIN_TRY(axes);
  r.axes = *axes;
  return ok_status();
}

// Replaces the mesh `scan` (mm, Z up) by points sampled on its surface; says what it saw
// in `info`. Its vertices stay the points when the triangles have no area at all.
Status sample_mesh(PointCloud& scan, const ReconstructOptions& o, MeshInput& info) {
  const std::size_t n = scan.positions.size();
  for (std::size_t i = 0; i < scan.triangles.size(); ++i) {
    for (const int v : scan.triangles[i]) {
      if (v < 0 || static_cast<std::size_t>(v) >= n) {
        return reconstruct_error("sample: triangle " + std::to_string(i) + " refers to vertex " +
                                 std::to_string(v) + " of " + std::to_string(n));
      }
    }
  }
  TriMesh mesh{std::move(scan.positions), std::move(scan.triangles)};
  info.sampled = true;
  info.vertices = mesh.vertices.size();
  info.triangles = mesh.triangles.size();
  info.edges = surface_edges(mesh.triangles);
  info.volume_mm3 = mesh_volume(mesh);
  SurfaceSampleOptions so;
  so.spacing = mesh_sample_spacing(o);
  so.max_points = o.sample.max_points;
  so.seed = o.sample.seed;
  SurfaceSample s = sample_surface(mesh.vertices, mesh.triangles, so);
  info.area_mm2 = s.area;
  info.spacing_mm = s.spacing;
  info.degenerate = s.degenerate;
  scan.intensity.clear();  // a vertex's intensity says nothing of the points between them
  if (s.points.empty()) {
    scan.positions = std::move(mesh.vertices);
  } else {
    scan.positions = std::move(s.points);
  }
  info.samples = scan.positions.size();
  info.clean_skipped = o.sample.skip_clean_when_closed && info.edges.closed();
  return ok_status();
}

Status clean_step(PointCloud& scan, const ReconstructOptions& o, Reconstruction& r) {
  scan.triangles.clear();  // faces unused (use_faces false) are not the clean stage's
  CleanOptions clean = o.clean;
  if (r.mesh_input.clean_skipped) clean.spatial = clean.proximity = false;
  auto cleaned = clean_points(scan, clean);
  BODYSKIN_TRY(cleaned);
  r.clean = std::move(*cleaned);  // kept when too few are left: what a failed run shows
  return check_body_points(r.clean.report);
}

// The opposite sign of the same axis.
UpAxis turned_over(UpAxis up) {
  switch (up) {
    case UpAxis::kY:
      return UpAxis::kMinusY;
    case UpAxis::kMinusY:
      return UpAxis::kY;
    case UpAxis::kZ:
      return UpAxis::kMinusZ;
    default:
      return UpAxis::kZ;
  }
}

// A half turn about X (Z up to -Z up, core/axes.h): what the other sign of the up axis gives.
void turn_over(std::vector<Eigen::Vector3d>& p) {
  AxesDecision minus_z;
  minus_z.units = Units::kMillimetres;
  minus_z.up = UpAxis::kMinusZ;
  apply_axes(p, minus_z);
}

Status segment_step(const ReconstructOptions& o, Reconstruction& r) {
  auto seg = segment_body(r.clean.body, o.segment, &r.segment_figures);
  if (!seg.ok() && r.axes.up_detected && !r.axes.floor_found) {
    // Without a floor, "auto" up took the axis's + sign: a body upside down (a depth
    // camera's cloud, y down, cropped to the body) fails here. Turned over, it may be a
    // standing body: then the body told the sign. Else the message says how to give it.
    turn_over(r.clean.body.positions);
    SegmentFigures turned_figures;
    auto turned = segment_body(r.clean.body, o.segment, &turned_figures);
    if (turned.ok()) {
      r.axes.up = turned_over(r.axes.up);
      r.axes.sign_from_body = true;
      r.segment_figures = turned_figures;
      r.segmentation = std::move(*turned);
      return ok_status();
    }
    turn_over(r.clean.body.positions);  // back as it was, for the report's figures
    const bool y = up_axis_index(r.axes.up) == 1;
    const bool plus = up_axis_sign(r.axes.up) > 0;
    const std::string taken = std::string(plus ? "+" : "-") + (y ? "y" : "z");
    const std::string other = std::string(plus ? "-" : "") + (y ? "y" : "z");
    return Error{seg.error().code,
                 seg.error().message + "; the up axis was taken as " + taken +
                     " with no floor in the scan to tell its sign (nor is it a standing body "
                     "the other way up): if the body is upside down, give --up " +
                     other};
  }
  BODYSKIN_TRY(seg);
  r.segmentation = std::move(*seg);
  return ok_status();
}

Status grid_step(const ReconstructOptions& o, Reconstruction& r) {
  auto fields = build_fields(r.clean.body, r.segmentation, o.grid);
  BODYSKIN_TRY(fields);
  r.fields = std::move(*fields);
  return ok_status();
}

Status join_step(const ReconstructOptions& o, Reconstruction& r) {
  auto mesh = build_body_mesh(r.fields, o.join);
  BODYSKIN_TRY(mesh);
  r.body_mesh = std::move(*mesh);
  return ok_status();
}

// The fit's reach in patch sizes (fit/fit_vertices.h: FitOptions, measured).
constexpr double kFitReachPatches = 1.8;

Status fit_step(const ReconstructOptions& o, Reconstruction& r) {
  // Arms held out (a T-pose), the fit is left out: it took the scanner's raised-arm scans
  // below 1.5 % of their area (-1.60 %, -1.35 % without), and capped to keep them, it put
  // the T-pose meshes of tools/evaluate_corpus over (fit/fit_vertices.h). Their shoulder
  // rows (issue 14) first.
  if (r.segmentation.landmarks.arms_held_out) {
    r.fit = {};
    r.fit.vertices = static_cast<int>(r.body_mesh.mesh.vertices.size());
    r.fit_skipped = "arms held out";
    return ok_status();
  }
  FitOptions fo = o.fit;
  if (!(fo.reach_mm > 0)) fo.reach_mm = kFitReachPatches * o.join.patch_size_mm;
  r.fit = fit_vertices(r.body_mesh.mesh, r.clean.body.positions, fo);
  return ok_status();
}

Status patch_step(Reconstruction& r) {
  auto patches = build_patches(r.body_mesh.mesh);
  BODYSKIN_TRY(patches);
  r.patches = std::move(*patches);
  return ok_status();
}

Status untangle_step(const ReconstructOptions& o, Reconstruction& r) {
  UntangleOptions uo = o.untangle;
  // Arms held out (a T-pose), the crossings are checked but not smoothed: the folds are all
  // along the arms' rings at the shoulders, and smoothing them halved the crossing patches
  // of the four bodies (tools/evaluate_bodies --arms-in -50, seed 1: 381 -> 203) but took
  // their area from -0.04 … -0.43 % to -1.26 … -1.79 % (tangential rounds alone: 380, no
  // gain). As the fit stage, left for the shoulder rows of issue 14.
  if (uo.enabled && r.segmentation.landmarks.arms_held_out) {
    uo.enabled = false;
    r.untangle_skipped = "arms held out";
  }
  SurfaceCrossings c;
  auto st = untangle(r.body_mesh.mesh, r.patches, c, uo);
  BODYSKIN_TRY(st);
  r.untangle = *st;
  r.crossings = std::move(c);
  return ok_status();
}

Status measure_step(const ReconstructOptions& o, Reconstruction& r) {
  r.measures = measure_surface(r.patches.surface, o.measure);
  r.coverage = measure_coverage(r.body_mesh.mesh, r.clean.body.positions, o.coverage);
  return ok_status();
}

}  // namespace

double mesh_sample_spacing(const ReconstructOptions& o) {
  if (o.sample.spacing_mm > 0) return o.sample.spacing_mm;
  return std::min(kSpacingPerSlice * o.grid.field.slice_mm,
                  kSpacingPerPatch * o.join.patch_size_mm);
}

const char* to_string(PipelineStage stage) {
  switch (stage) {
    case PipelineStage::kAxes:
      return "axes";
    case PipelineStage::kSample:
      return "sample";
    case PipelineStage::kClean:
      return "clean";
    case PipelineStage::kSegment:
      return "segment";
    case PipelineStage::kGrid:
      return "grid";
    case PipelineStage::kJoin:
      return "join";
    case PipelineStage::kFit:
      return "fit";
    case PipelineStage::kPatch:
      return "patch";
    case PipelineStage::kUntangle:
      return "untangle";
    case PipelineStage::kMeasure:
      return "measure";
  }
  return "?";
}

ReconstructRun run_reconstruction(PointCloud scan, const ReconstructOptions& o,
                                  const StageCallback& on_stage) {
  ReconstructRun run;
  Reconstruction& r = run.result;
  r.input_points = scan.size();
  struct Step {
    PipelineStage stage;
    bool runs;  // the sample stage only for a mesh (a scan with faces); fit unless disabled
    std::function<Status()> step;
  };
  const Step steps[] = {
      {PipelineStage::kAxes, true, [&] { return decide_axes_step(scan, o, r); }},
      {PipelineStage::kSample, scan.has_faces() && o.sample.use_faces,
       [&] { return sample_mesh(scan, o, r.mesh_input); }},
      {PipelineStage::kClean, true, [&] { return clean_step(scan, o, r); }},
      {PipelineStage::kSegment, true, [&] { return segment_step(o, r); }},
      {PipelineStage::kGrid, true, [&] { return grid_step(o, r); }},
      {PipelineStage::kJoin, true, [&] { return join_step(o, r); }},
      {PipelineStage::kFit, o.fit.enabled, [&] { return fit_step(o, r); }},
      {PipelineStage::kPatch, true, [&] { return patch_step(r); }},
      {PipelineStage::kUntangle, o.check_crossings, [&] { return untangle_step(o, r); }},
      {PipelineStage::kMeasure, true, [&] { return measure_step(o, r); }},
  };
  StageTimer timer(r, on_stage);
  for (const Step& st : steps) {
    if (!st.runs) continue;
    timer.begin(st.stage);
    Status s = st.step();
    timer.end();
    if (!s.ok()) {
      run.failure = StageFailure{st.stage, s.error()};
      break;
    }
  }
  return run;
}

Result<Reconstruction> reconstruct(PointCloud scan, const ReconstructOptions& options,
                                   const StageCallback& on_stage) {
  ReconstructRun run = run_reconstruction(std::move(scan), options, on_stage);
  if (run.failure) return run.failure->error;
  return std::move(run.result);
}

}  // namespace bodyskin
