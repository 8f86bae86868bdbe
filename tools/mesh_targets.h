// The targets of issue 13 for a mesh input against its own mesh (tools/evaluate_meshes,
// tools/evaluate_corpus): area within 1.5 %, volume within 1 %.
#pragma once

#include <cmath>

namespace bodyskin::tools {

inline constexpr double kAreaTolerance = 0.015;
inline constexpr double kVolumeTolerance = 0.01;

// Relative errors (reconstructed / mesh - 1) within both targets.
inline bool within_mesh_targets(double area_error, double volume_error) {
  return std::abs(area_error) <= kAreaTolerance && std::abs(volume_error) <= kVolumeTolerance;
}

}  // namespace bodyskin::tools
