// Replays every seed (tests/fuzz/corpus/<target>/) and every crash the fuzzers
// found (tests/fuzz/regressions/<target>/) through the fuzz targets' own bodies.
// A regression fails this test by crashing it, or, in the sanitizer build
// (tools/run-sanitizers.sh), by the sanitizer's report.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz_targets.h"

namespace bodyskin::fuzz {
namespace {

namespace fs = std::filesystem;

std::vector<std::uint8_t> bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::size_t replay(const Target& t, const fs::path& dir) {
  std::size_t n = 0;
  if (!fs::is_directory(dir)) return n;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (!e.is_regular_file() || e.path().filename() == "README.md") continue;
    SCOPED_TRACE(e.path().string());
    const std::vector<std::uint8_t> b = bytes_of(e.path());
    t.run(b.data(), b.size());
    ++n;
  }
  return n;
}

class FuzzReplay : public ::testing::TestWithParam<Target> {};

TEST_P(FuzzReplay, SeedsAndRegressionsRunClean) {
  const Target& t = GetParam();
  const fs::path root = BODYSKIN_FUZZ_DIR;
  const std::size_t seeds = replay(t, root / "corpus" / t.name);
  replay(t, root / "regressions" / t.name);
  // A target whose seed folder went missing would replay nothing and pass.
  EXPECT_GT(seeds, 0u) << "no seeds in " << (root / "corpus" / t.name);
}

INSTANTIATE_TEST_SUITE_P(Targets, FuzzReplay, ::testing::ValuesIn(targets()),
                         [](const ::testing::TestParamInfo<Target>& i) { return i.param.name; });

}  // namespace
}  // namespace bodyskin::fuzz
