// The whole pipeline of DESIGN.md from a scan to a measured PatchSurface:
// axes -> clean -> landmarks + segment -> grid + join -> patch -> measure.
#pragma once

#include <functional>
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

struct Reconstruction {
  AxesDecision axes;
  std::size_t input_points = 0;
  CleanResult clean;          // the body points (mm, Z up) and what was removed
  Segmentation segmentation;  // per body point
  BodyMesh body_mesh;         // the joined quad mesh
  PatchResult patches;        // the surface
  SurfaceMeasures measures;
  Coverage coverage;  // of the quad mesh (= patches) by the body points
  std::vector<std::pair<std::string, double>> timings_ms;  // stage -> ms, in order
};

// Called when each stage starts ("clean", "segment", ...) and ends.
using StageCallback = std::function<void(const std::string& stage, bool done, double ms)>;

// `scan` as read (input units and axes). Errors name the stage that failed.
Result<Reconstruction> reconstruct(PointCloud scan, const ReconstructOptions& options,
                                   const StageCallback& on_stage = {});

}  // namespace bodyskin
