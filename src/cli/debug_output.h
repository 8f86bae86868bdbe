// --debug-dir: each stage's output as files you can look at (PLY points, OBJ meshes).
#pragma once

#include <string>
#include <vector>

#include "core/result.h"
#include "reconstruct/reconstruct.h"

namespace bodyskin::cli {

// Writes into `dir` (created if missing): clean.ply (body points), segment_<name>.ply
// (the points of each segment), quadmesh.obj (the joined quad mesh, one group per
// segment), control_nets.obj (every patch's 4 x 4 control net), surface.obj (the
// patches tessellated 8 x 8).
// Precondition: `dir` exists (the caller makes it before any work, with the files'
// temporaries: debug_output_paths).
Status write_debug_outputs(const std::string& dir, const Reconstruction& r);

// The files write_debug_outputs writes into `dir`, in that order.
std::vector<std::string> debug_output_paths(const std::string& dir);

}  // namespace bodyskin::cli
