#include "reconstruct/reconstruct.h"

#include <chrono>

namespace bodyskin {

namespace {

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
  if (!axes.ok()) return axes.error();
  r.axes = *axes;
  return ok_status();
}

Status clean_step(const PointCloud& scan, const ReconstructOptions& o, Reconstruction& r) {
  auto cleaned = clean_points(scan, o.clean);
  if (!cleaned.ok()) return cleaned.error();
  r.clean = std::move(*cleaned);  // kept when too few are left: what a failed run shows
  return check_body_points(r.clean.report);
}

Status segment_step(const ReconstructOptions& o, Reconstruction& r) {
  auto seg = segment_body(r.clean.body, o.segment, &r.segment_figures);
  if (!seg.ok()) return seg.error();
  r.segmentation = std::move(*seg);
  return ok_status();
}

Status grid_join_step(const ReconstructOptions& o, Reconstruction& r) {
  auto mesh = build_body_mesh(r.clean.body, r.segmentation, o.join);
  if (!mesh.ok()) return mesh.error();
  r.body_mesh = std::move(*mesh);
  return ok_status();
}

Status patch_step(Reconstruction& r) {
  auto patches = build_patches(r.body_mesh.mesh);
  if (!patches.ok()) return patches.error();
  r.patches = std::move(*patches);
  return ok_status();
}

Status measure_step(const ReconstructOptions& o, Reconstruction& r) {
  r.measures = measure_surface(r.patches.surface, o.measure);
  r.coverage = measure_coverage(r.body_mesh.mesh, r.clean.body.positions, o.coverage);
  return ok_status();
}

}  // namespace

const char* to_string(PipelineStage stage) {
  switch (stage) {
    case PipelineStage::kAxes:
      return "axes";
    case PipelineStage::kClean:
      return "clean";
    case PipelineStage::kSegment:
      return "segment";
    case PipelineStage::kGridJoin:
      return "grid+join";
    case PipelineStage::kPatch:
      return "patch";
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
  const std::pair<PipelineStage, std::function<Status()>> steps[] = {
      {PipelineStage::kAxes, [&] { return decide_axes_step(scan, o, r); }},
      {PipelineStage::kClean, [&] { return clean_step(scan, o, r); }},
      {PipelineStage::kSegment, [&] { return segment_step(o, r); }},
      {PipelineStage::kGridJoin, [&] { return grid_join_step(o, r); }},
      {PipelineStage::kPatch, [&] { return patch_step(r); }},
      {PipelineStage::kMeasure, [&] { return measure_step(o, r); }},
  };
  StageTimer timer(r, on_stage);
  for (const auto& [stage, step] : steps) {
    timer.begin(stage);
    Status s = step();
    timer.end();
    if (!s.ok()) {
      run.failure = StageFailure{stage, s.error()};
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
