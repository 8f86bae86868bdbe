// Distances from points to a triangle mesh (exact point-triangle distance, Ericson,
// "Real-Time Collision Detection" 5.1.5), accelerated by a uniform grid of triangles.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <vector>

#include "core/tri_mesh.h"

namespace bodyskin {

struct ClosestPoint {
  double distance = 0;  // mm
  int triangle = -1;
  Eigen::Vector3d point;
};

Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c);

// For every query, the nearest point of `mesh`. Precondition: mesh has triangles. With a
// finite `max_distance` only triangles that close are sure to be looked at: a query
// farther from the mesh gets a farther triangle, or none (-1).
std::vector<ClosestPoint> closest_points(
    const TriMesh& mesh, const std::vector<Eigen::Vector3d>& queries,
    double max_distance = std::numeric_limits<double>::infinity());

}  // namespace bodyskin
