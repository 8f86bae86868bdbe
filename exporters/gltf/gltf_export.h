// glTF 2.0 writer of a Tessellation (src/tessellate), optionally Draco-compressed.
//
// Layout: a root node named after the product (ExportInput::product_name) turned from
// bodyskin's Z up to glTF's Y up (rotation -90 degrees about X; the vertex data stays in
// bodyskin's axes), with one child node per body segment, each with one mesh of one
// triangle primitive, all named to_string(segment). POSITION (metres: millimetres
// / 1000), NORMAL (the exact surface normals), indices (uint16 when they fit, else uint32).
// A vertex on a segment border appears in both primitives with the same float position,
// so the primitives weld back into one closed mesh.
//
// asset.generator is "bodyskin"; asset.extras carries the surface's figures from
// ExportInput::measures (the report's): area_m2, volume_m3, segment_area_m2 {name: m2}.
//
// Draco (KHR_draco_mesh_compression, in extensionsUsed and extensionsRequired): each
// primitive is one Draco mesh in its own bufferView; its accessors carry count, min and
// max (of the decoded values, which the writer decodes to check the encoding) but no
// bufferView. Positions are quantized to `draco_bits` bits on ONE grid for all primitives
// (the body's bounding cube, Encoder::SetAttributeExplicitQuantization), so the shared
// border vertices still decode to identical positions: the step is the body's largest
// extent / (2^bits - 1), 0.11 mm at 14 bits for a 1.8 m body. Normals: 10 bits
// (octahedral; about 0.1 degree).
//
// Files: `binary` writes one .glb; otherwise `path` (.gltf) and "<stem>.bin" beside it.
// Every file is written under a temporary name and renamed into place when complete;
// on any failure no file is left (a .bin already renamed is removed again if its .gltf
// cannot be). Errors: kOutput naming the path; kUsage for draco_bits outside 1..30.
// Preconditions: tess was made from `surface`; input.measures set (or null: the figures
// are then measured here).
#pragma once

#include <string>

#include "core/patch_surface.h"
#include "core/result.h"
#include "exporters/export.h"
#include "tessellate/tessellate.h"

namespace bodyskin {

inline constexpr int kDracoNormalBits = 10;

struct GltfOptions {
  bool binary = true;   // .glb (one file); false: .gltf with its buffer in a .bin beside it
  bool draco = true;    // KHR_draco_mesh_compression
  int draco_bits = 14;  // Draco position quantization bits, 1..30 (else a usage error)
};

Status write_gltf(const std::string& path, const Tessellation& tess, const PatchSurface& surface,
                  const ExportInput& input, const GltfOptions& options);

}  // namespace bodyskin
