// Measure (DESIGN.md, "measure"): area, volume, per-segment area, G1 and
// watertightness figures of a PatchSurface.
//
// Area and volume by Gauss-Legendre quadrature over every patch; volume by the
// divergence theorem, V = 1/3 * integral of (S . n) dA, which needs a closed,
// outward-oriented surface.
//
// Quadrature order. For a bicubic patch write S = a0 + a1 u + a2 u^2 + a3 u^3 (a_k
// cubic in v). Su is degree 2 and Sv degree 3 in u, so the volume integrand
// S . (Su x Sv) = det[S, Su, Sv] looks degree 8 in u; but its u^8 coefficient is
// det[a3, 3 a3, a3'] = 0 (a repeated column), so it is degree 7 in u, and likewise in v
// (the u^7 coefficient, det[a2, a3, a3'], is not zero in general). An n-point
// Gauss-Legendre rule is exact for degree 2n - 1: n >= 4 integrates the volume exactly,
// up to rounding (tests/measure: VolumeExactFromFourPoints; 3 points are not). Collapsed
// rows change nothing: the integrand is still that polynomial, merely zero along them.
// The area integrand |Su x Sv| is the square root of a polynomial of degree 10 in each
// variable: not a polynomial (except on flat patches, where it is the Jacobian, degree
// 5, exact from 3 points), so the area converges (exponentially: the integrand is
// analytic where Su x Sv != 0). The default of 8 points gives the volume exactly and the
// area to ~1e-9 relative on a coarse, strongly curved test torus of 48 patches (45 x 60
// degree spans), 2e-13 on a 32-patch sphere (AreaQuadratureConverges). On the sample
// body it is 4.2e-6 low against 32 points (1594308.2 vs 1594314.9 mm2): the error sits on
// the rough patches (poles, pinched or strongly skewed ones at the joins, where |Su x Sv|
// nearly vanishes). That is kept on purpose: OpenCASCADE's BRepGProp, hence FreeCAD's
// Shape.Area, integrate single-span bicubic faces with the same 8-point rule, so the
// report agrees with what CAD receivers compute from the exported faces to ~1e-12, and
// 4e-6 is far below the reconstruction's own error (~1 %). Cost grows as n^2.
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
  // Volume of each segment region closed across its joins: the region's patches plus, over
  // every shared edge whose two patches belong to different segments, the cone from one
  // apex per pair of segments (the mean of the corners of their shared edges: the middle
  // of the join loop) to the edge's curve. Both regions of a join use the same cone with
  // opposite orientation, so the segment volumes add up to volume_mm3 exactly (rounding
  // aside); a flat join loop gives the volume cut off by its plane. 0 unless watertight.
  std::array<double, kSegmentCount> segment_volume_mm3{};
  double g1_max_deg = 0;     // largest angle between the two sides' normals, non-cusp edges
                             // whose control points match (mismatched edges have no common
                             // point). Where a normal is undefined (|Su x Sv| ~ 0 at a
                             // collapsed corner) the sample moves along the edge towards its
                             // middle by kNormalSteps: same surface point on both patches.
  int shared_edges = 0;      // edges shared by two patches (each counted once)
  int cusp_edges = 0;        // of those, flagged cusp (excluded from g1_max_deg)
  int degenerate_sides = 0;  // collapsed rows
  int open_sides = 0;        // sides with no neighbour that are not degenerate
  int mismatched_edges = 0;  // shared edges whose control points differ
  bool watertight = false;   // open_sides == 0 && mismatched_edges == 0 && adjacency symmetric
  // Additions to the original contract:
  int asymmetric_sides = 0;    // sides whose link is invalid (index out of range, itself) or is
                               // not returned by the neighbour with the same side, reversed and
                               // cusp flags. Not counted in shared_edges.
  int g1_skipped_samples = 0;  // G1 samples where a normal stayed undefined (see kNormalSteps)
  int g1_max_patch = -1;       // where g1_max_deg was found: patch and side (-1: none)
  int g1_max_side = -1;
  // Poles: points where collapsed sides meet (grouped by position, kDegenerateSideRelTol).
  // Per-edge G1 cannot see a pole without a tangent plane (a cone tip: neighbours agree
  // along every shared edge), so: the largest angle between the limit normals at the pole
  // over every patch and direction meeting there (g1_samples along each collapsed side).
  // 0 when the pole has a tangent plane. Cusp flags are not consulted.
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
// (clamped), by Newton's iteration on the Legendre polynomial P_n.
struct GaussRule {
  std::vector<double> nodes;
  std::vector<double> weights;
};
GaussRule gauss_legendre(int n);

}  // namespace bodyskin
