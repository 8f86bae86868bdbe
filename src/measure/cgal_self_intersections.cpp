// self_intersections (crossings.h): the one translation unit that includes CGAL. It holds
// only the call into CGAL and the copy of the mesh it needs, so that the sanitizer build can
// compile it without instrumentation (src/measure/CMakeLists.txt): CGAL's box intersection
// and triangle tests instrumented were most of an instrumented reconstruction's time.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <iterator>

#include "measure/crossings.h"

namespace bodyskin {

SelfIntersections self_intersections(const TriMesh& mesh) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Mesh = CGAL::Surface_mesh<K::Point_3>;
  Mesh m;
  std::vector<Mesh::Vertex_index> v;
  v.reserve(mesh.vertices.size());
  for (const auto& p : mesh.vertices) v.push_back(m.add_vertex(K::Point_3(p.x(), p.y(), p.z())));
  SelfIntersections out;
  std::vector<int> triangle_of;  // per CGAL face, the input triangle
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& c = mesh.triangles[t];
    const Mesh::Face_index f = m.add_face(v[c[0]], v[c[1]], v[c[2]]);
    if (f == Mesh::null_face()) {
      ++out.refused;
      continue;
    }
    if (triangle_of.size() <= static_cast<std::size_t>(f)) triangle_of.resize(f + 1, -1);
    triangle_of[f] = static_cast<int>(t);
  }
  std::vector<std::pair<Mesh::Face_index, Mesh::Face_index>> pairs;
  CGAL::Polygon_mesh_processing::self_intersections(m, std::back_inserter(pairs));
  for (const auto& [a, b] : pairs) {
    const int ta = triangle_of[a], tb = triangle_of[b];
    out.pairs.emplace_back(std::min(ta, tb), std::max(ta, tb));
  }
  std::sort(out.pairs.begin(), out.pairs.end());
  return out;
}

}  // namespace bodyskin
