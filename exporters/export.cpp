#include "exporters/export.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <optional>
#include <thread>

#include "core/child_job.h"
#include "exporters/gltf/gltf_export.h"
#include "exporters/mesh/mesh_export.h"
#include "exporters/step_iges/step_iges.h"
#include "tessellate/tessellate.h"

namespace bodyskin {

const char* to_string(ExportFormat f) {
  switch (f) {
    case ExportFormat::kStep:
      return "STEP";
    case ExportFormat::kIges:
      return "IGES";
    case ExportFormat::kGlb:
      return "GLB";
    case ExportFormat::kGltf:
      return "glTF";
    case ExportFormat::kStl:
      return "STL";
    case ExportFormat::kObj:
      return "OBJ";
  }
  return "?";
}

Result<ExportFormat> export_format_of(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".step" || ext == ".stp") return ExportFormat::kStep;
  if (ext == ".iges" || ext == ".igs") return ExportFormat::kIges;
  if (ext == ".glb") return ExportFormat::kGlb;
  if (ext == ".gltf") return ExportFormat::kGltf;
  if (ext == ".stl") return ExportFormat::kStl;
  if (ext == ".obj") return ExportFormat::kObj;
  return usage_error(path + ": unknown output format '" + ext +
                     "' (expected .step .stp .iges .igs .glb .gltf .stl .obj)");
}

Status check_export_paths(const std::vector<std::string>& paths) {
  for (const std::string& path : paths) {
    auto format = export_format_of(path);
    BODYSKIN_TRY(format);
  }
  for (const std::string& path : paths) {
    const std::filesystem::path p(path);
    std::error_code ec;
    if (std::filesystem::is_directory(p, ec)) {
      return Error{ExitCode::kOutput, path + ": is a directory"};
    }
    const std::filesystem::path dir = p.has_parent_path() ? p.parent_path() : ".";
    if (!std::filesystem::is_directory(dir, ec)) {
      return Error{ExitCode::kOutput, path + ": no such directory: " + dir.string()};
    }
    if (::access(dir.c_str(), W_OK) != 0) {
      return Error{ExitCode::kOutput, path + ": directory not writable: " + dir.string()};
    }
  }
  return ok_status();
}

namespace {

bool is_mesh_format(ExportFormat f) {
  return f == ExportFormat::kGlb || f == ExportFormat::kGltf || f == ExportFormat::kStl ||
         f == ExportFormat::kObj;
}

struct Output {
  std::string path;
  ExportFormat format;
  Status status = ok_status();
};

// The outputs of `paths` in the order given; the first unknown extension is the error.
Status parse_outputs(const std::vector<std::string>& paths, std::vector<Output>& outs) {
  for (const std::string& path : paths) {
    auto format = export_format_of(path);
    BODYSKIN_TRY(format);
    outs.push_back({path, *format});
  }
  return ok_status();
}

// The triangle budget, checked once if any output is a mesh format.
Status check_mesh_budget(const std::vector<Output>& outs, const ExportInput& input,
                         const ExportOptions& options) {
  for (const Output& o : outs) {
    if (!is_mesh_format(o.format)) continue;
    BODYSKIN_RETURN_IF_ERROR(check_triangle_budget(*input.surface, options.tolerance_mm));
    break;
  }
  return ok_status();
}

// What the lanes of write_exports share: the outputs, each with its status (the mesh
// lane's), and the CAD writer of STEP and IGES.
struct Lanes {
  Lanes(std::vector<Output> o, const ExportInput& in, const ExportOptions& opts)
      : outs(std::move(o)), input(in), options(opts), cad(in) {
    for (const Output& x : outs) {
      step |= x.format == ExportFormat::kStep;
      iges |= x.format == ExportFormat::kIges;
    }
  }

