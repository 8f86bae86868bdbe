#include "exporters/export.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <optional>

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
    if (!format.ok()) return format.error();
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

Status write_exports(const std::vector<std::string>& paths, const ExportInput& input,
                     const ExportOptions& options, const ExportCallback& on_output) {
  // Shared by the formats that need them, made on first use: the B-rep by STEP and IGES,
  // the tessellation by glTF, STL and OBJ.
  CadWriter cad(input);
  std::optional<Tessellation> tess;
  const auto mesh = [&]() -> const Tessellation& {
    if (!tess) tess = tessellate_adaptive(*input.surface, options.tolerance_mm);
    return *tess;
  };
  for (const std::string& path : paths) {
    auto format = export_format_of(path);
    if (!format.ok()) return format.error();
    if (on_output) on_output(path, false);
    Status s = ok_status();
    switch (*format) {
      case ExportFormat::kStep:
        s = cad.write_step(path, options.step_schema, options.step_faces);
        break;
      case ExportFormat::kIges:
        s = cad.write_iges(path, options.iges_form);
        break;
      case ExportFormat::kGlb:
      case ExportFormat::kGltf:
        s = write_gltf(path, mesh(), *input.surface, input, *format == ExportFormat::kGlb,
                       options.draco, options.draco_bits);
        break;
      case ExportFormat::kStl:
        s = write_stl(path, mesh(), input.product_name);
        break;
      case ExportFormat::kObj:
        s = write_obj(path, mesh(), *input.surface);
        break;
    }
    if (!s.ok()) return s;
    if (on_output) on_output(path, true);
  }
  return ok_status();
}

}  // namespace bodyskin
