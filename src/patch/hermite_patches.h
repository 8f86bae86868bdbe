// Patch stage (paper sections 4-5): one bicubic Hermite patch per quad of a closed quad
// mesh, corners on the mesh vertices, the inner control points from the 4 x 4
// neighbourhood: adjacent patches share their boundary curves exactly (watertight), G1
// across every shared edge that is not a cusp. The construction (regular vertices, poles,
// extraordinary vertices, cusps): see the head of hermite_patches.cpp.
#pragma once

#include "core/patch_surface.h"
#include "core/quad_mesh.h"
#include "core/result.h"

namespace bodyskin {

struct PatchStats {
  int regular_vertices = 0;
  int extraordinary_vertices = 0;
  int poles = 0;
  int crease_vertices = 0;
  int moved_spoke_ends = 0;      // vertices placed on an extraordinary vertex's tangent plane
  double max_spoke_move_mm = 0;  // how far the largest of those moved
};

struct PatchResult {
  PatchSurface surface;
  PatchStats stats;
  std::vector<Eigen::Vector3d> vertices;  // the mesh vertices after spoke placement
};

// Precondition: `mesh` is closed and manifold (every non-degenerate edge in exactly
// two quads), consistently oriented, extraordinary vertices and poles at least three
// edges apart. Violations are reported as kInternal errors naming the vertex.
Result<PatchResult> build_patches(const QuadMesh& mesh);

}  // namespace bodyskin
