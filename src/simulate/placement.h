// Standing a body mesh in the virtual scanner.
#pragma once

#include "core/tri_mesh.h"

namespace bodyskin {

struct Placement {
  double rotate_deg = 0;   // about the vertical, after centring
  double offset_x_mm = 0;  // then moved on the floor
  double offset_y_mm = 0;
  double height_mm = 0;  // scale uniformly to this height; 0 keeps the size
};

// Precondition: `mesh` in mm, Z up, not empty. Centres the footprint (bounding box in
// x and y) on the scanner's axis, puts the lowest point on the floor z = 0, then
// scales, turns and moves it as `placement` says.
void stand_in_scanner(TriMesh& mesh, const Placement& placement);

}  // namespace bodyskin
