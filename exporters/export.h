// Export (DESIGN.md, "export"): the measured patch surface written where people need
// it. One entry point picks the writer by the output's extension:
//   .step .stp -> STEP (exact B-spline faces, OpenCASCADE)     exporters/step_iges
//   .iges .igs -> IGES 5.3 (exact B-spline faces, OpenCASCADE) exporters/step_iges
//   .glb .gltf -> glTF 2.0, Draco-compressed by default        exporters/gltf
//   .stl .obj  -> triangle meshes for printing                 exporters/mesh
// The three glTF/STL/OBJ writers share one adaptive tessellation (src/tessellate).
// Every writer writes under a temporary name beside the output and renames it into
// place only when complete: a failed write leaves no file behind (kOutput errors).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/patch_surface.h"
#include "core/result.h"
#include "exporters/output_files.h"
#include "measure/measure.h"

namespace bodyskin {

// What every exporter receives: the surface and its figures (mm, mm2, mm3).
//
// `selection` (patch indices, ascending, no repeats) writes a part of the body: the
// selected patches' faces as one open shell, in selection order (STEP, IGES: the same
// faces and edges as in the whole solid), or their triangles (glTF, STL, OBJ: the same
// triangles as in the whole body's tessellation). `measures` are then the part's
// (measure_selection). Empty: the whole body, a closed solid.
struct ExportInput {
  const PatchSurface* surface = nullptr;
  const SurfaceMeasures* measures = nullptr;
  std::string product_name = "body";  // the scan's stem: STEP product, glTF asset name
  std::vector<int> selection;
};

// kUsage unless in.selection is ascending, each index once, below the surface's patch
// count: every writer's precondition (write_exports and the STEP/IGES writers check it;
// the CLI checks --patches with it before it measures the part).
inline Status check_selection(const ExportInput& in) {
  const std::vector<int>& sel = in.selection;
  for (std::size_t i = 0; i < sel.size(); ++i) {
    const std::size_t n = in.surface ? in.surface->patches.size() : 0;
    if (sel[i] < 0 || static_cast<std::size_t>(sel[i]) >= n) {
      return usage_error("patch " + std::to_string(sel[i]) + " is not in the surface (" +
                         (n > 0 ? "patches 0-" + std::to_string(n - 1) : "no patches") + ")");
    }
    if (i > 0 && sel[i] <= sel[i - 1]) {
      return usage_error("the patches to write must be ascending, each once");
    }
  }
  return ok_status();
}

enum class ExportFormat { kStep, kIges, kGlb, kGltf, kStl, kObj };
const char* to_string(ExportFormat f);

// The format of `path` from its extension (case-insensitive); kUsage error otherwise.
Result<ExportFormat> export_format_of(const std::string& path);

enum class StepSchema { kAP214, kAP242, kAP203 };
enum class StepFaces { kPatch, kSegment };          // one face per patch / per segment
enum class IgesForm { kTrimmedFaces, kBrepSolid };  // type 128 faces / MSBO solid

struct ExportOptions {
  StepSchema step_schema = StepSchema::kAP214;
  StepFaces step_faces = StepFaces::kPatch;
  bool step_pcurves = false;  // STEP: parameter-space curves of the edges too (step_iges.h)
  IgesForm iges_form = IgesForm::kTrimmedFaces;
  double tolerance_mm = 0.1;  // chordal tolerance of the tessellation (glTF, STL, OBJ)
  bool draco = true;          // glTF: KHR_draco_mesh_compression
  int draco_bits = 14;        // glTF: Draco position quantization bits
};

// gltf_buffer_path and files_of_output (every file writing a path makes) are in
// exporters/output_files.h, which the batch reads too: callers check all of them against
// the inputs and put them in one OutputSet.

// Checks before any work that every path has a known extension (kUsage) and names a
// file in an existing, writable directory that is not itself a directory (kOutput), so
// that a long reconstruction does not end in an error that was knowable at the start.
Status check_export_paths(const std::vector<std::string>& paths);

// Writes `input` to every path, each in the format of its extension, concurrently in
// three lanes: STEP; IGES (in a child process when STEP is written too: both are
// OpenCASCADE translators with process-wide state); glTF, STL and OBJ (on a thread,
// sharing one tessellation made once). Each lane writes its outputs in the order given
// and stops at its first failure; every output is complete or absent. Returns the first
// failure (STEP's, then IGES's, then the mesh formats' in path order). A mesh output whose
// tessellation would exceed kMaxTessellationTriangles fails (kUsage) before any lane
// starts. Inside an open OutputSet (core/atomic_file.h) nothing is put in place here.
Status write_exports(const std::vector<std::string>& paths, const ExportInput& input,
                     const ExportOptions& options);

}  // namespace bodyskin
