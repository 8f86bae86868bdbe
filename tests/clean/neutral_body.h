// The neutral MakeHuman body for the clean tests and benchmark: read from the shared
// bodies or the bundled sample (metres, Y up), converted to mm, Z up, and stood in the
// virtual scanner. nullopt when no copy can be read.
#pragma once

#include <filesystem>
#include <optional>

#include "core/axes.h"
#include "core/tri_mesh.h"
#include "io/mesh_reader.h"
#include "simulate/placement.h"

namespace bodyskin {

inline std::optional<TriMesh> load_neutral_body() {
  for (const std::filesystem::path dir : {BODYSKIN_SHARED_BODIES_DIR, BODYSKIN_SAMPLES_DIR}) {
    Result<TriMesh> read = read_mesh((dir / "mh_body_neutral.obj").string());
    if (!read.ok()) continue;
    TriMesh mesh = std::move(read).value();
    if (!normalize_axes(mesh.vertices, Units::kMetres, UpAxis::kY).ok()) continue;
    stand_in_scanner(mesh, {});
    return mesh;
  }
  return std::nullopt;
}

}  // namespace bodyskin
