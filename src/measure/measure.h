// Measure (DESIGN.md, "measure"): area, volume, per-segment area and volume, G1 and
// watertightness figures of a PatchSurface, by Gauss-Legendre quadrature over every patch
// (the volume by the divergence theorem: it needs a closed, outward-oriented surface).
// Quadrature order, accuracy, the join cones and the pole figure: see the head of measure.cpp.
#pragma once

#include <array>
#include <vector>

#include "core/patch_surface.h"

namespace bodyskin {

struct MeasureOptions {
  int gauss_points = 8;  // per direction and patch, clamped to 1..32 (volume exact from 4)
  int g1_samples = 17;   // samples per shared edge for the G1 figure: t = k / (m - 1),
                         // both ends included; 1 (or less): the midpoint only
};

struct SurfaceMeasures {
  double area_mm2 = 0;
  double volume_mm3 = 0;
  std::array<double, kSegmentCount> segment_area_mm2{};  // indexed by index_of(Segment)
  std::vector<double> patch_area_mm2;                    // per patch, in patch order
  // Volume of each segment region closed across its joins by cones to the middle of each
  // join loop; they add up to volume_mm3 (rounding aside). 0 unless watertight.
  std::array<double, kSegmentCount> segment_volume_mm3{};
  double g1_max_deg = 0;     // largest angle between the two sides' normals, non-cusp edges
                             // whose control points match; where a normal is undefined the
                             // sample moves towards the edge's middle (kNormalSteps)
  int shared_edges = 0;      // edges shared by two patches (each counted once)
  int cusp_edges = 0;        // of those, flagged cusp (excluded from g1_max_deg)
  int degenerate_sides = 0;  // collapsed rows
  int open_sides = 0;        // sides with no neighbour that are not degenerate
  int mismatched_edges = 0;  // shared edges whose control points differ
  bool watertight = false;   // open_sides == 0 && mismatched_edges == 0 && adjacency symmetric
  // Links and where the G1 maximum lies:
  int asymmetric_sides = 0;    // sides whose link is invalid (index out of range, itself) or is
                               // not returned by the neighbour with the same side, reversed and
                               // cusp flags. Not counted in shared_edges.
  int g1_skipped_samples = 0;  // G1 samples where a normal stayed undefined (see kNormalSteps)
  int g1_max_patch = -1;       // where g1_max_deg was found: patch and side (-1: none)
  int g1_max_side = -1;
  // Poles: points where collapsed sides meet (grouped by position, kDegenerateSideRelTol).
  // pole_max_deg: the largest angle between the limit normals at a pole (g1_samples along
  // each collapsed side); 0 when the pole has a tangent plane. Cusp flags are not consulted.
  int poles = 0;
  double pole_max_deg = 0;
};

SurfaceMeasures measure_surface(const PatchSurface& surface, const MeasureOptions& options = {});

// The figures of a part of the surface, `patches` (indices, each counted once) out of
// `whole` = measure_surface(surface): its area and its area per segment, summed from
// whole.patch_area_mm2 in the order given, and patch_area_mm2 of the part's patches in
// that order. An open part encloses nothing: volume_mm3 and segment_volume_mm3 are 0,
// watertight is false; the edge and pole figures stay 0.
SurfaceMeasures measure_selection(const PatchSurface& surface, const SurfaceMeasures& whole,
                                  const std::vector<int>& patches);

// Gauss-Legendre rule on [0, 1]: nodes ascending, weights summing to 1. n in 1..32
// (clamped).
struct GaussRule {
  std::vector<double> nodes;
  std::vector<double> weights;
};
GaussRule gauss_legendre(int n);

}  // namespace bodyskin
