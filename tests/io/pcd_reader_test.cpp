// read_pcd: ascii, binary and binary_compressed (written here with liblzf's lzf_compress)
// read alike; field types, COUNT > 1 and padding fields skipped; rgb ignored; NaN points
// of organized clouds dropped; two files PCL wrote; each malformed input with its message.
#include <gtest/gtest.h>
#include <lzf.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "io/scan_reader.h"
#include "io_test_util.h"

namespace bodyskin::iotest {
namespace {

struct PcdField {
  std::string name;
  char type = 'F';
  int size = 4;
  int count = 1;
};

enum class Data { kAscii, kBinary, kCompressed };
const Data kAllData[] = {Data::kAscii, Data::kBinary, Data::kCompressed};

const char* data_name(Data d) {
  switch (d) {
    case Data::kAscii:
      return "ascii";
    case Data::kBinary:
      return "binary";
    case Data::kCompressed:
      return "binary_compressed";
  }
  return "";
}

std::string header(const std::vector<PcdField>& fields, std::size_t width, std::size_t height,
                   Data d) {
  std::string names, sizes, types, counts;
  for (const PcdField& f : fields) {
    names += " " + f.name;
    sizes += " " + std::to_string(f.size);
    types += std::string(" ") + f.type;
    counts += " " + std::to_string(f.count);
  }
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS" + names + "\nSIZE" +
         sizes + "\nTYPE" + types + "\nCOUNT" + counts + "\nWIDTH " + std::to_string(width) +
         "\nHEIGHT " + std::to_string(height) + "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
         std::to_string(width * height) + "\nDATA " + data_name(d) + "\n";
}

// One value as a field of that type stores it, appended in binary (little-endian).
void put(Bytes& b, const PcdField& f, double v) {
  if (f.type == 'F') {
    if (f.size == 4)
      b.put(static_cast<float>(v));
    else
      b.put(v);
  } else if (f.type == 'I') {
    if (f.size == 1) b.put(static_cast<std::int8_t>(v));
    if (f.size == 2) b.put(static_cast<std::int16_t>(v));
    if (f.size == 4) b.put(static_cast<std::int32_t>(v));
    if (f.size == 8) b.put(static_cast<std::int64_t>(v));
  } else {
    if (f.size == 1) b.put(static_cast<std::uint8_t>(v));
    if (f.size == 2) b.put(static_cast<std::uint16_t>(v));
    if (f.size == 4) b.put(static_cast<std::uint32_t>(v));
    if (f.size == 8) b.put(static_cast<std::uint64_t>(v));
  }
}

std::string text(const PcdField& f, double v) {
  if (std::isnan(v)) return "nan";
  if (f.type == 'F') return f.size == 4 ? g9(static_cast<float>(v)) : g17(v);
  return std::to_string(static_cast<long long>(v));
}

// LZF of `raw`, with PCL's two uint32 sizes in front.
std::string compressed(const std::string& raw) {
  std::string out(raw.size() + raw.size() / 16 + 64, '\0');
  const unsigned n = lzf_compress(raw.data(), static_cast<unsigned>(raw.size()), out.data(),
                                  static_cast<unsigned>(out.size()));
  EXPECT_GT(n, 0u);
  out.resize(n);
  return Bytes()
      .put(static_cast<std::uint32_t>(n))
      .put(static_cast<std::uint32_t>(raw.size()))
      .raw(out)
      .str();
}

// A PCD file: rows[i][c] is the value of column c (fields expanded by COUNT) of point i.
std::string pcd(const std::vector<PcdField>& fields, const std::vector<std::vector<double>>& rows,
                Data d, std::size_t height = 1) {
  std::string s = header(fields, rows.size() / height, height, d);
  if (d == Data::kAscii) {
    for (const auto& row : rows) {
      std::size_t c = 0;
      std::string line;
      for (const PcdField& f : fields) {
        for (int k = 0; k < f.count; ++k, ++c) line += (c ? " " : "") + text(f, row[c]);
      }
      s += line + "\n";
    }
    return s;
  }
  if (d == Data::kBinary) {
    Bytes b;
    for (const auto& row : rows) {
      std::size_t c = 0;
      for (const PcdField& f : fields) {
        for (int k = 0; k < f.count; ++k) put(b, f, row[c++]);
      }
    }
    return s + b.str();
  }
  // binary_compressed: field by field over all points; "_" padding not stored (as PCL).
  Bytes b;
  std::size_t first = 0;
  for (const PcdField& f : fields) {
    if (f.name != "_") {
      for (const auto& row : rows) {
        for (int k = 0; k < f.count; ++k) put(b, f, row[first + k]);
      }
    }
    first += f.count;
  }
  return s + compressed(b.str());
}

const std::vector<PcdField> kXyzi = {{"x"}, {"y"}, {"z"}, {"intensity"}};

std::vector<std::vector<double>> rows_of(const PointCloud& c) {
  std::vector<std::vector<double>> rows;
  for (std::size_t i = 0; i < c.size(); ++i) {
    rows.push_back({c.positions[i].x(), c.positions[i].y(), c.positions[i].z(),
                    c.has_intensity() ? c.intensity[i] : 0.0});
  }
  return rows;
}

// The cloud as float fields hold it.
PointCloud as_floats(PointCloud c) {
  for (auto& p : c.positions) {
    p = Eigen::Vector3d(static_cast<float>(p.x()), static_cast<float>(p.y()),
                        static_cast<float>(p.z()));
  }
  return c;
}

std::string ext(Data d) { return std::string(data_name(d)) + ".pcd"; }

TEST(PcdReader, AsciiBinaryAndCompressedGiveTheSameCloud) {
  TempDir tmp;
  const PointCloud want = as_floats(random_cloud(3000, true));
  for (Data d : kAllData) {
    SCOPED_TRACE(data_name(d));
    const std::string p = tmp.write(ext(d), pcd(kXyzi, rows_of(want), d));
    PcdStats stats;
    auto r = read_pcd(p, &stats);
    ASSERT_TRUE(r.ok()) << r.error().message;
    expect_same_cloud(*r, want);
    EXPECT_EQ(stats.data, data_name(d));
    EXPECT_EQ(stats.points_in_file, 3000u);
    EXPECT_EQ(stats.non_finite, 0u);
  }
}

TEST(PcdReader, DoubleCoordinatesRoundTripExactly) {
  TempDir tmp;
  const PointCloud want = random_cloud(200, true);
  const std::vector<PcdField> fields = {{"x", 'F', 8}, {"y", 'F', 8}, {"z", 'F', 8}, {"intensity"}};
  for (Data d : kAllData) {
    SCOPED_TRACE(data_name(d));
    auto r = read_pcd(tmp.write(ext(d), pcd(fields, rows_of(want), d)));
    ASSERT_TRUE(r.ok()) << r.error().message;
    expect_same_cloud(*r, want);
  }
}

TEST(PcdReader, EveryFieldTypeForCoordinatesAndIntensity) {
  TempDir tmp;
  const std::vector<std::vector<double>> rows = {{-5, 7, 300, 1000}, {12, 250, -2, 65535}};
  for (const char* t : {"I1", "I2", "I4", "I8", "U1", "U2", "U4", "U8", "F4", "F8"}) {
    const char type = t[0];
    const int size = t[1] - '0';
    SCOPED_TRACE(t);
    // x has the type under test; y, z, intensity fixed (U1 holds 7, 250; I2 holds 300, -2).
    const std::vector<PcdField> fields = {
        {"x", type, size}, {"y", 'U', 1}, {"z", 'I', 2}, {"intensity", 'U', 2}};
    std::vector<std::vector<double>> want = rows;
    if (type == 'U') {
      for (auto& r : want) r[0] = std::fabs(r[0]);
    }
    for (Data d : kAllData) {
      SCOPED_TRACE(data_name(d));
      auto r = read_pcd(tmp.write(ext(d), pcd(fields, want, d)));
      ASSERT_TRUE(r.ok()) << r.error().message;
      ASSERT_EQ(r->size(), 2u);
      for (std::size_t i = 0; i < 2; ++i) {
        EXPECT_EQ(r->positions[i], Eigen::Vector3d(want[i][0], want[i][1], want[i][2]));
        EXPECT_EQ(r->intensity[i], static_cast<float>(want[i][3]));
      }
    }
  }
}

TEST(PcdReader, IntensityAliasesAndNoIntensity) {
  TempDir tmp;
  const std::vector<std::vector<double>> rows = {{1, 2, 3, 0.5}};
  for (const char* name : {"intensity", "confidence", "scalar_intensity", "quality"}) {
    SCOPED_TRACE(name);
    auto r = read_pcd(tmp.write("a.pcd", pcd({{"x"}, {"y"}, {"z"}, {name}}, rows, Data::kBinary)));
    ASSERT_TRUE(r.ok()) << r.error().message;
    ASSERT_TRUE(r->has_intensity());
    EXPECT_EQ(r->intensity[0], 0.5f);
  }
  auto r = read_pcd(
      tmp.write("b.pcd", pcd({{"x"}, {"y"}, {"z"}, {"label", 'U', 4}}, rows, Data::kBinary)));
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_FALSE(r->has_intensity());
}

// PointXYZRGB: rgb is a float whose bits are 0x00RRGGBB; PointXYZRGBA: rgba as U4. Colour is
// not intensity: the reader keeps none.
TEST(PcdReader, RgbAndRgbaAreIgnored) {
  TempDir tmp;
  const double packed = std::bit_cast<float>(std::uint32_t{0x00ff8040});
  for (const PcdField& colour : {PcdField{"rgb", 'F', 4}, PcdField{"rgba", 'U', 4}}) {
    SCOPED_TRACE(colour.name);
    const double v = colour.type == 'F' ? packed : 0xff00ff80u;
    for (Data d : kAllData) {
      SCOPED_TRACE(data_name(d));
      auto r = read_pcd(
          tmp.write(ext(d), pcd({{"x"}, {"y"}, {"z"}, colour}, {{1, 2, 3, v}, {4, 5, 6, v}}, d)));
      ASSERT_TRUE(r.ok()) << r.error().message;
      EXPECT_FALSE(r->has_intensity());
      ASSERT_EQ(r->size(), 2u);
      EXPECT_EQ(r->positions[1], Eigen::Vector3d(4, 5, 6));
    }
  }
}

// A depth camera's organized cloud: WIDTH x HEIGHT pixels, NaN where there was no return.
TEST(PcdReader, OrganizedCloudDropsNanPointsAndCountsThem) {
  TempDir tmp;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::vector<double>> rows;
  PointCloud want;
  for (int v = 0; v < 3; ++v) {
    for (int u = 0; u < 4; ++u) {
      const bool hole = (u + v) % 3 == 0;
      const double z = 1000 + 10 * u + v;
      rows.push_back({hole ? nan : u * 1.5, hole ? nan : v * 2.5, hole ? nan : z, u + v * 4.0});
      if (!hole) {
        want.positions.emplace_back(u * 1.5, v * 2.5, z);
        want.intensity.push_back(static_cast<float>(u + v * 4));
      }
    }
  }
  for (Data d : kAllData) {
    SCOPED_TRACE(data_name(d));
    PcdStats stats;
    auto r = read_pcd(tmp.write(ext(d), pcd(kXyzi, rows, d, 3)), &stats);
    ASSERT_TRUE(r.ok()) << r.error().message;
    expect_same_cloud(*r, want);
    EXPECT_EQ(stats.width, 4u);
    EXPECT_EQ(stats.height, 3u);
    EXPECT_EQ(stats.points_in_file, 12u);
    EXPECT_EQ(stats.non_finite, 4u);  // (0,0) (2,1) (1,2) (3,0)
  }
}

// Descriptors (COUNT 33), normals (COUNT 3) and PCL's "_" padding around x y z.
TEST(PcdReader, CountAboveOneAndPaddingFieldsAreSkipped) {
  TempDir tmp;
  const std::vector<PcdField> fields = {
      {"fpfh", 'F', 4, 33},  {"x"}, {"_", 'U', 1, 4},      {"y", 'F', 8},
      {"normal", 'F', 4, 3}, {"z"}, {"intensity", 'U', 1}, {"_", 'U', 1, 3}};
  std::vector<std::vector<double>> rows;
  for (int i = 0; i < 5; ++i) {
    std::vector<double> row;
    for (int k = 0; k < 33; ++k) row.push_back(k * 0.25 + i);
    row.push_back(10.0 + i);                          // x
    for (int k = 0; k < 4; ++k) row.push_back(0xab);  // _
    row.push_back(20.0 + i);                          // y
    for (int k = 0; k < 3; ++k) row.push_back(-1.0 + k);
    row.push_back(30.0 + i);  // z
    row.push_back(i * 50.0);  // intensity
    for (int k = 0; k < 3; ++k) row.push_back(0xcd);
    rows.push_back(row);
  }
  for (Data d : kAllData) {
    SCOPED_TRACE(data_name(d));
    auto r = read_pcd(tmp.write(ext(d), pcd(fields, rows, d)));
    ASSERT_TRUE(r.ok()) << r.error().message;
    ASSERT_EQ(r->size(), 5u);
    for (int i = 0; i < 5; ++i) {
      EXPECT_EQ(r->positions[i], Eigen::Vector3d(10 + i, 20 + i, 30 + i));
      EXPECT_EQ(r->intensity[i], static_cast<float>(i * 50));
    }
  }
}

TEST(PcdReader, LargeBinaryFileSpanningManyChunks) {
  TempDir tmp;
  // 200 000 points of 16 bytes: 3 MB, three of ByteSource's 1 MiB chunks.
  const PointCloud want = as_floats(random_cloud(200000, true, 7));
  for (Data d : {Data::kBinary, Data::kCompressed}) {
    SCOPED_TRACE(data_name(d));
    auto r = read_pcd(tmp.write(ext(d), pcd(kXyzi, rows_of(want), d)));
    ASSERT_TRUE(r.ok()) << r.error().message;
    expect_same_cloud(*r, want);
  }
}

TEST(PcdReader, HeaderVariants) {
  TempDir tmp;
  // No COUNT line (PCD 0.6), no WIDTH/HEIGHT (POINTS only), CRLF line ends, comments.
  auto a = read_pcd(tmp.write("a.pcd",
                              "VERSION .6\r\n# a comment\r\nFIELDS x y z\r\nSIZE 4 4 4\r\n"
                              "TYPE F F F\r\nPOINTS 2\r\nDATA ascii\r\n1 2 3\r\n4 5 6\r\n"));
  ASSERT_TRUE(a.ok()) << a.error().message;
  EXPECT_EQ(a->size(), 2u);
  // WIDTH without POINTS or HEIGHT; COLUMNS (PCD 0.5) for FIELDS; a blank line in the data.
  auto b = read_pcd(tmp.write(
      "b.pcd", "COLUMNS x y z\nSIZE 8 8 8\nTYPE F F F\nWIDTH 2\nDATA ascii\n1 2 3\n\n4 5 6\n"));
  ASSERT_TRUE(b.ok()) << b.error().message;
  EXPECT_EQ(b->positions[1], Eigen::Vector3d(4, 5, 6));
  // Binary data after a CRLF DATA line.
  const std::string h = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 1\nDATA binary\r\n";
  auto c = read_pcd(tmp.write("c.pcd", h + Bytes().put(1.0f).put(2.0f).put(3.0f).str()));
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_EQ(c->positions[0], Eigen::Vector3d(1, 2, 3));
}

// Files PCL's own tests wrote (tests/data/pcd, BSD licence).
TEST(PcdReader, FilesWrittenByPcl) {
  const std::filesystem::path dir = BODYSKIN_PCD_DATA_DIR;
  auto a = read_pcd((dir / "complex_ascii.pcd").string());
  ASSERT_TRUE(a.ok()) << a.error().message;
  ASSERT_EQ(a->size(), 1u);
  EXPECT_EQ(a->positions[0], Eigen::Vector3d(-69.234001f, -65.460999f, 19.173f));
  auto v = read_scan((dir / "v.pcd").string());
  ASSERT_TRUE(v.ok()) << v.error().message;
  ASSERT_EQ(v->size(), 2u);
  EXPECT_EQ(v->positions[1], Eigen::Vector3d(2, 2, 2));
  EXPECT_FALSE(v->has_intensity());
}

// ---- errors ---------------------------------------------------------------------

const std::string kHead = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n";

TEST(PcdReaderErrors, NotAPcdFile) {
  TempDir tmp;
  const std::string p = tmp.write("a.pcd", "ply\nformat ascii 1.0\n");
  EXPECT_TRUE(IsInputError(read_pcd(p), p,
                           {"line 1: not a PCD file: the first line is 'ply', expected a '#' "
                            "comment, VERSION or FIELDS"}));
}

TEST(PcdReaderErrors, HeaderLines) {
  TempDir tmp;
  struct Case {
    std::string header, phrase;
  };
  const Case cases[] = {
      {kHead + "WIDTH 1\n", "line 4: missing DATA line: the file ends inside the header"},
      {kHead + "FOO 1\nDATA ascii\n", "line 4: unknown header keyword 'FOO'"},
      {"VERSION 0.7\nSIZE 4 4 4\n", "line 2: SIZE line before the FIELDS line"},
      {"FIELDS x y z i\nSIZE 4 4 4\n", "line 2: SIZE has 3 values but FIELDS on line 1 names 4"},
      {"FIELDS x y z\nSIZE 4 3 4\n", "line 2: field 'y' has SIZE '3' (expected 1, 2, 4 or 8"},
      {"FIELDS x y z\nSIZE 4 4 4\nTYPE F D F\n", "line 3: field 'y' has TYPE 'D'"},
      {kHead + "COUNT 1 0 1\n", "line 4: field 'y' has COUNT '0' (expected a whole number"},
      {kHead + "TYPE F F F\n", "line 4: a second TYPE line"},
      {"FIELDS x y z\nFIELDS x y z\n", "line 2: a second FIELDS line"},
      {kHead + "WIDTH -4\n", "line 4: WIDTH '-4' is not a whole number"},
      {kHead + "POINTS 2000000000000\n", "line 4: POINTS 2000000000000 exceeds the limit of 2^40"},
      {kHead + "VIEWPOINT 0 0 0 1 0 0\n", "line 4: VIEWPOINT has 6 values (expected 7"},
      {kHead + "WIDTH 4\nHEIGHT 2\nPOINTS 9\nDATA ascii\n",
       "line 6: POINTS 9 but WIDTH x HEIGHT is 4 x 2 = 8"},
      {kHead + "HEIGHT 2\nDATA ascii\n", "line 4: HEIGHT given but no WIDTH line"},
      {kHead + "DATA ascii\n", "line 4: the header has neither WIDTH nor POINTS"},
      {"FIELDS x y z\nTYPE F F F\nPOINTS 1\nDATA ascii\n", "line 4: the header has no SIZE line"},
      {kHead + "POINTS 1\nDATA binary_lz4\n", "line 5: unknown DATA kind 'binary_lz4'"},
      {kHead + "POINTS 1\nDATA\n", "line 5: bad DATA line 'DATA'"},
      {"FIELDS x y\nSIZE 4 4\nTYPE F F\nPOINTS 1\nDATA ascii\n1 2\n",
       "line 1: FIELDS has no 'z' (a PCD scan needs x, y and z)"},
      {kHead + "COUNT 1 2 1\nPOINTS 1\nDATA ascii\n", "line 1: field 'y' has COUNT 2 (expected 1)"},
      {"FIELDS x y z\nSIZE 4 2 4\nTYPE F F F\nPOINTS 1\nDATA ascii\n",
       "line 1: field 'y' is F2, not a number type"},
      {kHead + "POINTS 0\nDATA ascii\n", "line 5: the header promises 0 points"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.header);
    const std::string p = tmp.write("h.pcd", c.header);
    EXPECT_TRUE(IsInputError(read_pcd(p), p, {c.phrase}));
  }
}

TEST(PcdReaderErrors, AsciiData) {
  TempDir tmp;
  const std::string h = kHead + "POINTS 2\nDATA ascii\n";  // data from line 6
  struct Case {
    std::string data, phrase;
  };
  const Case cases[] = {
      {"1 2 3\n", "line 6: header promises 2 points but the file has only 1 data lines"},
      {"1 2 3\n4 5\n", "line 7: point 1 has too few values: field 'z' is missing (2 of 3"},
      {"1 2 3 4\n", "line 6: point 0 has 4 values, more than the header's 3"},
      {"1 2 3\n4 x 6\n", "line 7: column 2 (field 'y'): 'x' is not a number"},
      {"1 2 1e39\n4 5 6\n", "line 6: column 3 (field 'z'): '1e39' is out of range"},
      {"1 2 3\n4 5 6\n7 8 9\n", "line 8: more data lines than the 2 points the header promises"},
      {"nan 2 3\n4 inf 6\n", "line 5: all 2 points have a non-finite coordinate"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.data);
    const std::string p = tmp.write("a.pcd", h + c.data);
    EXPECT_TRUE(IsInputError(read_pcd(p), p, {c.phrase}));
  }
}

TEST(PcdReaderErrors, TruncatedBinaryData) {
  TempDir tmp;
  const std::string h = kHead + "POINTS 3\nDATA binary\n";
  const std::string p = tmp.write("t.pcd", h + std::string(30, '\0'));
  EXPECT_TRUE(
      IsInputError(read_pcd(p), p,
                   {"byte offset " + std::to_string(h.size()) +
                    ": header promises 3 points (36 bytes of 12-byte records from byte offset " +
                    std::to_string(h.size()) + ") but the file ends at byte offset " +
                    std::to_string(h.size() + 30)}));
}

TEST(PcdReaderErrors, HugeCountsFailFastWithoutAllocating) {
  TempDir tmp;
  for (Data d : kAllData) {
    SCOPED_TRACE(data_name(d));
    const std::string h = kHead + "WIDTH 1000000\nHEIGHT 1000000\nDATA " + data_name(d) + "\n";
    std::string body = "1 2 3\n";
    if (d != Data::kAscii)
      body = Bytes().put(std::uint32_t{16}).put(std::uint32_t{0}).str() + std::string(16, '\0');
    const std::string p = tmp.write(ext(d), h + body);
    reset_max_allocation();
    auto r = read_pcd(p);
    EXPECT_LT(max_allocation(), std::size_t{8} << 20);
    const std::string phrase = d == Data::kAscii    ? "header promises 1000000000000 points but"
                               : d == Data::kBinary ? "header promises 1000000000000 points (12"
                                                    : "uncompressed size 0 does not match";
    EXPECT_TRUE(IsInputError(r, p, {phrase}));
  }
}

TEST(PcdReaderErrors, CompressedData) {
  TempDir tmp;
  // 100 points of x y z float: 1200 bytes uncompressed.
  const std::string h = kHead + "POINTS 100\nDATA binary_compressed\n";
  const std::string off = std::to_string(h.size());
  const std::string raw(1200, '\x01');
  const std::string good = compressed(raw);
  std::mt19937 rng(42);
  std::string noise(600, '\0');
  for (char& c : noise) c = static_cast<char>(rng() & 0xff);
  const std::string half = compressed(noise);  // 600 bytes that hardly compress
  const auto sizes = [](std::uint32_t c, std::uint32_t u) { return Bytes().put(c).put(u).str(); };
  struct Case {
    std::string body, phrase;
  };
  const Case cases[] = {
      {"\x10\0\0", "byte offset " + off + ": binary_compressed data needs 8 bytes of sizes"},
      {sizes(16, 1000) + std::string(16, '\0'),
       "uncompressed size 1000 does not match the header's 100 points of 12 bytes (1200)"},
      {sizes(0, 1200), "byte offset " + off + ": compressed size 0: no LZF data"},
      {sizes(5000, 1200) + std::string(100, '\0'), "compressed size 5000 bytes from byte offset " +
                                                       std::to_string(h.size() + 8) +
                                                       " but the file ends at byte offset"},
      {sizes(10, 1200) + std::string(10, '\0'),
       "uncompressed size 1200 is more than 88 times the compressed size 10: not LZF data"},
      // A back-reference before the start of the output.
      {sizes(20, 1200) + std::string("\xe0\xff\xff") + std::string(17, '\0'),
       "byte offset " + std::to_string(h.size() + 8) +
           ": LZF data does not decompress to the 1200 bytes"},
      // Valid LZF, but of fewer bytes than promised.
      {sizes(static_cast<std::uint32_t>(half.size() - 8), 1200) + half.substr(8),
       "LZF data does not decompress to the 1200 bytes the sizes promise (600 bytes)"},
  };
  for (const Case& c : cases) {
    const std::string p = tmp.write("c.pcd", h + c.body);
    EXPECT_TRUE(IsInputError(read_pcd(p), p, {c.phrase}));
  }
  const std::string p = tmp.write("ok.pcd", h + good);
  EXPECT_TRUE(read_pcd(p).ok());
}

TEST(PcdReaderErrors, CompressedAboveTheLimit) {
  TempDir tmp;
  // 100 million points of x y z float: 1.2 GB uncompressed, above the 1 GiB limit.
  const std::string h = kHead + "POINTS 100000000\nDATA binary_compressed\n";
  const std::string p =
      tmp.write("big.pcd", h + Bytes().put(std::uint32_t{64}).put(std::uint32_t{1200000000}).str() +
                               std::string(64, '\0'));
  reset_max_allocation();
  auto r = read_pcd(p);
  EXPECT_LT(max_allocation(), std::size_t{8} << 20);
  EXPECT_TRUE(IsInputError(
      r, p,
      {"uncompressed size 1200000000 bytes exceeds the reader's limit for binary_compressed data "
       "(1073741824 bytes, 1 GiB"}));
}

// ---- detection --------------------------------------------------------------------

TEST(PcdDetect, ByContentAndExtension) {
  TempDir tmp;
  const std::string bin =
      kHead + "POINTS 1\nDATA binary\n" + Bytes().put(1.0f).put(2.0f).put(3.0f).str();
  const std::pair<std::string, std::string> files[] = {
      {"a.txt", "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n" + kHead},
      {"a.xyz", "VERSION 0.7\n" + kHead},
      {"noext", bin},
      {"a.pcd", bin},
  };
  for (const auto& [name, content] : files) {
    SCOPED_TRACE(name);
    auto r = detect_scan_format(tmp.write(name, content));
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(*r, ScanFormat::kPcd);
  }
  EXPECT_STREQ(to_string(ScanFormat::kPcd), "pcd");
  // Binary bytes that are no known header: the .pcd extension decides, the reader reports.
  const std::string p = tmp.write("garbage.pcd", std::string("\x01\x02\x00\x7f", 4));
  auto f = detect_scan_format(p);
  ASSERT_TRUE(f.ok()) << f.error().message;
  EXPECT_EQ(*f, ScanFormat::kPcd);
  EXPECT_TRUE(IsInputError(read_scan(p), p, {"line 1: not a PCD file"}));
  auto r = read_scan(tmp.path("noext"));
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->positions[0], Eigen::Vector3d(1, 2, 3));
}

}  // namespace
}  // namespace bodyskin::iotest
