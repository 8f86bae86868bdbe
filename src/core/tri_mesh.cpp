#include "core/tri_mesh.h"

#include <cassert>

namespace bodyskin {

double mesh_area(const TriMesh& mesh) {
  double area = 0.0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices[t[0]];
    area += 0.5 * (mesh.vertices[t[1]] - a).cross(mesh.vertices[t[2]] - a).norm();
  }
  return area;
}

double mesh_volume(const TriMesh& mesh) {
  // Tetrahedra from the first vertex rather than the origin keeps the terms
  // small for meshes far from the origin (less cancellation); the sum is the same.
  if (mesh.vertices.empty()) return 0.0;
  const Eigen::Vector3d o = mesh.vertices.front();
  double six_v = 0.0;
  for (const auto& t : mesh.triangles) {
    six_v +=
        (mesh.vertices[t[0]] - o).dot((mesh.vertices[t[1]] - o).cross(mesh.vertices[t[2]] - o));
  }
  return six_v / 6.0;
}

Bounds bounds_of(const std::vector<Eigen::Vector3d>& points) {
  assert(!points.empty());
  Bounds b{points.front(), points.front()};
  for (const auto& p : points) {
    b.min = b.min.cwiseMin(p);
    b.max = b.max.cwiseMax(p);
  }
  return b;
}

}  // namespace bodyskin
