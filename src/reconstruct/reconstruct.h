// The whole pipeline of DESIGN.md from a scan to a measured PatchSurface: axes -> [sample]
// -> clean -> landmarks + segment -> grid -> join -> fit -> patch -> [untangle] -> measure.
// A mesh (PointCloud::triangles) is sampled by area after the axes, the samples replacing
// its vertices. Why the sampling and the stage switches: see the head of reconstruct.cpp.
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
#include "fit/fit_vertices.h"
#include "grid/body_fields.h"
#include "join/body_mesh.h"
#include "measure/coverage.h"
#include "measure/crossings.h"
#include "measure/measure.h"
#include "patch/hermite_patches.h"
#include "sample/surface_sample.h"
#include "segment/segment.h"
#include "untangle/untangle.h"

namespace bodyskin {

// How a mesh's surface is sampled (sample/surface_sample.h).
struct MeshSampleOptions {
  bool use_faces = true;  // false: a mesh is read as its vertices alone (before issue 13)
  // Mean spacing of the samples, mm; 0: min(kSpacingPerSlice x grid.field.slice_mm,
  // kSpacingPerPatch x join.patch_size_mm), 2.5 mm at the defaults (why: reconstruct.cpp).
  double spacing_mm = 0;
  std::size_t max_points = kMaxSurfaceSamples;
  std::uint64_t seed = 1;
  // A closed mesh (surface_edges) skips the clean stage's filters; an open one, or any
  // with this false, is cleaned like a cloud.
  bool skip_clean_when_closed = true;
};

struct ReconstructOptions {
  Units units = Units::kAuto;
  UpAxis up = UpAxis::kAuto;
  MeshSampleOptions sample;
  CleanOptions clean;
  SegmentOptions segment;
  GridOptions grid;
  JoinOptions join;
  FitOptions fit;
  MeasureOptions measure;
  CoverageOptions coverage;
  // Run the untangle stage (untangle/untangle.h): where the surface crosses itself
  // (measure/crossings.h), found and smoothed. Off: no stage, `crossings` stays empty.
  bool check_crossings = false;
  UntangleOptions untangle;  // untangle.enabled false: the crossings found, not smoothed
};

// What the reconstruction saw of a mesh input (all zero for a point cloud).
struct MeshInput {
  bool sampled = false;      // the scan had faces and its surface was sampled
  std::size_t vertices = 0;  // = input_points
  std::size_t triangles = 0;
  SurfaceEdges edges;
  double area_mm2 = 0;         // of the triangles (mm, after the axes stage)
  double volume_mm3 = 0;       // enclosed; meaningful when edges.closed()
  std::size_t samples = 0;     // points sampled (the clean stage's input)
  double spacing_mm = 0;       // their mean spacing
  std::size_t degenerate = 0;  // triangles of zero area
  bool clean_skipped = false;  // closed: the clean stage kept every sample
};

// The stages, in the order they run.
enum class PipelineStage {
  kAxes,
  kSample,
  kClean,
  kSegment,
  kGrid,
  kJoin,
  kFit,
  kPatch,
  kUntangle,
  kMeasure
};
// "axes", "sample" (a mesh input only), "clean", "segment", "grid", "join", "fit", "patch",
// "untangle" (when check_crossings), "measure": the names of timings_ms, of the stage
// callback and of a failed run's report (`error.stage`).
const char* to_string(PipelineStage stage);

struct Reconstruction {
  AxesDecision axes;
  std::size_t input_points = 0;  // points (a mesh: vertices) as read
  MeshInput mesh_input;
  CleanResult clean;               // the body points (mm, Z up) and what was removed
  SegmentFigures segment_figures;  // the slices and clusters segment_body went through
  Segmentation segmentation;       // per body point
  BodyFields fields;               // the six tubes' deformed cylinders
  BodyMesh body_mesh;              // the joined quad mesh, its vertices fitted to the points
  FitStats fit;                    // how far the fit moved them
  std::string fit_skipped;         // why the fit left the vertices alone ("" when it ran)
  PatchResult patches;             // the surface
  SurfaceMeasures measures;
  Coverage coverage;                          // of the quad mesh (= patches) by the body points
  std::optional<SurfaceCrossings> crossings;  // where the surface crosses itself, if checked
  UntangleStats untangle;                     // what the untangle stage did
  std::string untangle_skipped;               // why it only checked ("" when it could smooth)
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

// The mean spacing a mesh input is sampled at under `options`, mm (MeshSampleOptions).
double mesh_sample_spacing(const ReconstructOptions& options);

// Called when each stage starts ("clean", "segment", ...) and ends.
using StageCallback = std::function<void(const std::string& stage, bool done, double ms)>;

// `scan` as read (input units and axes). The stages in order, up to the first that fails.
ReconstructRun run_reconstruction(PointCloud scan, const ReconstructOptions& options,
                                  const StageCallback& on_stage = {});

// run_reconstruction for callers that need the surface or the error only.
Result<Reconstruction> reconstruct(PointCloud scan, const ReconstructOptions& options,
                                   const StageCallback& on_stage = {});

}  // namespace bodyskin
