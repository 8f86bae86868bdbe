// PatchSurface: the reconstructed body as bicubic patches (paper section 4).
//
// Each patch is a non-rational bicubic B-spline patch with knots {0,0,0,0,1,1,1,1} in
// both directions, i.e. a bicubic Bezier patch: 4 x 4 control points, positions in mm.
//
//   S(u, v) = sum_{i,j} B_i(v) B_j(u) cp[i][j],   B = cubic Bernstein, u, v in [0, 1]
//
// cp[i][j]: row i runs along v, column j along u. Su x Sv points out of the body.
// Sides, each walked in increasing parameter:
//   side 0: v = 0 (row 0, u: 0 -> 1)      side 2: v = 1 (row 3, u: 0 -> 1)
//   side 3: u = 0 (column 0, v: 0 -> 1)   side 1: u = 1 (column 3, v: 0 -> 1)
// A side may be degenerate (its four control points one point: the collapsed row of
// the paper's triangular patches, appendix). Every other side is shared with exactly
// one side of another patch; the two share their four boundary control points
// exactly (same points, in the same or the reverse order), which makes the surface
// watertight by construction.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

#include "core/segments.h"

namespace bodyskin {

using ControlNet = std::array<std::array<Eigen::Vector3d, 4>, 4>;  // cp[i][j], mm

struct Patch {
  ControlNet cp;
  Segment segment = Segment::kTorso;
};

struct PatchSide {
  int patch = -1;         // neighbour patch, -1 for none (degenerate side, or open)
  std::int8_t side = -1;  // the neighbour's side index 0..3
  bool reversed = false;  // true when the neighbour walks the shared curve the other way
  bool cusp = false;      // a modelled tangent discontinuity (paper section 5.2, crotch)
};

struct PatchSurface {
  std::vector<Patch> patches;
  std::vector<std::array<PatchSide, 4>> adjacency;  // per patch, per side
};

// The four control points of side `side` of `p`, in the side's walking order.
std::array<Eigen::Vector3d, 4> side_points(const Patch& p, int side);

// The cubic Bernstein polynomials b[0..3] at t and their derivatives d[0..3].
void bernstein(double t, double b[4], double d[4]);

// Bernstein evaluation. (u, v) in [0, 1]^2.
Eigen::Vector3d patch_point(const ControlNet& cp, double u, double v);
// Point and first partial derivatives (mm per parameter unit).
void patch_derivatives(const ControlNet& cp, double u, double v, Eigen::Vector3d* s,
                       Eigen::Vector3d* su, Eigen::Vector3d* sv);

// The (u, v) of parameter t along side `side` (as walked, t in [0, 1]).
Eigen::Vector2d side_uv(int side, double t);

// ---- Topology and evaluation tolerances, shared by measure, tessellate and the B-rep ----

// A side is degenerate (a collapsed row) when each of its control points lies within
// kDegenerateSideRelTol * control_net_diagonal of its first one. Collapsed rows are
// meant to be one point assigned four times (exactly equal); the slack only absorbs
// rounding when a pole is computed by different expressions (~1e-16 relative), while
// staying far below any real side (1e-9 of a ~100 mm patch is 1e-7 mm).
inline constexpr double kDegenerateSideRelTol = 1e-9;

// The normal Su x Sv / |Su x Sv| is taken as undefined where |Su x Sv| is below
// kUndefinedNormalRelTol * diagonal^2 (a regular patch has |Su x Sv| of the order of
// diagonal^2): at a collapsed corner or row it is 0 up to rounding noise, and a
// direction computed from noise would be meaningless.
inline constexpr double kUndefinedNormalRelTol = 1e-7;

// Where a normal is undefined, evaluation moves this far (parameter units), tried in
// order, towards the middle of the edge (G1 samples: the two patches are still compared
// at the same surface point) or of the patch (tessellation normals: the limit normal).
inline constexpr std::array<double, 4> kNormalSteps = {1e-5, 1e-4, 1e-3, 1e-2};

// Bounding-box diagonal of a control net (mm).
double control_net_diagonal(const ControlNet& cp);

bool side_is_degenerate(const Patch& p, int side);

// The state of the link from (patch, side) to its neighbour.
enum class LinkState {
  kNone,        // no neighbour (patch == -1)
  kAsymmetric,  // invalid, or the neighbour does not link back identically
  kMismatched,  // symmetric, but the four control points differ (given `reversed`)
  kShared,      // symmetric and the control points are exactly equal
};
LinkState check_link(const PatchSurface& surface, int patch, int side);

}  // namespace bodyskin
