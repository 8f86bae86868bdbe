// Tessellate a PatchSurface into one welded triangle mesh. Each patch gets a regular grid
// of {n_u, n_v} segments ("interior counts") and each side its own count; where a side's
// count differs from the grid's, the grid's outer row or column next to it is zipped to
// the side's polyline by a strip (below). The points on a shared side are computed once
// and used by both patches, a degenerate side is one vertex, so that a watertight patch
// surface gives a closed mesh. tessellate_uniform gives every patch and side n segments
// (no strips); tessellate_adaptive picks the counts for a chordal tolerance.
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
//  - a degenerate side (side_is_degenerate) is one vertex: its two corners are merged,
//    and the grid row on it is that vertex n times, so the row of cells next to it
//    becomes a fan. Triangles with a repeated vertex are dropped.
//  - a shared side is welded only when both patches give it the same number of segments
//    (always so from the two functions below).
// Strips. A side with m segments, whose grid has n along it: the side's polyline
// (parameters k / m) and the grid's first line inside (parameters c / n, the columns or
// rows the grid keeps) are zipped by always advancing the chain whose next point has the
// smaller parameter (ties: the side). A strip triangle thus spans at most one grid cell
// along the side (m >= n) and exactly one across it; the corners of adjacent strips meet
// on the cell diagonal from the patch corner.
// Thinned lines (tessellate_adaptive only). Next to a collapsed side the grid lines along
// it are short (the first one a fraction of a millimetre on the body), and n + 1 points on
// each would be hundredths of a millimetre apart: slivers, and vertices that a 14-bit
// Draco quantization (0.11 mm on a body) merges. So each inner grid line along a collapsed
// side keeps its own number of segments, a subset of the grid's points on it (evenly spread
// grid steps, its first and last always, so the side strips and the sides still meet it),
// and two consecutive lines are zipped as a side to its grid line is (ties: the line
// farther from the side, which gives a cell's two triangles where both keep a step). A
// pair of lines keeping every point is grid cells as elsewhere; the pole and a thinned
// first line are a fan, the pole taken at the middle grid step of each segment.
// Triangles are counter-clockwise in (u, v), hence face along Su x Sv (outwards).
// Normals: per vertex, the normalised mean of the exact unit normals of every patch
// point (grid or side polyline) that maps to the vertex (one patch inside a patch; at a
// cusp or crease the mean of both sides). Where Su x Sv vanishes (a collapsed corner or
// row) the patch contributes its normal a little inside (kNormalSteps towards the patch
// centre), the limit normal. A vertex with no defined normal at all (a wholly degenerate
// patch) gets the mean of its triangles' normals, or +Z if that is zero too.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/patch_surface.h"
#include "core/result.h"
#include "core/tri_mesh.h"

