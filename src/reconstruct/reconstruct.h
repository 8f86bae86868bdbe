// The whole pipeline of DESIGN.md from a scan to a measured PatchSurface:
// axes -> clean -> landmarks + segment -> grid + join -> patch -> measure.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "clean/clean.h"
#include "core/axes.h"
#include "core/patch_surface.h"
#include "core/point_cloud.h"
#include "core/result.h"
#include "join/body_mesh.h"
#include "measure/coverage.h"
#include "measure/measure.h"
#include "patch/hermite_patches.h"
#include "segment/segment.h"

namespace bodyskin {

struct ReconstructOptions {
  Units units = Units::kAuto;
  UpAxis up = UpAxis::kAuto;
  CleanOptions clean;
  SegmentOptions segment;
  JoinOptions join;
  MeasureOptions measure;
  CoverageOptions coverage;
};

// The stages, in the order they run.
enum class PipelineStage { kAxes, kClean, kSegment, kGridJoin, kPatch, kMeasure };
// "axes", "clean", "segment", "grid+join", "patch", "measure": the names of timings_ms, of
// the stage callback and of a failed run's report (`error.stage`).
const char* to_string(PipelineStage stage);

struct Reconstruction {
  AxesDecision axes;
  std::size_t input_points = 0;
  CleanResult clean;               // the body points (mm, Z up) and what was removed
  SegmentFigures segment_figures;  // the slices and clusters segment_body went through
  Segmentation segmentation;       // per body point
  BodyMesh body_mesh;              // the joined quad mesh
  PatchResult patches;             // the surface
  SurfaceMeasures measures;
  Coverage coverage;  // of the quad mesh (= patches) by the body points
  std::vector<std::pair<std::string, double>> timings_ms;  // stage -> ms, in order
};

struct StageFailure {
  PipelineStage stage = PipelineStage::kAxes;
  Error error;  // its message starts as the stage's own do ("clean: ", "segment: ", ...)
};

// A reconstruction as far as it went. When a stage fails, `result` holds every stage before
// it, complete, and what the failed one measured before it stopped: clean its counts and
// the points it kept (`clean`, fewer than kMinBodyPoints), segment its slices and clusters
// (`segment_figures`); `timings_ms` ends with the failed stage. The rest is left empty.
struct ReconstructRun {
  Reconstruction result;
  std::optional<StageFailure> failure;  // none: every stage succeeded

  bool ok() const { return !failure; }
  // Whether `stage` ran (to its end, or to its failure).
  bool ran(PipelineStage stage) const { return !failure || stage <= failure->stage; }
  // Whether `stage` ran to its end.
  bool completed(PipelineStage stage) const { return !failure || stage < failure->stage; }
};

// Called when each stage starts ("clean", "segment", ...) and ends.
using StageCallback = std::function<void(const std::string& stage, bool done, double ms)>;

// `scan` as read (input units and axes). The stages in order, up to the first that fails.
ReconstructRun run_reconstruction(PointCloud scan, const ReconstructOptions& options,
                                  const StageCallback& on_stage = {});

// run_reconstruction for callers that need the surface or the error only.
Result<Reconstruction> reconstruct(PointCloud scan, const ReconstructOptions& options,
                                   const StageCallback& on_stage = {});

}  // namespace bodyskin
