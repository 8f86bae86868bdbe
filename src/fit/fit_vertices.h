// Fit stage (issue 14 point 3): the joined quad mesh's vertices moved onto the points,
// in the least-squares sense, with a fairness term on the displacement, before the patches
// interpolate them. The method (local quadric heights, one sparse solve) and the
// measurements behind the defaults: see the head of fit_vertices.cpp.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/quad_mesh.h"

namespace bodyskin {

// The defaults were measured on the neutral body: see the head of fit_vertices.cpp.
// `passes`: the fit repeated with the normals of the moved mesh.
struct FitOptions {
  bool enabled = true;
  double reach_mm = 0;     // across the normal; 0: 1.8 patch sizes (reconstruct.cpp), 45 mm
  double window_mm = 6.0;  // along the normal, each side
  double fairness = 1.0;   // weight of |L D|^2 against the data
  int passes = 2;
};

struct FitStats {
  int vertices = 0, fitted = 0;  // all vertices; those with points
  double mean_move_mm = 0, max_move_mm = 0;
};

// Moves mesh.vertices; the topology is unchanged. `points`: the body points (mm). A reach of
// 0 here is the median edge length. Vertices with no points near them follow their
// neighbours' displacement smoothly.
FitStats fit_vertices(QuadMesh& mesh, const std::vector<Eigen::Vector3d>& points,
                      const FitOptions& options = {});

}  // namespace bodyskin
