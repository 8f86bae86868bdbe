// --debug-dir: each stage's output as files you can look at (PLY points, OBJ meshes).
#pragma once

#include <string>
#include <vector>

#include "core/result.h"
#include "reconstruct/reconstruct.h"

namespace bodyskin::cli {

// Writes into `dir` the files of the stages `run` ran: clean.ply (the points clean kept,
// also the few it kept when it failed), segment_<name>.ply (the points of each segment)
// once segment succeeded, quadmesh.obj (the joined quad mesh, one group per segment) once
// join did, control_nets.obj (every patch's 4 x 4 control net) and surface.obj (the
// patches tessellated 8 x 8) once patch did. Returns the paths written, in the order of
// debug_output_paths (all of them when the run succeeded).
// Precondition: `dir` exists (the caller makes it before any work, with the files'
// temporaries: debug_output_paths).
Result<std::vector<std::string>> write_debug_outputs(const std::string& dir,
                                                     const ReconstructRun& run);

// Every file write_debug_outputs may write into `dir`, in its order.
std::vector<std::string> debug_output_paths(const std::string& dir);

}  // namespace bodyskin::cli
