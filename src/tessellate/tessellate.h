// Tessellate a PatchSurface into one welded triangle mesh: every patch sampled on a
// regular (n_u + 1) x (n_v + 1) grid, the points on a shared side computed once and used
// by both patches, a degenerate side collapsed to one vertex, so that a watertight patch
// surface gives a closed mesh. tessellate_uniform gives every patch n_u = n_v = n;
// tessellate_adaptive picks the counts for a chordal tolerance (below).
//
// Welding:
//  - patch corners by the exact bit pattern of the corner control point (shared
//    corners have identical control points, however many patches meet there: 3, 5 ...
//    at extraordinary vertices). Two corners that coincide exactly are one vertex even
//    if the patches are not linked (a surface touching itself would be pinched there).
//  - the inner points of a shared side (check_link == kShared) are evaluated once,
//    on the owner (the lower (patch, side) of the two), and indexed by both patches.
//    Sides whose link is missing, asymmetric or mismatched get their own points, so a
//    broken surface gives an open mesh rather than a silently stitched one.
//  - a degenerate side (side_is_degenerate) is one vertex: its two corners are merged.
//    Triangles with a repeated vertex are dropped.
//  - a shared side is welded only when both patches give it the same number of segments
//    (always so from the two functions below).
// Triangles are counter-clockwise in (u, v), hence face along Su x Sv (outwards).
// Normals: per vertex, the normalised mean of the exact unit normals of every patch
// grid point that maps to the vertex (one patch inside a patch; at a cusp or crease the
// mean of both sides). Where Su x Sv vanishes (a collapsed corner or row) the patch
// contributes its normal a little inside (kNormalSteps towards the patch centre), the
// limit normal. A vertex with no defined normal at all (a wholly degenerate patch) gets
// the mean of its triangles' normals, or +Z if that is zero too.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/patch_surface.h"
#include "core/tri_mesh.h"

namespace bodyskin {

struct Tessellation {
  TriMesh mesh;                                // mm, outward-facing triangles
  std::vector<Eigen::Vector3d> normals;        // per vertex, from the exact surface (unit)
  std::vector<int> triangle_patch;             // per triangle, the patch it samples
  std::vector<std::array<int, 2>> patch_grid;  // per patch, segments {n_u, n_v}
  // Per triangle, where it lies in its patch's grid: 2 * (b * n_u + a) + half for the cell
  // [a, a + 1] x [b, b + 1] (grid units), half 0 the triangle (a, b) (a+1, b) (a+1, b+1),
  // half 1 the triangle (a, b) (a+1, b+1) (a, b+1), vertices in that order.
  std::vector<std::uint32_t> triangle_cell;
};

// The (u, v) of the three vertices of triangle `t`, in the order of mesh.triangles[t].
std::array<Eigen::Vector2d, 3> triangle_uv(const Tessellation& tess, std::size_t t);

// n >= 1 segments per patch side (values below 1 are taken as 1).
Tessellation tessellate_uniform(const PatchSurface& surface, int n);

// Every side gets as few segments as the chordal tolerance allows, under a bound proved
// from the control net: no point of the exact surface is farther than
// `chordal_tolerance_mm` from the triangle its (u, v) falls in (the piecewise linear
// interpolant at the same parameters, so the distance to the mesh is smaller still).
//
// Bound. On a triangle of a grid cell of h_u x h_v (parameter units) the linear
// interpolant of S differs from S by at most (1/8) (h_u^2 M_uu + 2 h_u h_v M_uv + h_v^2 M_vv)
// (Taylor remainder at each vertex, weighted by the barycentric coordinates; the weighted
// variance of u over a triangle spanning h_u is at most h_u^2 / 4). For a bicubic Bezier
// patch |S_uu| <= 6 D_uu, |S_vv| <= 6 D_vv, |S_uv| <= 9 D_uv, D the largest second
// differences of the control net along u, along v and across (Piegl & Tiller, 2.5). With
// 2 h_u h_v <= h_u^2 + h_v^2 each direction takes half the tolerance:
//   n_u >= sqrt((3/2 D_uu + 9/4 D_uv) / tol),   n_v >= sqrt((3/2 D_vv + 9/4 D_uv) / tol).
// Conformity. Sides 0 and 2 of a patch (n_u) and sides 1 and 3 (n_v) are joined into
// classes with every side they are welded to (union-find over the shared links); a class
// takes the largest count any of its patches needs. The bound only falls as counts rise,
// so it still holds, and both patches of a shared side sample it at the same points.
// Counts are capped at kMaxSideSegments (the tolerance is not guaranteed beyond it; a
// 100 mm side then has 0.4 mm chords). Precondition: chordal_tolerance_mm > 0 (others,
// and NaN, give the cap).
inline constexpr int kMaxSideSegments = 256;
Tessellation tessellate_adaptive(const PatchSurface& surface, double chordal_tolerance_mm);

}  // namespace bodyskin
