// Patch stage (paper sections 4-5): one bicubic patch per quad of a closed quad mesh,
// corners on the mesh vertices, the inner control points from the 4 x 4
// neighbourhood, G1 across every shared edge that is not a cusp.
//
// Each patch is the bicubic Hermite patch (Piegl & Tiller, NURBS Book, section 9.3;
// written as 4 x 4 Bezier control points) of its four corners' positions, tangents
// and twists. Every vertex owns its tangent along each of its edges and its twist in
// each of its faces, and the patches meeting there use the same values, so:
//  - adjacent patches share their boundary curves exactly (watertight);
//  - at a regular vertex (4 edges) the tangents of opposite edges are opposite
//    (Catmull-Rom differences, paper "4 x 4 neighbourhood"), which makes the
//    surface C1 across every edge between two such vertices;
//  - a pole (top of the head, arm tips, soles) is the collapsed row of the pole's
//    patches; its radial tangents R(theta) = A cos(theta) + B sin(theta) lie in one
//    tangent plane and its twists are R'(theta) * dtheta, so neighbouring triangular
//    patches are C1 across their shared radial curves and the tangent plane at the
//    pole is span(A, B) (paper appendix, extended to G1);
//  - at an extraordinary vertex V of n edges (the joins at the armpits and the
//    crotch) a single bicubic patch per quad cannot in general meet G1 (Peters; Fan
//    & Peters 2008). Here V's spokes are made straight lines in V's tangent plane:
//    the far ends s_k = V + 2 T_k with T_k = A cos(2 pi k / n) + B sin(2 pi k / n)
//    (the tangents at V, fitted to the data), the tangent at s_k along the spoke is
//    1.5 (s_k - V) and V's twists are zero. Then along spoke k the two patches'
//    cross-boundary derivatives satisfy D_left + D_right = c (1 - t)^2 E(t), with
//    c = 2 cos(2 pi / n) and E the spoke's derivative: exactly G1. The price is that
//    the first ring around V follows the tangent plane, not the data.
//  - a cusp edge (crotch, section 5.2) is shared but not smoothed across: each side
//    of it has its own one-sided tangents.
#pragma once

#include "core/patch_surface.h"
#include "core/quad_mesh.h"
#include "core/result.h"

namespace bodyskin {

struct PatchStats {
  int regular_vertices = 0;
  int extraordinary_vertices = 0;
  int poles = 0;
  int crease_vertices = 0;
  int moved_spoke_ends = 0;      // vertices placed on an extraordinary vertex's tangent plane
  double max_spoke_move_mm = 0;  // how far the largest of those moved
};

struct PatchResult {
  PatchSurface surface;
  PatchStats stats;
  std::vector<Eigen::Vector3d> vertices;  // the mesh vertices after spoke placement
};

// Precondition: `mesh` is closed and manifold (every non-degenerate edge in exactly
// two quads), consistently oriented, extraordinary vertices and poles at least three
// edges apart. Violations are reported as kInternal errors naming the vertex.
Result<PatchResult> build_patches(const QuadMesh& mesh);

}  // namespace bodyskin
