// Join stage (paper section 3.5): sample the six segments' deformed cylinders (the grid
// stage's fields, grid/body_fields.h) and join them into one closed whole-body quad mesh
// with 4-neighbour structure.
//
// Topology (all rows horizontal, columns counter-clockwise seen from above):
//  - each leg: rows from just above the sole up to the crotch; the sole is closed by a
//    pole (collapsed-row patches) at the floor;
//  - crotch: the top rows of the two legs share the vertices of their inner arcs
//    (k_c + 1 each): a seam of k_c edges from the front to the back of the crotch,
//    flagged as cusp edges (paper section 5.2). The legs' outer arcs form the torso's
//    first row. The two seam ends have 6 edges (extraordinary vertices);
//  - torso: rows from the crotch up to the armpits;
//  - armpits: each arm's top row shares its inner arc (k_a + 1 vertices) with the
//    torso's top row beside it: a smooth seam over the armpit with 6-edge
//    extraordinary vertices at its front and back (paper section 5.3). The torso's
//    remaining top row and the arms' outer arcs form the first row of head+shoulders;
//  - arms: rows from just above the hand tip up to the armpit; the tip is a pole;
//  - head and shoulders: rows up to just below the top of the head; the top is a pole.
#pragma once

#include <array>

#include "core/quad_mesh.h"
#include "core/result.h"
#include "core/segments.h"
#include "grid/body_fields.h"

namespace bodyskin {

struct JoinOptions {
  double patch_size_mm = 25.0;  // target patch edge length
  // Share of the leg columns that follow the outline's turning on the feet (see
  // CylinderField::column_sigmas); 0: evenly spaced all the way down.
  // Measured on the shared bodies: 0 -> 0.65 lowers the legs' worst mean vertex
  // distance from 2.08 to 2.02 mm (toe tips), more moves columns off the foot's sides.
  double foot_turning_share = 0.65;
  // Arms down, the head's rows go on straight up from the armpits' row and turn into the
  // head's field over this height (smoothstep): the field's lowest slices mix the torso and
  // the arms' roots, and their rows folded under the row below (the lip at armpit height).
  // Measured on the four bodies, seed 1, with the fit (tools/evaluate_bodies): 0 / 40 / 60 mm:
  // crossing triangle pairs 2268 / 1652 / 1569, armpit p95 distance 5.6-11.9 / 6.7-9.4 /
  // 7.1-9.5 mm and normal p95 56-84 / 56-65 / 55-64 deg, area -1.3 … -2.3 / -1.6 … -2.2 /
  // -1.6 … -2.2 %.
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
