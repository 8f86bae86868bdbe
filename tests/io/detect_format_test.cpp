// detect_scan_format and read_scan: content first, the extension breaking ties.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "io/mesh_reader.h"
#include "io/scan_reader.h"
#include "io_test_util.h"

namespace bodyskin::iotest {
namespace {

const std::string kPly =
    "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float "
    "z\n"
    "end_header\n1 2 3\n";

ScanFormat detect(const TempDir& tmp, const std::string& name, const std::string& content) {
  auto r = detect_scan_format(tmp.write(name, content));
  EXPECT_TRUE(r.ok()) << name << ": " << r.error().message;
  return r.ok() ? r.value() : ScanFormat::kAuto;
}

TEST(DetectFormat, ByContentWhateverTheExtension) {
  TempDir tmp;
  EXPECT_EQ(detect(tmp, "a.xyz", kPly), ScanFormat::kPly);
  EXPECT_EQ(detect(tmp, "a.dat", binary_stl(cube_triangles())), ScanFormat::kStl);
  EXPECT_EQ(detect(tmp, "a.ply", binary_stl(cube_triangles(), "solid binary")), ScanFormat::kStl);
  EXPECT_EQ(detect(tmp, "a.txt", ascii_stl(cube_triangles())), ScanFormat::kStl);
  EXPECT_EQ(detect(tmp, "a.txt", "# made by x\n\nv 1 2 3\nv 4 5 6\n"), ScanFormat::kObj);
  EXPECT_EQ(detect(tmp, "a.stl", "o body\nv 1 2 3\n"), ScanFormat::kObj);
  EXPECT_EQ(detect(tmp, "a.obj", "1 2 3\n4 5 6\n"), ScanFormat::kText);
  EXPECT_EQ(detect(tmp, "a.ply", "1.5,2,3\n"), ScanFormat::kText);
  EXPECT_EQ(detect(tmp, "noext", "12\n1 2 3\n"), ScanFormat::kText);
  EXPECT_EQ(detect(tmp, "a.xyz", "-1 2 3\n"), ScanFormat::kText);
}

TEST(DetectFormat, ExtensionBreaksTies) {
  TempDir tmp;
  // A header line of names: text unless the extension says otherwise.
  EXPECT_EQ(detect(tmp, "a.csv", "x,y,z\n1,2,3\n"), ScanFormat::kText);
  EXPECT_EQ(detect(tmp, "a.PTS", "X Y Z\n1 2 3\n"), ScanFormat::kText);
  EXPECT_EQ(detect(tmp, "a.PLY", "x y z\n1 2 3\n"), ScanFormat::kPly);
  EXPECT_EQ(detect(tmp, "noext", "x y z\n1 2 3\n"), ScanFormat::kText);
  // Binary bytes that are neither PLY nor a size-consistent STL.
  EXPECT_EQ(detect(tmp, "broken.Stl", std::string(100, '\0')), ScanFormat::kStl);
  EXPECT_EQ(detect(tmp, "broken.ply", std::string(100, '\0')), ScanFormat::kPly);
}

TEST(DetectFormat, UnknownBinaryIsAnError) {
  TempDir tmp;
  const std::string p =
      tmp.write("blob.bin", std::string("\x01\x02\x00\x00\xff", 5) + std::string(200, '\0'));
  EXPECT_TRUE(
      IsInputError(detect_scan_format(p), p, {"byte offset 0: ", "unrecognised scan format"}));
}

TEST(DetectFormat, MissingDirectoryEmpty) {
  TempDir tmp;
  const std::string missing = tmp.path("missing.ply");
  EXPECT_TRUE(IsInputError(detect_scan_format(missing), missing,
                           {"cannot open", "No such file or directory"}));
  EXPECT_TRUE(
      IsInputError(read_scan(missing), missing, {"cannot open", "No such file or directory"}));
  const std::string dir = tmp.path("folder.ply");
  ASSERT_EQ(::mkdir(dir.c_str(), 0755), 0);
  EXPECT_TRUE(IsInputError(read_scan(dir), dir, {"is a directory"}));
  EXPECT_TRUE(IsInputError(read_ply(dir), dir, {"is a directory"}));
  const std::string empty = tmp.write("empty.stl", "");
  EXPECT_TRUE(IsInputError(read_scan(empty), empty, {"file is empty"}));
  EXPECT_TRUE(IsInputError(read_stl_points(empty), empty, {"file is empty"}));
  EXPECT_TRUE(IsInputError(read_obj_points(empty), empty, {"file is empty"}));
}

TEST(DetectFormat, UnreadableFile) {
  if (::geteuid() == 0) GTEST_SKIP() << "root reads every file";
  TempDir tmp;
  const std::string p = tmp.write("locked.xyz", "1 2 3\n");
  ASSERT_EQ(::chmod(p.c_str(), 0), 0);
  EXPECT_TRUE(IsInputError(read_scan(p), p, {"cannot open", "Permission denied"}));
}

TEST(ReadScan, DispatchesToEachReader) {
  TempDir tmp;
  auto ply = read_scan(tmp.write("s.ply", kPly));
  ASSERT_TRUE(ply.ok()) << ply.error().message;
  EXPECT_EQ(ply->positions[0], Eigen::Vector3d(1, 2, 3));
  auto text = read_scan(tmp.write("s.csv", "x,y,z,intensity\n1,2,3,0.5\n"));
  ASSERT_TRUE(text.ok()) << text.error().message;
  EXPECT_EQ(text->intensity[0], 0.5f);
  auto obj = read_scan(tmp.write("s.obj", "v 1 2 3\nv 4 5 6\nf 1 2 1\n"));
  ASSERT_TRUE(obj.ok()) << obj.error().message;
  EXPECT_EQ(obj->size(), 2u);
  auto stl = read_scan(tmp.write("s.stl", binary_stl(cube_triangles())));
  ASSERT_TRUE(stl.ok()) << stl.error().message;
  EXPECT_EQ(stl->size(), 8u);
  // An explicit format skips detection.
  auto forced = read_scan(tmp.write("s.dat", "1 2 3\n"), ScanFormat::kText);
  ASSERT_TRUE(forced.ok()) << forced.error().message;
  const std::string wrong = tmp.write("s2.dat", "1 2 3\n");
  EXPECT_TRUE(
      IsInputError(read_scan(wrong, ScanFormat::kPly), wrong, {"line 1: ", "not a PLY file"}));
}

TEST(ReadScan, FormatNames) {
  EXPECT_STREQ(to_string(ScanFormat::kAuto), "auto");
  EXPECT_STREQ(to_string(ScanFormat::kPly), "ply");
  EXPECT_STREQ(to_string(ScanFormat::kText), "text");
  EXPECT_STREQ(to_string(ScanFormat::kObj), "obj");
  EXPECT_STREQ(to_string(ScanFormat::kStl), "stl");
}

}  // namespace
}  // namespace bodyskin::iotest

