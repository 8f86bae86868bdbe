// Self-intersections of a closed triangle mesh (issue 14 point 5): the pairs of triangles
// that cross, by CGAL's Polygon_mesh_processing::self_intersections (two triangles
// intersect when they meet other than in an edge or a vertex they share). CGAL (Debian's
// libcgal-dev, header-only, with GMP) is a dependency of the measuring tools only; this is
// its one translation unit.
#pragma once

#include <utility>
#include <vector>

#include "core/tri_mesh.h"

namespace bodyskin {

// The crossing pairs, as triangle indices (first < second). Triangles CGAL's mesh refused
// (a non-manifold edge or vertex) are counted in `refused`, and not tested.
struct SelfIntersections {
  std::vector<std::pair<int, int>> pairs;
  int refused = 0;
};
SelfIntersections self_intersections(const TriMesh& mesh);

}  // namespace bodyskin
