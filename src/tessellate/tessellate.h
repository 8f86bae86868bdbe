// Tessellate a PatchSurface into one welded triangle mesh: every patch sampled on a
// (n+1) x (n+1) grid, the points on a shared side computed once and used by both
// patches, a degenerate side collapsed to one vertex, so that a watertight patch
// surface gives a closed mesh.
//
// Welding:
//  - patch corners by the exact bit pattern of the corner control point (shared
//    corners have identical control points, however many patches meet there: 3, 5 ...
//    at extraordinary vertices). Two corners that coincide exactly are one vertex even
//    if the patches are not linked (a surface touching itself would be pinched there).
//  - the n - 1 inner points of a shared side (check_link == kShared) are evaluated once,
//    on the owner (the lower (patch, side) of the two), and indexed by both patches.
//    Sides whose link is missing, asymmetric or mismatched get their own points, so a
//    broken surface gives an open mesh rather than a silently stitched one.
//  - a degenerate side (side_is_degenerate) is one vertex: its two corners are merged.
//    Triangles with a repeated vertex are dropped.
// Triangles are counter-clockwise in (u, v), hence face along Su x Sv (outwards).
// Normals: per vertex, the normalised mean of the exact unit normals of every patch
// grid point that maps to the vertex (one patch inside a patch; at a cusp or crease the
// mean of both sides). Where Su x Sv vanishes (a collapsed corner or row) the patch
// contributes its normal a little inside (kNormalSteps towards the patch centre), the
// limit normal. A vertex with no defined normal at all (a wholly degenerate patch) gets
// the mean of its triangles' normals, or +Z if that is zero too.
#pragma once

#include <vector>

#include "core/patch_surface.h"
#include "core/tri_mesh.h"

namespace bodyskin {

struct Tessellation {
  TriMesh mesh;                          // mm, outward-facing triangles
  std::vector<Eigen::Vector3d> normals;  // per vertex, from the exact surface (unit)
  std::vector<int> triangle_patch;       // per triangle, the patch it samples
};

// n >= 1 segments per patch side (values below 1 are taken as 1).
Tessellation tessellate_uniform(const PatchSurface& surface, int n);

}  // namespace bodyskin