namespace bodyskin::iotest {
namespace {

// Every prefix and many single-byte corruptions of valid files: each read either
// succeeds or fails with kInput, never crashes or throws.
TEST(ReadScanRobustness, TruncatedAndCorruptedFilesNeverCrash) {
  TempDir tmp;
  Bytes ply;
  ply.raw(
      "ply\nformat binary_little_endian 1.0\nelement face 2\nproperty list uchar int idx\n"
      "element vertex 3\nproperty float x\nproperty float y\nproperty float z\nproperty uchar "
      "quality\n"
      "end_header\n");
  ply.put(std::uint8_t{3}).put(0).put(1).put(2).put(std::uint8_t{1}).put(7);
  for (int i = 0; i < 3; ++i)
    ply.put(static_cast<float>(i)).put(2.0f).put(3.0f).put(std::uint8_t{9});
  const std::vector<std::pair<std::string, std::string>> samples = {
      {"s.ply", ply.str()},
      {"a.ply",
       "ply\nformat ascii 1.0\nelement vertex 2\nproperty double x\nproperty double y\n"
       "property double z\nproperty list uchar int l\nend_header\n1 2 3 2 5 6\n4 5 6 0\n"},
      {"s.csv", "x,y,z,intensity\n1,2,3,0.5\n4,5,6,0.25\n"},
      {"s.pts", "2\n1 2 3 4 5 6 7\n1 2 3 4 5 6 7\n"},
      {"s.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1\nf -1 -2 -3\n"},
      {"b.stl", binary_stl(cube_triangles(), "solid x")},
      {"a.stl", ascii_stl({cube_triangles()[0], cube_triangles()[1]})},
  };
  std::mt19937 rng(42);
  int reads = 0;
  for (const auto& sample : samples) {
    const std::string& name = sample.first;  // clang 14: a lambda cannot capture a binding
    const std::string& content = sample.second;
    auto check = [&](const std::string& bytes) {
      // A new name each time: rewriting one file in place waits for its writeback.
      const std::string p = tmp.write(std::to_string(reads) + "_" + name, bytes);
      auto r = read_scan(p);
      if (!r.ok()) {
        ASSERT_EQ(r.error().code, ExitCode::kInput) << r.error().message;
      }
      auto m = read_mesh(p);
      if (!m.ok()) {
        ASSERT_EQ(m.error().code, ExitCode::kInput) << m.error().message;
      } else {
        for (const auto& t : m->triangles) {
          for (int k : t) ASSERT_TRUE(k >= 0 && static_cast<std::size_t>(k) < m->vertices.size());
        }
      }
      std::filesystem::remove(p);
      ++reads;
    };
    for (std::size_t len = 0; len <= content.size(); ++len) check(content.substr(0, len));
    std::uniform_int_distribution<std::size_t> pos(0, content.size() - 1);
    std::uniform_int_distribution<int> byte(0, 255);
    for (int k = 0; k < 200; ++k) {
      std::string c = content;
      c[pos(rng)] = static_cast<char>(byte(rng));
      check(c);
    }
  }
  EXPECT_GT(reads, 1000);
}

}  // namespace
}  // namespace bodyskin::iotest
