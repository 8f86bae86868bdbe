// A bundled MakeHuman body (tests/data/bodies, metres, Y up) as the simulator stands it:
// mm, Z up, its footprint centred on the axis, feet on the floor. Empty (and the test
// failed) when it cannot be read.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "core/axes.h"
#include "core/tri_mesh.h"
#include "io/mesh_reader.h"
#include "simulate/placement.h"

namespace bodyskin::test {

inline TriMesh standing_body(const std::string& file) {
  const std::filesystem::path dir = BODYSKIN_BODIES_DIR;
  Result<TriMesh> read = read_mesh((dir / file).string());
  EXPECT_TRUE(read.ok()) << read.error().message;
  TriMesh m = read.ok() ? std::move(read).value() : TriMesh{};
  if (!m.vertices.empty()) {
    EXPECT_TRUE(normalize_axes(m.vertices, Units::kMetres, UpAxis::kY).ok());
    stand_in_scanner(m, {});
  }
  return m;
}

}  // namespace bodyskin::test
