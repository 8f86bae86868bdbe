// Crossings (issue 14 point 5): where the surface passes through itself. A STEP solid whose
// faces cross is not a valid solid for a CAD kernel (booleans, offsets and shells fail on
// it), however watertight its faces' sides are.
//
// self_intersections: the pairs of triangles of a closed triangle mesh that cross, by
// CGAL's Polygon_mesh_processing::self_intersections (two triangles intersect when they
// meet other than in an edge or a vertex they share). CGAL (Debian's libcgal-dev,
// header-only, with GMP) is included nowhere else than in its one translation unit,
// cgal_self_intersections.cpp.
//
// surface_crossings: those of the surface's uniform tessellation (n x n a patch,
// tessellate_uniform), by patch: the patches with a crossing triangle and where they are.
// A fold narrower than a tessellation cell is not seen; at 8 x 8 (a cell ~3 mm on a 25 mm
// patch) the folds of the joins are (tools/evaluate_bodies).
#pragma once

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "core/patch_surface.h"
#include "core/tri_mesh.h"

namespace bodyskin {

// The crossing pairs, as triangle indices (first < second). Triangles CGAL's mesh refused
// (a non-manifold edge or vertex) are counted in `refused`, and not tested.
struct SelfIntersections {
  std::vector<std::pair<int, int>> pairs;
  int refused = 0;
};
SelfIntersections self_intersections(const TriMesh& mesh);

// Two patches whose triangles cross (a == b: a patch folded onto itself).
struct PatchPair {
  int a = 0, b = 0;        // a <= b
  int triangle_pairs = 0;  // how many of their triangles' pairs cross
  auto operator<=>(const PatchPair&) const = default;
};

struct SurfaceCrossings {
  int segments_per_side = 0;             // the tessellation tested
  int triangle_pairs = 0;                // crossing pairs of its triangles
  int refused = 0;                       // triangles not tested (non-manifold)
  std::vector<PatchPair> pairs;          // by patch, ascending
  std::vector<int> patches;              // the patches with a crossing triangle, ascending
  std::vector<Eigen::Vector3d> middles;  // each one's middle, S(1/2, 1/2), mm
};
// triangle_pairs, patches and middles from `c.pairs` (sorted on the way).
void summarize_pairs(SurfaceCrossings& c, const PatchSurface& surface);
// 4 x 4: the folds of the joins are a few patches wide and most show at 4 as at 8 (the four
// bodies of tests/data/bodies x seeds 1-3, turned 0 and 35 degrees: 3-64 patches at 4 where
// 8 finds 7-67, all but 0-2 of them among 8's), at a third of the time (0.3 s for a body of
// 5,000 patches, the reconstruction's largest share; tools/evaluate_bodies prints both).
SurfaceCrossings surface_crossings(const PatchSurface& surface, int segments_per_side = 4);
// Those among `patches` only (indices into `surface`, any order): the sub-surface they
// form, its sides to the patches left out open. Crossings with a patch left out are not seen.
SurfaceCrossings surface_crossings(const PatchSurface& surface, const std::vector<int>& patches,
                                   int segments_per_side = 4);

// One sentence when the surface crosses itself (none otherwise), naming how many patches
// and the first one's segment and place.
std::vector<std::string> crossing_warnings(const SurfaceCrossings& c, const PatchSurface& surface);

}  // namespace bodyskin
