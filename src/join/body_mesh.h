// Join stage (paper section 3.5): sample the six segments' deformed cylinders (the grid
// stage's fields, grid/body_fields.h) and join them into one closed whole-body quad mesh
// (mm) with 4-neighbour structure: rows horizontal, columns counter-clockwise seen from
// above, poles at the soles, hand tips and head top, the crotch seam in cusp_edges, 6-edge
// extraordinary vertices at the seams' ends. Topology: see the head of body_mesh.cpp.
#pragma once

#include <array>

#include "core/quad_mesh.h"
#include "core/result.h"
#include "core/segments.h"
#include "grid/body_fields.h"

namespace bodyskin {

struct JoinOptions {
  double patch_size_mm = 25.0;  // target patch edge length
  // Share (0..1) of the leg columns placed by the outline's turning on the feet
  // (CylinderField::column_sigmas); 0: even. Default measured: see the head of body_mesh.cpp.
  double foot_turning_share = 0.65;
  // Arms down: the height (mm) over which the head's rows turn from straight up off the
  // armpits' row into the head's field. Default measured: see the head of body_mesh.cpp.
  double shoulder_blend_mm = 40.0;
};

struct BodyMesh {
  QuadMesh mesh;
  struct SegmentGrid {
    int rows = 0, columns = 0;
    double filled_fraction = 0;  // sectors of the dense grid that had data
    double noise_mm = 0;         // range noise estimated from the data
    int smooth_passes = 0;       // mean-filter passes applied
  };
  std::array<SegmentGrid, kSegmentCount> grid;  // indexed by index_of(Segment)
  int crotch_seam_edges = 0, armpit_seam_edges = 0;
  double z_crotch = 0, z_armpit = 0;
};

// Fails (kReconstruct) when the armpits are too close together on the torso to join both
// arms to it.
Result<BodyMesh> build_body_mesh(const BodyFields& fields, const JoinOptions& options = {});

}  // namespace bodyskin
