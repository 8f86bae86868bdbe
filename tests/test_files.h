// Scratch folders and file helpers shared by the tests that write files.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace bodyskin::test {

// A fresh, empty folder "<tmp>/bodyskin_<name>_<pid>".
inline std::filesystem::path scratch_dir(const std::string& name) {
  std::filesystem::path d = std::filesystem::temp_directory_path() /
                            ("bodyskin_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

inline std::size_t files_in(const std::filesystem::path& d) {
  return static_cast<std::size_t>(
      std::distance(std::filesystem::directory_iterator(d), std::filesystem::directory_iterator()));
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace bodyskin::test
