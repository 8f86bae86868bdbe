// Scanner-like meshes from a body mesh, as a commercial body scanner's software writes them
// (issue 13): decimated by meshoptimizer's quadric simplifier to 10k-15k vertices, or
// remeshed with long thin triangles. Tool-only (tools/make_scanner_meshes,
// tools/evaluate_corpus): meshoptimizer is never a dependency of the library or the CLI.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "core/tri_mesh.h"

namespace bodyskin::tools {

// Every triangle into four at its edge midpoints (the same surface, 4x the triangles).
TriMesh subdivide(const TriMesh& m);

// Edges flipped to the longer diagonal wherever two triangles are nearly coplanar: the
// same vertices, fans of slivers.
TriMesh thin_triangles(TriMesh m);

// meshopt_simplify down to about `vertices` vertices; unused vertices dropped.
TriMesh simplify(const TriMesh& base, std::size_t vertices);

// The variants of tests/data/meshes: `_10k`, `_15k` (simplified) and `_thin` (the 10k
// one with long thin triangles).
struct ScannerVariant {
  const char* suffix;
  std::size_t vertices;
  bool thin;
};
inline constexpr ScannerVariant kScannerVariants[] = {
    {"10k", 10000, false}, {"15k", 15000, false}, {"thin", 10000, true}};

// `body` (mm) subdivided `subdivisions` times, then each of kScannerVariants, in order.
std::vector<TriMesh> scanner_meshes(const TriMesh& body, int subdivisions = 2);

// Binary little-endian PLY: float x y z, `uchar int` vertex_indices. False when the file
// cannot be written.
bool write_ply_mesh(const std::string& path, const TriMesh& m, const std::string& comment);

}  // namespace bodyskin::tools
