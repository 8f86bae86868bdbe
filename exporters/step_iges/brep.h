// The patch surface as an OpenCASCADE B-rep solid, built directly from the patch
// adjacency (no sewing): one face per FaceBlock, one edge per side shared between faces, a
// degenerated edge per collapsed row, one closed shell; faces FORWARD, Su x Sv outwards.
// Internal to exporters/step_iges (the STEP and IGES writers, their tests and
// bench/bench_step_iges.cpp); nothing else sees OCCT types. See the head of brep.cpp.
#pragma once

#include <TopoDS_Shape.hxx>
#include <TopoDS_Solid.hxx>
#include <cstdint>
#include <vector>

#include "core/patch_surface.h"
#include "core/result.h"
#include "exporters/export.h"

namespace bodyskin::brep {

// A strip of patches continuing one regular grid, written as one face: cell k (v in
// [k, k + 1]) is patches[k] turned by rotation[k] quarter turns of its (u, v) domain
// (S_face(u, v) = S_patch(f^k(u, v - k)), f(u, v) = (v, 1 - u), keeping Su x Sv's direction);
// cell k's side 2 is cell k + 1's side 0, walked the same way.
struct FaceBlock {
  std::vector<int> patches;
  std::vector<std::uint8_t> rotation;
};

// kPatch: one single-cell block per patch, in patch order (face i is patch i).
// kSegment: the patches of each Patch::segment merged into strips, one span in u and many
// in v (the sample body's 5,146 patches: 129 faces). Why strips and how they are grown:
// see the head of brep.cpp. Precondition: check_closed(surface) is ok.
std::vector<FaceBlock> face_blocks(const PatchSurface& surface, StepFaces faces);

// Every side is either collapsed (side_is_degenerate) or shared (check_link kShared)
// with a side of another patch: the surface bounds a solid. kInternal error otherwise.
Status check_closed(const PatchSurface& surface);

// How much build_solid checks of what it built.
enum class SolidCheck {
  kNone,      // nothing (the bench's build time)
  kTopology,  // check_solid without the analyzer, and the orientation: the writers' check
  kFull,      // check_solid with BRepCheck_Analyzer, and the orientation: the tests
};

// The solid of `surface` with the faces of face_blocks(surface, faces). Unless kNone:
// check_solid, and the surface's own volume (measure_surface) must be positive, i.e.
// Su x Sv points out. Why the writers skip BRepCheck_Analyzer: see the head of brep.cpp.
// Errors: kInternal (surface not closed, invalid B-rep, inside out, an OCCT exception).
Result<TopoDS_Solid> build_solid(const PatchSurface& surface, StepFaces faces,
                                 SolidCheck check = SolidCheck::kFull);

// Exactly one shell, closed, every non-degenerated edge in exactly two faces; with
// `analyzer`, BRepCheck_Analyzer valid too. kInternal error naming the failure.
Status check_solid(const TopoDS_Shape& solid, bool analyzer = true);

// The pairs of faces of `solid` that interfere (cross, or touch other than along the edges
// and vertices they share), by OCCT's BOPAlgo_CheckerSI; 0 for a valid solid. kInternal
// error on an OCCT exception. Slow: 100-120 s for the 5,000 faces of a body on one core.
Result<int> self_interfering_face_pairs(const TopoDS_Shape& solid);

// The baseline the direct build replaces: one BRepBuilderAPI_MakeFace per patch, joined
// by BRepBuilderAPI_Sewing (tolerance 1e-6 mm). For bench/bench_step_iges.cpp.
TopoDS_Shape sew_faces_baseline(const PatchSurface& surface);

}  // namespace bodyskin::brep
