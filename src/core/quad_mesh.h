// QuadMesh: the whole-body quad mesh with 4-neighbour structure (paper section 3.5),
// the input of the patch stage.
#pragma once

#include <Eigen/Core>
#include <array>
#include <utility>
#include <vector>

#include "core/segments.h"

namespace bodyskin {

struct QuadMesh {
  std::vector<Eigen::Vector3d> vertices;  // mm, Z up
  // Corners counter-clockwise seen from outside. A pole quad (the paper's triangular
  // patches, appendix) repeats its pole in its first two corners: {p, p, a, b} is the
  // triangle (p, a, b).
  std::vector<std::array<int, 4>> quads;
  std::vector<Segment> quad_segment;            // per quad
  std::vector<std::pair<int, int>> cusp_edges;  // vertex pairs: modelled tangent discontinuities
};

// The distinct neighbours of each vertex along the quads' sides (a pole quad's collapsed
// side {p, p} is no side), ascending.
std::vector<std::vector<int>> vertex_neighbours(const QuadMesh& m);

}  // namespace bodyskin