  std::vector<Output> outs;
  const ExportInput& input;
  const ExportOptions& options;
  CadWriter cad;
  bool step = false, iges = false;  // any output of the format
};

Status write_iges_outputs(Lanes& lanes) {
  for (Output& o : lanes.outs) {
    if (o.format != ExportFormat::kIges) continue;
    Status s = lanes.cad.write_iges(o.path, lanes.options.iges_form);
    if (!s.ok()) return s;
  }
  return ok_status();
}

std::vector<std::string> iges_paths(const std::vector<Output>& outs) {
  std::vector<std::string> paths;
  for (const Output& o : outs) {
    if (o.format == ExportFormat::kIges) paths.push_back(o.path);
  }
  return paths;
}

void write_mesh_outputs(Lanes& lanes) {
  const ExportInput& input = lanes.input;
  const ExportOptions& options = lanes.options;
  std::optional<Tessellation> tess;
  for (Output& o : lanes.outs) {
    if (!is_mesh_format(o.format)) continue;
    if (!tess) {
      tess = tessellate_adaptive(*input.surface, options.tolerance_mm, /*uvs=*/false);
      if (!input.selection.empty()) tess = keep_patches(*tess, input.selection);
    }
    switch (o.format) {
      case ExportFormat::kGlb:
      case ExportFormat::kGltf:
        o.status = write_gltf(
            o.path, *tess, *input.surface, input,
            GltfOptions{o.format == ExportFormat::kGlb, options.draco, options.draco_bits});
        break;
      case ExportFormat::kStl:
        o.status = write_stl(o.path, *tess, input.product_name);
        break;
      default:
        o.status = write_obj(o.path, *tess, *input.surface);
        break;
    }
    if (!o.status.ok()) break;
  }
}

// The mesh lane's thread: its failures go into the outputs' statuses.
void run_mesh_lane(Lanes& lanes) {
  try {
    write_mesh_outputs(lanes);
  } catch (const std::exception& e) {  // e.g. bad_alloc: reported, not terminate()
    for (Output& o : lanes.outs) {
      if (is_mesh_format(o.format) && o.status.ok()) {
        o.status = Error{ExitCode::kInternal, o.path + ": " + e.what()};
        break;
      }
    }
  }
}

Status write_step_outputs(Lanes& lanes) {
  const ExportOptions& options = lanes.options;
  Status cad_status = ok_status();
  try {
    for (Output& o : lanes.outs) {
      if (o.format != ExportFormat::kStep) continue;
      cad_status = lanes.cad.write_step(o.path, options.step_schema, options.step_faces,
                                        options.step_pcurves);
      if (!cad_status.ok()) break;
    }
  } catch (const std::exception& e) {  // the mesh lane must be joined, not terminate()d
    cad_status = Error{ExitCode::kInternal, std::string("STEP: ") + e.what()};
  }
  return cad_status;
}

// The first failure: STEP's, then IGES', then the mesh formats' (the lanes all ran to their end).
Status first_failure(const Status& cad_status, const Status& iges_status,
                     const std::vector<Output>& outs) {
  if (!cad_status.ok()) return cad_status;
  if (!iges_status.ok()) return iges_status;
  for (const Output& o : outs) {
    if (!o.status.ok()) return o.status;
  }
  return ok_status();
}

}  // namespace

Status write_exports(const std::vector<std::string>& paths, const ExportInput& input,
                     const ExportOptions& options) {
  BODYSKIN_RETURN_IF_ERROR(check_selection(input));
  std::vector<Output> outs;
  BODYSKIN_RETURN_IF_ERROR(parse_outputs(paths, outs));
  // A tolerance too fine for the surface fails here, before any lane starts.
  BODYSKIN_RETURN_IF_ERROR(check_mesh_budget(outs, input, options));
  // Three lanes, each in the order given: STEP here; IGES in a child process when STEP
  // is written too (else here); glTF, STL and OBJ on a thread, from one tessellation.
  // The B-rep that STEP (per-patch faces) and IGES share is built before the fork.
  Lanes lanes(std::move(outs), input, options);
  std::optional<ChildJob> iges_child;
  if (lanes.step && lanes.iges) {
    Status built = lanes.cad.prepare(options.step_faces);
    if (!built.ok()) return built;
    iges_child.emplace([&lanes] { return write_iges_outputs(lanes); }, iges_paths(lanes.outs));
  }
  // After the fork: the child has no threads but its own.
  std::thread mesh_lane([&lanes] { run_mesh_lane(lanes); });

  const Status cad_status = write_step_outputs(lanes);
  Status iges_status = ok_status();
  if (iges_child) {
    iges_status = iges_child->wait();
  } else if (lanes.iges && cad_status.ok()) {
    iges_status = write_iges_outputs(lanes);
  }
  mesh_lane.join();
  return first_failure(cad_status, iges_status, lanes.outs);
}

}  // namespace bodyskin
