// STEP and IGES writers of the patch surface (OpenCASCADE 7.6; no OCCT type here).
//
// Both write one solid: the closed B-rep built directly from the patch adjacency
// (exporters/step_iges/brep.h), checked (one closed shell, every edge in two faces,
// positive volume) before anything is written; BRepCheck_Analyzer runs in the tests. Faces are
// exact: non-rational bicubic B-spline surfaces whose poles are the patches' control points. Units
// are millimetres.
//
// Both write under a temporary name beside `path` and rename it into place only when the
// writer reports success and the file is complete; every failure (missing or read-only
// directory, writer failure, disk full) is a kOutput error and leaves no file. A surface
// that does not bound a solid (open or mismatched sides) is a kInternal error.
// Preconditions: in.surface and in.measures are set; in.measures is measure_surface's
// result for in.surface (its area and volume go into the STEP file).
#pragma once

#include <memory>
#include <string>

#include "core/result.h"
#include "exporters/export.h"

namespace bodyskin {

// STEP (ISO 10303-21), schema AP214 (AUTOMOTIVE_DESIGN), AP242 or AP203
// (CONFIG_CONTROL_DESIGN). One MANIFOLD_SOLID_BREP over a CLOSED_SHELL of
// B_SPLINE_SURFACE_WITH_KNOTS faces:
//  - StepFaces::kPatch: one face per patch (knots {0, 1}, multiplicity 4);
//  - StepFaces::kSegment: a few faces per body segment, each a maximal regular block of
//    that segment's patches merged into one multi-span B-spline with interior knots of
//    multiplicity 3 (the same surface exactly; brep.h, face_blocks, says how blocks are
//    chosen and why a segment is not a single face).
// The product is named in.product_name; the solid carries the surface's area (mm2) and
// volume (mm3) as STEP validation properties (PROPERTY_DEFINITION 'geometric validation
// property', written by STEPCAFControl_Writer from XCAFDoc_Area / XCAFDoc_Volume), and
// the header's FILE_DESCRIPTION repeats them in words.
// Edges carry their 3D curve only (EDGE_CURVE over a B_SPLINE_CURVE_WITH_KNOTS) unless
// `pcurves`: then each is a SURFACE_CURVE with its line in the parameter plane of both
// faces as well (one third of the file and of the write time, measured by
// bench_step_iges; OCCT's and FreeCAD's readers make the same lines when they are
// missing, and read both files as the same valid solid).
Status write_step(const std::string& path, const ExportInput& in, StepSchema schema,
                  StepFaces faces, bool pcurves = false);

// IGES 5.3, millimetres. IgesForm::kTrimmedFaces: trimmed surfaces (type 144) over
// B-spline surfaces (type 128), one per patch; the receiver sews them. kBrepSolid: the
// same faces in one manifold solid B-rep object (MSBO, type 186). The global section
// names the product (in.product_name) and the file.
Status write_iges(const std::string& path, const ExportInput& in, IgesForm form);

// The same writers for several outputs of one surface: each solid (per-patch faces,
// segment faces) is built once, on first use, and kept for the next output, so that
// `-o body.step -o body.igs` builds the B-rep once. `in` must outlive the writer.
class CadWriter {
 public:
  explicit CadWriter(const ExportInput& in);
  ~CadWriter();
  CadWriter(const CadWriter&) = delete;
  CadWriter& operator=(const CadWriter&) = delete;

  // Builds the solid with `faces` now (it is built on first use otherwise), e.g. before
  // a fork, so that both processes have it.
  Status prepare(StepFaces faces);
  Status write_step(const std::string& path, StepSchema schema, StepFaces faces,
                    bool pcurves = false);
  Status write_iges(const std::string& path, IgesForm form);

  struct Solids;  // OCCT shapes, in step_iges.cpp

 private:
  ExportInput in_;
  std::unique_ptr<Solids> solids_;
};

}  // namespace bodyskin
