// STEP and IGES writers of the patch surface (OpenCASCADE 7.6; no OCCT type here): one
// closed B-rep solid (brep.h) with exact bicubic B-spline faces, in millimetres, checked
// before anything is written; see the head of step_iges.cpp. Both write to a temporary file
// beside `path`, renamed into place once complete: any failure (missing or read-only
// directory, writer failure, disk full) is a kOutput error and leaves no file; a surface
// that does not bound a solid (open or mismatched sides) is a kInternal error.
// Preconditions: in.surface and in.measures (= measure_surface(in.surface)) are set.
#pragma once

#include <memory>
#include <string>

#include "core/result.h"
#include "exporters/export.h"

namespace bodyskin {

// STEP (ISO 10303-21), schema AP214, AP242 or AP203: one MANIFOLD_SOLID_BREP over a
// CLOSED_SHELL; StepFaces::kPatch: one face per patch, kSegment: a few multi-span faces per
// body segment (the same surface exactly). The product is named in.product_name; the solid
// carries the surface's area (mm2) and volume (mm3) as validation properties. `pcurves`:
// edges also carry their lines in the faces' parameter planes (a larger file, same solid).
Status write_step(const std::string& path, const ExportInput& in, StepSchema schema,
                  StepFaces faces, bool pcurves = false);

// IGES 5.3, millimetres. IgesForm::kTrimmedFaces: one trimmed surface (type 144) over a
// B-spline surface (type 128) per patch, for the receiver to sew; kBrepSolid: the same faces
// in one manifold solid B-rep object (MSBO, type 186). The product is in.product_name.
Status write_iges(const std::string& path, const ExportInput& in, IgesForm form);

// The same writers for several outputs of one surface: each solid (per-patch faces, segment
// faces) is built once, on first use, and kept. `in` must outlive the writer.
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
