// The fuzz targets' bodies, one per reader plus one through the whole pipeline.
// Each takes the bytes of one file and returns normally whatever they hold: a
// reader error is an expected outcome, a crash or a sanitizer report is a bug.
// The libFuzzer mains (fuzz_main_*.cpp) and the regression test
// (fuzz_regression_test.cpp) call the same functions, so a crash input replays
// in the normal test suite.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace bodyskin::fuzz {

void ply(const std::uint8_t* data, std::size_t size);
void pcd(const std::uint8_t* data, std::size_t size);  // read_pcd (LZF through liblzf)
void text(const std::uint8_t* data, std::size_t size);
void obj(const std::uint8_t* data, std::size_t size);  // read_obj_points and read_mesh
void stl(const std::uint8_t* data, std::size_t size);  // read_stl_points and read_mesh
// read_scan (format detected from the bytes) -> reconstruct, when the scan is
// small enough to run in well under a second (kMaxReconstructPoints).
void reconstruct(const std::uint8_t* data, std::size_t size);
// A batch manifest (CSV): parse_manifest, then assign_ids.
void manifest(const std::uint8_t* data, std::size_t size);

// A file name or other user string, any bytes (issue 11, 10): its JSON text (dump_json)
// must be valid UTF-8 that nlohmann writes, and read back to the same bytes.
void names(const std::uint8_t* data, std::size_t size);
// An option value as typed (issue 11, 11): the check every float option takes
// (cli/cli_util.h, finite_number) must let no NaN or infinity through.
void option_value(const std::uint8_t* data, std::size_t size);

struct Target {
  const char* name;  // also the folder under tests/fuzz/corpus and tests/fuzz/regressions
  void (*run)(const std::uint8_t*, std::size_t);
};
const std::vector<Target>& targets();

}  // namespace bodyskin::fuzz
