#include "reconstruct/reconstruct.h"

#include <chrono>

namespace bodyskin {

namespace {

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

}  // namespace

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

  timer.begin("clean");
  auto cleaned = clean_scan(scan, o.clean);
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
  r.coverage = measure_coverage(r.body_mesh.mesh, r.clean.body.positions, o.coverage);
  timer.end();
  return r;
}

}  // namespace bodyskin
