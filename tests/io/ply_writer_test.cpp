// write_ply -> read_ply round trips in all three encodings, exactly.
#include "io/ply_writer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "io/scan_reader.h"
#include "io_test_util.h"

namespace bodyskin::iotest {
namespace {

const PlyEncoding kEncodings[] = {PlyEncoding::kBinaryLittleEndian, PlyEncoding::kBinaryBigEndian,
                                  PlyEncoding::kAscii};

std::string slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// Awkward doubles: shortest text must still round-trip them.
PointCloud awkward_cloud() {
  PointCloud c;
  const double lo = std::numeric_limits<double>::denorm_min();
  const double hi = std::numeric_limits<double>::max();
  c.positions = {{0.1, 0.2, 0.30000000000000004},
                 {-0.0, 1e-300, -1e300},
                 {lo, hi, -hi},
                 {1.0 / 3.0, 2.0 / 3.0, 123456789.123456789},
                 {5e-324, 1.7976931348623157e308, -2.2250738585072014e-308}};
  c.intensity = {0.1f, std::numeric_limits<float>::denorm_min(), std::numeric_limits<float>::max(),
                 -0.0f, 1.0f / 3.0f};
  return c;
}

TEST(PlyWriter, RoundTripsEveryEncodingExactly) {
  TempDir tmp;
  const PointCloud random = random_cloud(5000, true);
  for (PlyEncoding e : kEncodings) {
    for (const PointCloud* want : {&random, static_cast<const PointCloud*>(nullptr)}) {
      const PointCloud c = want ? *want : awkward_cloud();
      SCOPED_TRACE(static_cast<int>(e));
      const std::string p = tmp.path("out.ply");
      Status st = write_ply(p, c, e);
      ASSERT_TRUE(st.ok()) << st.error().message;
      auto r = read_ply(p);
      ASSERT_TRUE(r.ok()) << r.error().message;
      expect_same_cloud(r.value(), c);
      if (!want) {
        EXPECT_TRUE(std::signbit(r->positions[1].x()));
      }
    }
  }
}

TEST(PlyWriter, WithoutIntensity) {
  TempDir tmp;
  const PointCloud c = random_cloud(100, false);
  for (PlyEncoding e : kEncodings) {
    const std::string p = tmp.path("noint.ply");
    ASSERT_TRUE(write_ply(p, c, e).ok());
    const std::string text = slurp(p);
    EXPECT_EQ(text.find("intensity"), std::string::npos);
    auto r = read_ply(p);
    ASSERT_TRUE(r.ok()) << r.error().message;
    expect_same_cloud(r.value(), c);
    EXPECT_FALSE(r->has_intensity());
  }
}

TEST(PlyWriter, HeaderAndSize) {
  TempDir tmp;
  const PointCloud c = random_cloud(10, true);
  const std::string p = tmp.path("h.ply");
  ASSERT_TRUE(write_ply(p, c).ok());
  const std::string text = slurp(p);
  const std::string header =
      "ply\nformat binary_little_endian 1.0\ncomment written by bodyskin\nelement vertex 10\n"
      "property double x\nproperty double y\nproperty double z\nproperty float "
      "intensity\nend_header\n";
  ASSERT_GE(text.size(), header.size());
  EXPECT_EQ(text.substr(0, header.size()), header);
  EXPECT_EQ(text.size(), header.size() + 10 * 28);

  ASSERT_TRUE(write_ply(p, c, PlyEncoding::kBinaryBigEndian).ok());
  EXPECT_EQ(slurp(p).substr(0, 33), "ply\nformat binary_big_endian 1.0\n");
  ASSERT_TRUE(write_ply(p, c, PlyEncoding::kAscii).ok());
  EXPECT_EQ(slurp(p).substr(0, 21), "ply\nformat ascii 1.0\n");
}

TEST(PlyWriter, MissingDirectoryIsAnOutputErrorAndLeavesNothing) {
  TempDir tmp;
  const std::string p = tmp.path("no/such/dir/out.ply");
  Status st = write_ply(p, random_cloud(3, false));
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().code, ExitCode::kOutput);
  EXPECT_NE(st.error().message.find("out.ply"), std::string::npos) << st.error().message;
  EXPECT_FALSE(std::filesystem::exists(p));
}

TEST(PlyWriter, OverwritesAtomicallyAndLeavesNoTemporaryFiles) {
  TempDir tmp;
  const std::string p = tmp.path("scan.ply");
  ASSERT_TRUE(write_ply(p, random_cloud(5, false)).ok());
  ASSERT_TRUE(write_ply(p, random_cloud(7, true)).ok());
  auto r = read_ply(p);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->size(), 7u);
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(tmp.dir())) {
    (void)entry;
    ++files;
  }
  EXPECT_EQ(files, 1);
}

TEST(PlyWriter, MismatchedIntensityIsAnInternalError) {
  TempDir tmp;
  PointCloud c = random_cloud(5, true);
  c.intensity.pop_back();
  const std::string p = tmp.path("bad.ply");
  Status st = write_ply(p, c);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().code, ExitCode::kInternal);
  EXPECT_FALSE(std::filesystem::exists(p));
}

TEST(PlyWriter, LargeCloudSpansSeveralFlushes) {
  TempDir tmp;
  const PointCloud c = random_cloud(100000, true, 9);
  for (PlyEncoding e : kEncodings) {
    const std::string p = tmp.path("big.ply");
    ASSERT_TRUE(write_ply(p, c, e).ok());
    auto r = read_ply(p);
    ASSERT_TRUE(r.ok()) << r.error().message;
    expect_same_cloud(r.value(), c);
  }
}

}  // namespace
}  // namespace bodyskin::iotest
