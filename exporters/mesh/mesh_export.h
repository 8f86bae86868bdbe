// STL and OBJ writers of a Tessellation (src/tessellate; export.h picks the tolerance).
// Coordinates in millimetres, as tessellated; triangles counter-clockwise seen from
// outside. Both write under a temporary name beside `path` and rename it into place
// when complete (AtomicOutput): any failure is a kOutput error naming the path and
// leaves no file.
#pragma once

#include <string>
#include <string_view>

#include "core/patch_surface.h"
#include "core/result.h"
#include "tessellate/tessellate.h"

namespace bodyskin {

// Binary STL: the 80-byte header says "bodyskin" and names the solid (cut to fit), then
// every triangle with its facet normal (from its vertices), float32 little-endian.
// STL has no vertex sharing: readers weld by identical coordinates, which a welded
// tessellation keeps (one float per vertex).
Status write_stl(const std::string& path, const Tessellation& tess, std::string_view solid_name);

// Wavefront OBJ: one `v` and one `vn` (the exact surface normal) per vertex, then the
// triangles grouped by body segment (Patch::segment of each triangle's patch): an `o`
// and a `g` line named to_string(segment) (importers split on one or the other), then
// `f v//vn` lines. Vertices are shared between groups, so the whole file is one closed
// mesh. Precondition: tess was made from `surface`.
Status write_obj(const std::string& path, const Tessellation& tess, const PatchSurface& surface);

}  // namespace bodyskin
