// The patch surface as an OpenCASCADE B-rep solid, built directly from the patch
// adjacency (no sewing). Internal to exporters/step_iges: the STEP and IGES writers,
// their tests and bench/bench_step_iges.cpp use it; nothing else sees OCCT types.
//
// Topology, per face (see face_blocks):
//  - one TopoDS_Vertex per corner class: patch corners joined through shared sides and
//    collapsed rows (shared corners are bit-identical points, PatchSurface contract);
//  - one TopoDS_Edge per shared side between two faces: 3D curve the cubic Bezier of
//    the four shared control points, walked as the side of the lower (patch, side); a
//    straight-line pcurve on each of the two faces;
//  - one degenerated edge (no 3D curve, BRep_Builder::Degenerated) per collapsed row;
//  - one face per FaceBlock: a non-rational bicubic Geom_BSplineSurface whose poles are the
//    patches' control points, outer wire counter-clockwise in (u, v) so that the face is
//    FORWARD with Su x Sv pointing out of the body (the PatchSurface convention);
//  - one closed shell, one solid.
// Curves and pcurves agree up to rounding (they are the same polynomials), so every
// tolerance is Precision::Confusion(); vertices at collapsed rows that are equal only to
// kDegenerateSideRelTol get the tolerance that covers their corners.
#pragma once

#include <TopoDS_Shape.hxx>
#include <TopoDS_Solid.hxx>
#include <cstdint>
#include <vector>

#include "core/patch_surface.h"
#include "core/result.h"
#include "exporters/export.h"

namespace bodyskin::brep {

// A strip of patches that continue one regular grid, written as one face: cell k (along
// the face's v, v in [k, k + 1]) is patches[k] turned by rotation[k] quarter turns of
// its (u, v) domain (k turns: S_face(u, v) = S_patch(f^k(u, v - k)), f(u, v) = (v, 1 - u),
// which keeps Su x Sv's direction). Consecutive cells share a whole side (cell k's side
// 2 is cell k + 1's side 0, walked the same way).
struct FaceBlock {
  std::vector<int> patches;
  std::vector<std::uint8_t> rotation;
};

// kPatch: one single-cell block per patch, in patch order (face i is patch i).
// kSegment: the patches of each Patch::segment merged into strips. A segment is not one
// tensor-product rectangle of patches: around an extraordinary vertex (valence 3 or 5:
// armpits, crotch) and across the seam of each of its tubes the grid does not continue,
// so a segment is at best a few rectangular blocks (the body: 20 blocks such as 21 x 43).
// Blocks that are more than one span wide in u, though, are integrated wrongly by
// OpenCASCADE's default BRepGProp rule (a fixed Gauss rule over the whole u range, not
// per knot span), hence by FreeCAD's Shape.Volume: 1.8e-3 off in area and 1e-2 in volume
// on the sample body. Strips (one span in u, many in v) integrate like single patches, so
// kSegment merges strips: every patch not yet in a face seeds one, extended back along
// the grid to the start of its run and then forward while the next patch is in the same
// segment, not yet used, continues the grid (its side towards the strip walked the same
// way) and touches the strip only through the cell before it (a strip never closes a
// ring: it would meet itself along an edge); of the seed's four turns the longest strip
// is kept. The face is the B-spline of the cells' Bezier control points with knots
// {0, 1} (multiplicity 4) in u and 0, 1, .., cells in v, interior multiplicity 3: the
// same surface exactly, C0-joined spans, bit-identical poles. The sample body's 5,146
// patches become 129 faces (most strips run the 42 to 44 patches along a limb or the
// torso).
// Precondition: check_closed(surface) is ok.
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
// check_solid, and the surface's own volume (measure_surface, exact for bicubic patches)
// must be positive, i.e. Su x Sv points out; OCCT's face normals are Su x Sv (faces
// FORWARD), so that is the solid's orientation (the tests compare BRepGProp's volume;
// computing it here would cost 1.5 s on the body, against 0.1 s for the build).
// The writers skip BRepCheck_Analyzer (1.5 s on the body, more than the build itself):
// the B-rep is valid by construction, and the tests run the analyzer on every kind of
// surface the builder meets (cube, sphere with poles, torus, turned domains, the body in
// both face modes) with kFull.
// Errors: kInternal (surface not closed, invalid B-rep, inside out, an OCCT exception).
Result<TopoDS_Solid> build_solid(const PatchSurface& surface, StepFaces faces,
                                 SolidCheck check = SolidCheck::kFull);

// Exactly one shell, closed, every non-degenerated edge in exactly two faces; with
// `analyzer`, BRepCheck_Analyzer valid too. kInternal error naming the failure.
Status check_solid(const TopoDS_Shape& solid, bool analyzer = true);

// The pairs of faces of `solid` that interfere with each other (cross, or touch other than
// along the edges and vertices they share), by OCCT's BOPAlgo_ArgumentAnalyzer in its
// self-interference mode (BOPAlgo_CheckerSI): what a boolean, an offset or a shell of the
// solid stumbles on (issue 14 point 5; measure/crossings.h finds the same folds on a
// tessellation, in a fraction of the time). 0 for a valid solid. Slow: 100-120 s for the
// 5,000 faces of a body on one core. kInternal error on an OCCT exception.
Result<int> self_interfering_face_pairs(const TopoDS_Shape& solid);

// The baseline the direct build replaces: one BRepBuilderAPI_MakeFace per patch, joined
// by BRepBuilderAPI_Sewing (tolerance 1e-6 mm). For bench/bench_step_iges.cpp.
TopoDS_Shape sew_faces_baseline(const PatchSurface& surface);

}  // namespace bodyskin::brep
