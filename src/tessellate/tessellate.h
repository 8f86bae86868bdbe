// Tessellate a PatchSurface into one welded triangle mesh (mm): a regular grid per patch,
// each side's points computed once and shared by both its patches, strips zipping grid and
// side where their counts differ. A watertight surface gives a closed mesh; broken links
// give an open one, never a silently stitched one. Triangles face outwards (Su x Sv);
// normals come from the exact surface. Welding, strips, thinned lines, normals and the
// adaptive counts: see the head of tessellate.cpp.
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
                                                  // fewer: tessellate.cpp, "Thinned lines")
  std::vector<std::array<int, 4>> side_segments;  // per patch, segments on sides 0..3
  // Per triangle (empty when tessellate_adaptive was asked for no uvs), the (u, v) in its
  // patch of its three vertices, in the order of mesh.triangles (grid points (a / n_u, b / n_v),
  // side points as in side_uv; a collapsed side's vertex: that of the point the triangle uses).
  std::vector<std::array<Eigen::Vector2d, 3>> triangle_uvs;
};

// The (u, v) of the three vertices of triangle `t`, in the order of mesh.triangles[t].
std::array<Eigen::Vector2d, 3> triangle_uv(const Tessellation& tess, std::size_t t);

// n >= 1 segments per patch side (values below 1 are taken as 1).
Tessellation tessellate_uniform(const PatchSurface& surface, int n);

// As few segments as `chordal_tolerance_mm` allows: no point of the exact surface farther
// than that from the triangle its (u, v) falls in. Counts are capped at kMaxSideSegments
// (the tolerance is not guaranteed beyond it). Precondition: chordal_tolerance_mm > 0
// (others, and NaN, give the cap). `uvs`: fill triangle_uvs (48 bytes a triangle; the
// exporters pass false). Bound, sampling, poles, side counts: see the head of tessellate.cpp.
inline constexpr int kMaxSideSegments = 256;
Tessellation tessellate_adaptive(const PatchSurface& surface, double chordal_tolerance_mm,
                                 bool uvs = true);

// The most triangles an adaptive tessellation may have (the sample body at the default
// 0.1 mm has 0.76 M). Why 10 M: see the head of tessellate.cpp, "Triangle budget".
inline constexpr std::size_t kMaxTessellationTriangles = 10'000'000;

// estimate_adaptive_triangles: the triangle count of tessellate_adaptive(surface, tol),
// estimated (on the high side, ~8 % on the sample body) from kBudgetSamplePatches patches.
// check_triangle_budget: kUsage error, before any tessellating, when that estimate exceeds
// `max_triangles`; the message gives the estimate, the limit and the smallest tolerance
// that fits. Method and figures: see the head of tessellate.cpp, "Triangle budget".
inline constexpr int kBudgetSamplePatches = 512;
std::size_t estimate_adaptive_triangles(const PatchSurface& surface, double chordal_tolerance_mm);
Status check_triangle_budget(const PatchSurface& surface, double chordal_tolerance_mm,
                             std::size_t max_triangles = kMaxTessellationTriangles);

// The triangles of the patches in `patches` (indices into the surface, any order) and
// only the vertices they use, in their original order: a part of the body, welded along
// the shared sides as in the whole. patch_grid and side_segments stay per patch of the
// surface; triangle_uvs are kept if there are any. Indices outside 0..patch_grid.size()-1
// are ignored.
Tessellation keep_patches(const Tessellation& tess, const std::vector<int>& patches);

}  // namespace bodyskin
