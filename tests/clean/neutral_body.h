// The neutral MakeHuman body for the clean tests and benchmark: read from the
// repository's ground-truth bodies (tests/data/bodies; metres, Y up), converted to mm,
// Z up, and stood in the virtual scanner. nullopt when it cannot be read.
#pragma once

#include <filesystem>
#include <optional>

#include "core/axes.h"
#include "core/tri_mesh.h"
#include "io/mesh_reader.h"
#include "simulate/placement.h"

namespace bodyskin {

inline std::optional<TriMesh> load_neutral_body() {
  const std::filesystem::path dir = BODYSKIN_BODIES_DIR;
  Result<TriMesh> read = read_mesh((dir / "mh_body_neutral.obj").string());
  if (!read.ok()) return std::nullopt;
  TriMesh mesh = std::move(read).value();
  if (!normalize_axes(mesh.vertices, Units::kMetres, UpAxis::kY).ok()) return std::nullopt;
  stand_in_scanner(mesh, {});
  return mesh;
}

}  // namespace bodyskin