namespace bodyskin {

struct Tessellation {
  TriMesh mesh;                                   // mm, outward-facing triangles
  std::vector<Eigen::Vector3d> normals;           // per vertex, from the exact surface (unit)
  std::vector<int> triangle_patch;                // per triangle, the patch it samples
  std::vector<std::array<int, 2>> patch_grid;     // per patch, interior segments {n_u, n_v}
                                                  // (lines along a collapsed side may keep
                                                  // fewer: "Thinned lines")
  std::vector<std::array<int, 4>> side_segments;  // per patch, segments on sides 0..3
  // Per triangle (empty when tessellate_adaptive was asked for no uvs), the (u, v) in its
  // patch of its three vertices, in the order of mesh.triangles (grid points (a / n_u, b / n_v),
  // side points as in side_uv). A collapsed side's vertex has the (u, v) of the grid or side point
  // the triangle uses it as.
  std::vector<std::array<Eigen::Vector2d, 3>> triangle_uvs;
};

// The (u, v) of the three vertices of triangle `t`, in the order of mesh.triangles[t].
std::array<Eigen::Vector2d, 3> triangle_uv(const Tessellation& tess, std::size_t t);

// n >= 1 segments per patch side (values below 1 are taken as 1).
Tessellation tessellate_uniform(const PatchSurface& surface, int n);

// As few segments as the chordal tolerance allows: no point of the exact surface is to be
// farther than `chordal_tolerance_mm` from the triangle its (u, v) falls in (on the grid
// and the strips, from the linear interpolant at the same parameters; between thinned
// lines, from the triangle itself; the distance to the mesh is smaller still).
//
// Bound (proved, an upper limit on the counts). On a triangle spanning h_u x h_v in
// (u, v) the linear interpolant of S differs from S by at most
// (1/8) (h_u^2 M_uu + 2 h_u h_v M_uv + h_v^2 M_vv) (Taylor remainder at each vertex,
// weighted by the barycentric coordinates; the weighted variance of u over a triangle
// spanning h_u is at most h_u^2 / 4). For a bicubic Bezier patch |S_uu| <= 6 D_uu,
// |S_vv| <= 6 D_vv, |S_uv| <= 9 D_uv, D the largest second differences of the control net
// along u, along v and across (Piegl & Tiller, 2.5). With 2 h_u h_v <= h_u^2 + h_v^2 each
// direction takes half the tolerance:
//   n_u >= sqrt((3/2 D_uu + 9/4 D_uv) / tol),   n_v >= sqrt((3/2 D_vv + 9/4 D_uv) / tol).
// Sampling (the counts used). The bound is loose (convex-hull maxima, the two directions
// added), so each patch's {n_u, n_v} is the smallest pair (grown from {1, 1}, then trimmed)
// whose grid passes a sampled test: at the midpoint of every u edge, v edge and both cell
// diagonals, the surface is within tol / kSampleSafety (5/3) of the chord, or the bound
// when that is reached first. Why 5/3: to second order S - L on a triangle is
// sum_{i<j} c_ij l_i l_j (l barycentric), c_ij four times the deviation at the midpoint of
// edge ij, and sum l_i l_j <= 1/3: the triangle's worst point is at most 4/3 of its worst
// edge midpoint. A strip triangle's edges are not grid edges but span at most h_u x h_v;
// the midpoint deviation along such an edge is a quadratic in its slope, known at the
// slopes -1, 0, +1 (the two diagonals and the cross edge), and three-point interpolation
// on [-1, 1] amplifies by at most 5/4. 4/3 x 5/4 = 5/3; what is left (third-order terms,
// the variation of the second derivatives within a cell) is checked by the tests' denser
// sampling.
// Poles. Next to a collapsed side |S - L| is mostly parameter distortion within the surface
// (the row's points crowd together), which moves no surface point off the mesh, so the
// counts of thinned lines (see the top) come from the distance to the triangles itself,
// within tol / kPoleSafety (1.25: the triangle itself is sampled, tessellate.cpp). Each
// inner grid line along a collapsed side starts from its own need (its chords within that
// of the line's curve at 1/4, 1/2, 3/4 of each chord); counts are made never to fall
// towards the pole (the running maximum outwards); then every triangle of every zipped or
// fanned pair of lines is sampled at the barycentric points (i, j, k) / 6 against the
// closest point of its mesh triangle, and a failure gives the line holding the triangle's
// base a quarter more segments (the other line when that one keeps all its points), until
// all pass. The outer lines (the pole, a side, a strip's grid line) keep all their points.
// What limits the thinning is mostly the twist term: an edge across two lines spanning
// du deviates by about du dv |S_uv| / 4, a quarter of the arc it spans along the line at
// the first line from the pole, so there the kept edges are a few tenths of a millimetre
// on the body (edges below a Draco step left next to poles are mostly strip edges from a
// side's first point to the first grid line, which the sides fix).
// Sides. A shared side takes the larger of its two patches' counts along it, so it
// depends on those two patches only; other sides take their patch's. A patch with strips
// on two opposite sides gets n >= 2 across them (one grid line left between the strips).
// Counts are capped at kMaxSideSegments (the tolerance is not guaranteed beyond it; a
// 100 mm side then has 0.4 mm chords). Precondition: chordal_tolerance_mm > 0 (others,
// and NaN, give the cap).
// `uvs`: fill triangle_uvs (48 bytes a triangle; the exporters do without: false).
inline constexpr int kMaxSideSegments = 256;
Tessellation tessellate_adaptive(const PatchSurface& surface, double chordal_tolerance_mm,
                                 bool uvs = true);

// The most triangles an adaptive tessellation may have: 10 M, 13 times the 0.76 M of the
// sample body at the default tolerance (0.1 mm). Beyond it a run outgrows the 1 GiB memory
// budget of bench/bench_memory.sh (a welded mesh holds about 40 bytes a triangle, and the
// writers buffer as much again) and writes STL files of more than 500 MB; --tolerance
// 0.001 mm on the sample asked for about 76 M (3.8 GB of STL, 7.4 GB of memory, 293 s).
inline constexpr std::size_t kMaxTessellationTriangles = 10'000'000;

// kUsage error, before any tessellating, when tessellate_adaptive(surface, tol) would make
// more than `max_triangles`; the message gives the estimate, the limit and the smallest
// tolerance that fits. The count is estimated from the sampled counts of an even sample of
// kBudgetSamplePatches patches (all of them on a smaller surface), as 2 n_u n_v per patch
// scaled to the whole, so that a tolerance far too fine fails at once (the sample body at
// 0.001 mm: the command ends 0.5 s later than without outputs, 61 MB peak, instead of
// running 293 s in 7.4 GB). It comes out high, as it counts no thinned lines
// next to the poles: on the sample +8.4 % at 0.1 mm (826,525 for 762,760) and about +8 %
// at 0.001 mm (82.3 M; the STL of 3.8 GB held 76 M); mesh_export_test checks it.
inline constexpr int kBudgetSamplePatches = 512;
std::size_t estimate_adaptive_triangles(const PatchSurface& surface, double chordal_tolerance_mm);
Status check_triangle_budget(const PatchSurface& surface, double chordal_tolerance_mm,
                             std::size_t max_triangles = kMaxTessellationTriangles);

// The triangles of the patches in `patches` (indices into the surface, any order) and
// only the vertices they use, in their original order: a part of the body, welded along
// the shared sides exactly as in the whole. patch_grid and side_segments stay per patch
// of the surface, triangle_uvs are kept if there are any. Indices outside
// 0..patch_grid.size()-1 are ignored.
Tessellation keep_patches(const Tessellation& tess, const std::vector<int>& patches);

}  // namespace bodyskin
