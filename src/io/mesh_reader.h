// Mesh readers for the simulator's input (ground-truth bodies): OBJ and STL.
// Coordinates as stored in the file; core/axes.h converts them.
#pragma once

#include <string>

#include "core/result.h"
#include "core/tri_mesh.h"

namespace bodyskin {

// OBJ: `v` and `f` lines (polygons fan-triangulated; "i", "i/t", "i//n", "i/t/n"
// and negative indices). STL: ascii or binary, identical vertices merged so the
// mesh is indexed. Errors (kInput) name the file and line or byte offset.
Result<TriMesh> read_mesh(const std::string& path);

}  // namespace bodyskin
