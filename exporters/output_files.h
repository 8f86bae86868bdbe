// The files one output path consists of: the path itself and, for a .gltf, its buffer
// "<stem>.bin" beside it (gltf_export.cpp names it so). One rule for the exporter, which
// writes them, and for the batch, which removes, checks and skips them.
#pragma once

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <string>
#include <vector>

namespace bodyskin {

// The .bin buffer of a .gltf output (any directory, a name as well as a path).
inline std::string gltf_buffer_path(const std::string& gltf_path) {
  const std::filesystem::path p(gltf_path);
  return (p.parent_path() / (p.stem().string() + ".bin")).string();
}

// `path` first, then its sidecars (extension compared case-insensitively, as the
// exporters pick the format).
inline std::vector<std::string> files_of_output(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".gltf") return {path, gltf_buffer_path(path)};
  return {path};
}

}  // namespace bodyskin
