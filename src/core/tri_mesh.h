// TriMesh: an indexed triangle mesh (ground-truth bodies, simulator input).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products
#include <array>
#include <vector>

namespace bodyskin {

struct TriMesh {
  std::vector<Eigen::Vector3d> vertices;      // mm once axes are normalised
  std::vector<std::array<int, 3>> triangles;  // counter-clockwise seen from outside
};

// Sum of triangle areas, in the square of the vertex unit.
double mesh_area(const TriMesh& mesh);

// Enclosed volume by the divergence theorem (sum of signed tetrahedra from the
// origin), in the cube of the vertex unit. Exact for a closed, consistently
// oriented mesh; positive when the triangles face outwards.
double mesh_volume(const TriMesh& mesh);

// Axis-aligned bounds of the vertices. Precondition: !mesh.vertices.empty().
struct Bounds {
  Eigen::Vector3d min, max;
  Eigen::Vector3d extent() const { return max - min; }
};
Bounds bounds_of(const std::vector<Eigen::Vector3d>& points);

}  // namespace bodyskin
