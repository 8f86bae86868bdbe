#include "reconstruct/reconstruct.h"

#include <algorithm>
#include <chrono>
#include <string>

#include "core/tri_mesh.h"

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
  void begin(const char* stage) {
    stage_ = stage;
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

}  // namespace

double mesh_sample_spacing(const ReconstructOptions& o) {
  if (o.sample.spacing_mm > 0) return o.sample.spacing_mm;
  return std::min(kSpacingPerSlice * o.join.field.slice_mm,
                  kSpacingPerPatch * o.join.patch_size_mm);
}

Result<Reconstruction> reconstruct(PointCloud scan, const ReconstructOptions& o,
                                   const StageCallback& on_stage) {
  Reconstruction r;
  StageTimer timer(r, on_stage);
  r.input_points = scan.size();
  if (scan.empty()) return reconstruct_error("clean: the scan has no points");

  timer.begin("axes");
  auto axes = normalize_axes(scan.positions, o.units, o.up);
  timer.end();
  if (!axes.ok()) return axes.error();
  r.axes = *axes;

  if (scan.has_faces() && o.sample.use_faces) {
    timer.begin("sample");
    auto sampled = sample_mesh(scan, o, r.mesh_input);
    timer.end();
    if (!sampled.ok()) return sampled.error();
  }
  scan.triangles.clear();  // faces unused (use_faces false) are not the clean stage's

  timer.begin("clean");
  CleanOptions clean = o.clean;
  if (r.mesh_input.clean_skipped) clean.spatial = clean.proximity = false;
  auto cleaned = clean_scan(scan, clean);
  timer.end();
  if (!cleaned.ok()) return cleaned.error();
  r.clean = std::move(*cleaned);

  timer.begin("segment");
  auto seg = segment_body(r.clean.body, o.segment);
  timer.end();
  if (!seg.ok()) return seg.error();
  r.segmentation = std::move(*seg);

  timer.begin("grid+join");
  auto mesh = build_body_mesh(r.clean.body, r.segmentation, o.join);
  timer.end();
  if (!mesh.ok()) return mesh.error();
  r.body_mesh = std::move(*mesh);

  timer.begin("patch");
  auto patches = build_patches(r.body_mesh.mesh);
  timer.end();
  if (!patches.ok()) return patches.error();
  r.patches = std::move(*patches);

  timer.begin("measure");
  r.measures = measure_surface(r.patches.surface, o.measure);
  timer.end();
  return r;
}

}  // namespace bodyskin
