#include "report/report.h"

#include "core/atomic_file.h"
#include "core/json_text.h"
#include "measure/crossings.h"

namespace bodyskin {

namespace {

nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// The report lists at most this many crossing patches (self_intersections.where).
constexpr std::size_t kMaxCrossingsListed = 200;

// The report's `input`: a point cloud, or a mesh whose surface was sampled.
nlohmann::json input_json(const MeshInput& m) {
  if (!m.sampled) return {{"kind", "points"}};
  const bool closed = m.edges.closed();
  return {{"kind", "mesh"},
          {"vertices", m.vertices},
          {"triangles", m.triangles},
          {"closed", closed},
          {"open_edges", m.edges.open},
          {"non_manifold_edges", m.edges.non_manifold},
          {"misoriented_edges", m.edges.misoriented},
          {"degenerate_triangles", m.degenerate},
          {"area_m2", m.area_mm2 / kMm2PerM2},
          {"volume_m3", closed ? nlohmann::json(m.volume_mm3 / kMm3PerM3) : nlohmann::json()},
          {"sampled_points", m.samples},
          {"sample_spacing_mm", m.spacing_mm},
          {"clean_skipped", m.clean_skipped}};
}

// The axes stage: the units and up axis taken, and how.
void put_axes(const Reconstruction& r, nlohmann::json& j) {
  j["units_in"] = to_string(r.axes.units);
  j["up_in"] = to_string(r.axes.up);
  j["units_detected"] = r.axes.units_detected;
  j["up_detected"] = r.axes.up_detected;
  j["up_planes"] = {{"planes", r.axes.planes},
                    {"share", r.axes.plane_share},
                    {"floor_found", r.axes.floor_found},
                    {"floor_tilt_deg", r.axes.floor_tilt_deg},
                    {"sign_from_body", r.axes.sign_from_body}};
}

// The clean stage's counts: what each step removed and what it kept.
void put_clean(const Reconstruction& r, nlohmann::json& j) {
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
}

// What segmentation measured: its slices, clusters and branches.
void put_segmentation(const Reconstruction& r, nlohmann::json& j) {
  const SegmentFigures& f = r.segment_figures;
  j["segmentation"] = {
      {"height_mm", f.height_mm}, {"span_mm", f.span_mm},   {"slices", f.slices},
      {"slice_mm", f.slice_mm},   {"gap_mm", f.gap_mm},     {"clusterings", f.clusterings},
      {"clusters", f.clusters},   {"branches", f.branches}, {"long_branches", f.long_branches}};
}

// The landmarks (mm) and the body's facing.
void put_landmarks(const Reconstruction& r, nlohmann::json& j) {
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
                       {"left", vec(l.left)},
                       {"left_arm_axis", vec(l.left_arm_axis)},
                       {"right_arm_axis", vec(l.right_arm_axis)}};
  j["facing_found"] = l.facing_found;
  j["arms_held_out"] = l.arms_held_out;
}

// Per segment its grid (and, measured, its area and volume); the seams.
void put_grid(const Reconstruction& r, bool measured, nlohmann::json& j) {
  const SurfaceMeasures& m = r.measures;
  nlohmann::json seg = nlohmann::json::object();
  for (Segment s : kAllSegments) {
    const auto& g = r.body_mesh.grid[index_of(s)];
    seg[to_string(s)] = {{"grid_rows", g.rows},
                         {"grid_columns", g.columns},
                         {"data_coverage", g.filled_fraction},
                         {"noise_mm", g.noise_mm},
                         {"smooth_passes", g.smooth_passes}};
    if (measured) {
      seg[to_string(s)]["area_m2"] = m.segment_area_mm2[index_of(s)] / kMm2PerM2;
      seg[to_string(s)]["volume_m3"] = m.segment_volume_mm3[index_of(s)] / kMm3PerM3;
    }
  }
  j["segments"] = seg;
  j["mesh"] = {{"crotch_seam_edges", r.body_mesh.crotch_seam_edges},
               {"armpit_seam_edges", r.body_mesh.armpit_seam_edges}};
}

// How far the fit stage moved the vertices.
void put_fit(const Reconstruction& r, nlohmann::json& j) {
  j["fit"] = {{"vertices", r.fit.vertices},
              {"fitted_vertices", r.fit.fitted},
              {"mean_move_mm", r.fit.mean_move_mm},
              {"max_move_mm", r.fit.max_move_mm}};
  if (!r.fit_skipped.empty()) j["fit"]["skipped"] = r.fit_skipped;
}

// The patch stage: its vertex kinds, the patches and their segments.
void put_patches(const Reconstruction& r, nlohmann::json& j) {
  const PatchStats& ps = r.patches.stats;
  j["mesh"].update({{"extraordinary_vertices", ps.extraordinary_vertices},
                    {"poles", ps.poles},
                    {"crease_vertices", ps.crease_vertices},
                    {"moved_spoke_ends", ps.moved_spoke_ends},
                    {"max_spoke_move_mm", ps.max_spoke_move_mm}});
  j["patch_count"] = r.patches.surface.patches.size();
  // The segment of every patch, in patch order: the face order of the per-patch STEP and
  // IGES files, so that receivers can group the faces by segment.
  nlohmann::json patch_segments = nlohmann::json::array();
  for (const Patch& p : r.patches.surface.patches) patch_segments.push_back(to_string(p.segment));
  j["patch_segments"] = patch_segments;
}

// What the untangle stage did.
void put_untangle(const Reconstruction& r, bool enabled, nlohmann::json& j) {
  const UntangleStats& u = r.untangle;
  j["untangle"] = {{"enabled", enabled},
                   {"rounds", u.rounds},
                   {"patches_before", u.patches_before},
                   {"triangle_pairs_before", u.triangle_pairs_before},
                   {"moved_vertices", u.moved_vertices},
                   {"max_move_mm", u.max_move_mm},
                   {"area_limited", u.area_limited}};
  if (!r.untangle_skipped.empty()) j["untangle"]["skipped"] = r.untangle_skipped;
}

// The surface's figures, where it crosses itself, what the scan covered.
void put_measures(const Reconstruction& r, nlohmann::json& j) {
  const SurfaceMeasures& m = r.measures;
  j["area_m2"] = m.area_mm2 / kMm2PerM2;
  j["volume_m3"] = m.volume_mm3 / kMm3PerM3;
  j["watertight"] = m.watertight;
  j["g1_max_deg"] = m.g1_max_deg;
  j["pole_max_deg"] = m.pole_max_deg;  // largest angle between the limit normals at a pole
  j["shared_edges"] = m.shared_edges;
  j["cusp_edges"] = m.cusp_edges;
  j["degenerate_sides"] = m.degenerate_sides;
  j["open_sides"] = m.open_sides;
  j["mismatched_edges"] = m.mismatched_edges;
  if (r.crossings) {
    const SurfaceCrossings& c = *r.crossings;
    nlohmann::json where = nlohmann::json::array();
    for (std::size_t k = 0; k < c.patches.size() && k < kMaxCrossingsListed; ++k) {
      where.push_back({{"patch", c.patches[k]},
                       {"segment", to_string(r.patches.surface.patches[c.patches[k]].segment)},
                       {"at_mm", vec(c.middles[k])}});
    }
    j["self_intersections"] = {{"segments_per_side", c.segments_per_side},
                               {"triangle_pairs", c.triangle_pairs},
                               {"patches", c.patches.size()},
                               {"refused_triangles", c.refused},
                               {"where", where}};
  }
  // What the scan measured of each segment (measure/coverage.h).
  const Coverage& cv = r.coverage;
  nlohmann::json cseg = nlohmann::json::object();
  for (Segment s : kAllSegments) {
    const SegmentCoverage& c = cv.segments[index_of(s)];
    const MissingRegion& g = c.largest_missing;
    cseg[to_string(s)] = {{"fraction", c.fraction},
                          {"missing_regions", c.missing_regions},
                          {"largest_missing",
                           {{"degrees", g.degrees},
                            {"height_mm", g.height_mm},
                            {"area_mm2", g.area_mm2},
                            {"patches", g.patches}}}};
  }
  j["coverage"] = {{"fraction", cv.fraction},
                   {"segments", cseg},
                   {"patches_without_data", cv.patches_without_data}};
}

}  // namespace

nlohmann::json report_json(const ReportContext& context, const ReconstructRun* run) {
  nlohmann::json j;
  j["scan"] = context.scan;
  j["warnings"] = nlohmann::json::array();  // the plausibility checks' (plausibility.h)
  j["patch_size_mm"] = context.patch_size_mm;
  j["outputs"] = context.outputs;
  if (context.views) j["views"] = *context.views;
  j["timings_ms"] = nlohmann::json::object();
  if (!run) return j;
  using enum PipelineStage;
  const Reconstruction& r = run->result;
  j["input_points"] = r.input_points;
  j["input"] = input_json(r.mesh_input);
  if (run->completed(kAxes)) put_axes(r, j);
  if (run->ran(kClean)) put_clean(r, j);  // a failed clean's counts too: what each step removed
  if (run->ran(kSegment))
    put_segmentation(r, j);  // a failed segmentation's slices and clusters too
  if (run->completed(kSegment)) put_landmarks(r, j);
  if (run->completed(kJoin)) put_grid(r, run->completed(kMeasure), j);
  if (run->completed(kFit)) put_fit(r, j);
  if (run->completed(kPatch)) put_patches(r, j);
  if (run->completed(kUntangle)) put_untangle(r, context.untangle_enabled, j);
  if (run->completed(kMeasure)) put_measures(r, j);
  for (const auto& [stage, ms] : r.timings_ms) j["timings_ms"][stage] = ms;
  return j;
}

void report_selection(const std::vector<int>& patches, const SurfaceMeasures& part,
                      nlohmann::json& report) {
  nlohmann::json seg = nlohmann::json::object();
  for (Segment sg : kAllSegments)
    seg[to_string(sg)] = part.segment_area_mm2[index_of(sg)] / kMm2PerM2;
  report["selection"] = {{"patches", patches},
                         {"patch_count", patches.size()},
                         {"area_m2", part.area_mm2 / kMm2PerM2},
                         {"segment_area_m2", seg}};
}

void report_error(const std::string& stage, const Error& error, nlohmann::json& report) {
  report["error"] = {
      {"stage", stage}, {"message", error.message}, {"exit_code", static_cast<int>(error.code)}};
  report["outputs"] = nlohmann::json::array();  // none was written
  if (report.contains("views")) report["views"] = nlohmann::json::array();
}

Status write_report(const std::string& path, const nlohmann::json& report) {
  auto f = AtomicOutput::create(path);
  BODYSKIN_TRY(f);
  f->write(dump_json(report, 2) + "\n");
  return f->commit();
}

}  // namespace bodyskin
