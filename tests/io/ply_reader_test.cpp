// read_ply: every encoding, property types, skipped elements and properties,
// intensity aliases, and each malformed input with its own message.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/tri_mesh.h"
#include "io/scan_reader.h"
#include "io_test_util.h"

namespace bodyskin::iotest {
namespace {

enum class Enc { kAscii, kLE, kBE };
const Enc kAllEncodings[] = {Enc::kAscii, Enc::kLE, Enc::kBE};

const char* format_name(Enc e) {
  switch (e) {
    case Enc::kAscii:
      return "ascii";
    case Enc::kLE:
      return "binary_little_endian";
    case Enc::kBE:
      return "binary_big_endian";
  }
  return "";
}

std::string header(Enc e, const std::string& elements) {
  return std::string("ply\nformat ") + format_name(e) + " 1.0\ncomment made by a test\n" +
         elements + "end_header\n";
}

// The value a property of PLY type `type` holds when written from v.
double as_stored(const std::string& type, double v) {
  if (type == "char" || type == "int8") return static_cast<std::int8_t>(v);
  if (type == "uchar" || type == "uint8") return static_cast<std::uint8_t>(v);
  if (type == "short" || type == "int16") return static_cast<std::int16_t>(v);
  if (type == "ushort" || type == "uint16") return static_cast<std::uint16_t>(v);
  if (type == "int" || type == "int32") return static_cast<std::int32_t>(v);
  if (type == "uint" || type == "uint32") return static_cast<std::uint32_t>(v);
  if (type == "float" || type == "float32") return static_cast<float>(v);
  return v;
}

// A PLY body written record by record.
class Body {
 public:
  explicit Body(Enc e) : enc_(e), bytes_(e == Enc::kBE) {}
  Body& value(const std::string& type, double v) {
    if (enc_ == Enc::kAscii) {
      if (!at_line_start_) text_ += ' ';
      at_line_start_ = false;
      if (type == "float" || type == "float32") {
        text_ += g9(static_cast<float>(v));
      } else if (type == "double" || type == "float64") {
        text_ += g17(v);
      } else {
        text_ += std::to_string(static_cast<long long>(as_stored(type, v)));
      }
      return *this;
    }
    if (type == "char" || type == "int8")
      bytes_.put(static_cast<std::int8_t>(v));
    else if (type == "uchar" || type == "uint8")
      bytes_.put(static_cast<std::uint8_t>(v));
    else if (type == "short" || type == "int16")
      bytes_.put(static_cast<std::int16_t>(v));
    else if (type == "ushort" || type == "uint16")
      bytes_.put(static_cast<std::uint16_t>(v));
    else if (type == "int" || type == "int32")
      bytes_.put(static_cast<std::int32_t>(v));
    else if (type == "uint" || type == "uint32")
      bytes_.put(static_cast<std::uint32_t>(v));
    else if (type == "float" || type == "float32")
      bytes_.put(static_cast<float>(v));
    else
      bytes_.put(v);
    return *this;
  }
  Body& end_record() {
    if (enc_ == Enc::kAscii) text_ += '\n';
    at_line_start_ = true;
    return *this;
  }
  std::string str() const { return enc_ == Enc::kAscii ? text_ : bytes_.str(); }

 private:
  Enc enc_;
  Bytes bytes_;
  std::string text_;
  bool at_line_start_ = true;
};

std::string ext_for(Enc e) { return std::string("scan_") + format_name(e) + ".ply"; }

TEST(PlyReader, DoubleXyzFloatIntensityRoundTripsExactly) {
  TempDir tmp;
  const PointCloud want = random_cloud(500, true);
  for (Enc e : kAllEncodings) {
    SCOPED_TRACE(format_name(e));
    Body b(e);
    for (std::size_t i = 0; i < want.size(); ++i) {
      b.value("double", want.positions[i].x()).value("double", want.positions[i].y());
      b.value("double", want.positions[i].z()).value("float", want.intensity[i]).end_record();
    }
    const std::string p = tmp.write(
        ext_for(e),
        header(e,
               "element vertex 500\nproperty double x\nproperty double y\nproperty double z\n"
               "property float intensity\n") +
            b.str());
    auto r = read_ply(p);
    ASSERT_TRUE(r.ok()) << r.error().message;
    expect_same_cloud(r.value(), want);
  }
}

TEST(PlyReader, MixedScalarTypesAndExtraProperties) {
  TempDir tmp;
  const PointCloud src = random_cloud(200, true);
  const std::string props =
      "property uchar red\nproperty float x\nproperty short y\nproperty double z\nproperty int8 "
      "flags\n"
      "property ushort intensity\nproperty float nx\nproperty uint32 id\n";
  for (Enc e : kAllEncodings) {
    SCOPED_TRACE(format_name(e));
    Body b(e);
    PointCloud want;
    for (std::size_t i = 0; i < src.size(); ++i) {
      const Eigen::Vector3d& p = src.positions[i];
      const double inten = std::floor(src.intensity[i] * 60000.0);
      b.value("uchar", static_cast<double>(i % 256))
          .value("float", p.x())
          .value("short", std::round(p.y()));
      b.value("double", p.z()).value("int8", -3).value("ushort", inten).value("float", 0.5);
      b.value("uint32", static_cast<double>(i)).end_record();
      want.positions.emplace_back(as_stored("float", p.x()), std::round(p.y()), p.z());
      want.intensity.push_back(static_cast<float>(inten));
    }
    const std::string p =
        tmp.write(ext_for(e), header(e, "element vertex 200\n" + props) + b.str());
    auto r = read_ply(p);
    ASSERT_TRUE(r.ok()) << r.error().message;
    expect_same_cloud(r.value(), want);
  }
}

TEST(PlyReader, EveryScalarTypeNameWorksForCoordinates) {
  TempDir tmp;
  const char* types[] = {"char",  "uchar",  "short",   "ushort", "int",   "uint",
                         "float", "double", "int8",    "uint8",  "int16", "uint16",
                         "int32", "uint32", "float32", "float64"};
  for (Enc e : kAllEncodings) {
    for (const char* t : types) {
      SCOPED_TRACE(std::string(format_name(e)) + " " + t);
      Body b(e);
      b.value(t, 1).value(t, 2).value(t, 100).end_record();
      b.value(t, 7).value(t, 0).value(t, 3).end_record();
      const std::string ty = t;
      const std::string p =
          tmp.write(ext_for(e), header(e, "element vertex 2\nproperty " + ty + " x\nproperty " +
                                              ty + " y\nproperty " + ty + " z\n") +
                                    b.str());
      auto r = read_ply(p);
      ASSERT_TRUE(r.ok()) << r.error().message;
      ASSERT_EQ(r->size(), 2u);
      EXPECT_EQ(r->positions[0], Eigen::Vector3d(1, 2, 100));
      EXPECT_EQ(r->positions[1], Eigen::Vector3d(7, 0, 3));
      EXPECT_FALSE(r->has_intensity());
    }
  }
}

TEST(PlyReader, NegativeIntegersAndSignedTypes) {
  TempDir tmp;
  for (Enc e : kAllEncodings) {
    SCOPED_TRACE(format_name(e));
    Body b(e);
    b.value("char", -128).value("short", -32768).value("int", -2147483648.0).end_record();
    const std::string p = tmp.write(
        ext_for(e),
        header(e, "element vertex 1\nproperty char x\nproperty short y\nproperty int z\n") +
            b.str());
    auto r = read_ply(p);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->positions[0], Eigen::Vector3d(-128, -32768, -2147483648.0));
  }
}

// Faces with list properties before and after the vertex element; a fixed-size
// element before it too; a list property inside the vertex element.
TEST(PlyReader, SkipsElementsBeforeAndAfterAndListProperties) {
  TempDir tmp;
  const PointCloud want = random_cloud(50, true);
  for (Enc e : kAllEncodings) {
    SCOPED_TRACE(format_name(e));
    Body b(e);
    // element camera 2: float px py (fixed size)
    b.value("float", 1.5).value("float", 2.5).end_record();
    b.value("float", 3.5).value("float", 4.5).end_record();
    // element face 3: list uchar int vertex_indices, uchar flag
    b.value("uchar", 3)
        .value("int", 0)
        .value("int", 1)
        .value("int", 2)
        .value("uchar", 9)
        .end_record();
    b.value("uchar", 4)
        .value("int", 0)
        .value("int", 1)
        .value("int", 2)
        .value("int", 3)
        .value("uchar", 9)
        .end_record();
    b.value("uchar", 0).value("uchar", 9).end_record();
    // vertex: x y z, list ushort float tags, quality (alias), double extra
    for (std::size_t i = 0; i < want.size(); ++i) {
      const Eigen::Vector3d& p = want.positions[i];
      b.value("double", p.x()).value("double", p.y()).value("double", p.z());
      b.value("ushort", static_cast<double>(i % 3));
      for (std::size_t k = 0; k < i % 3; ++k) b.value("float", 0.25);
      b.value("float", want.intensity[i]).value("double", -1).end_record();
    }
    // element edge 2 after: never read (no face element follows it); a truncated list
    // here must not matter.
    b.value("uchar", 3).value("int", 0).value("int", 1).end_record();
    const std::string p = tmp.write(
        ext_for(e),
        header(e,
               "element camera 2\nproperty float px\nproperty float py\n"
               "element face 3\nproperty list uchar int vertex_indices\nproperty uchar flag\n"
               "element vertex 50\nproperty double x\nproperty double y\nproperty double z\n"
               "property list ushort float tags\nproperty float quality\nproperty double extra\n"
               "element edge 2\nproperty list uchar int vertex_indices\n") +
            b.str());
    auto r = read_ply(p);
    ASSERT_TRUE(r.ok()) << r.error().message;
    expect_same_cloud(r.value(), want);
    EXPECT_FALSE(r->has_faces());  // the face element before the vertices is skipped
  }
}

// ---- faces ------------------------------------------------------------------

// The unit cube as PLY: its 8 corners, an element between vertices and faces, the 6 quads
// with other properties around the index list (`list_type` its count and entry types), and
// a truncated element after the faces (never read).
std::string cube_ply(Enc e, const std::string& list_type = "uchar int") {
  Body b(e);
  for (const auto& v : cube_vertices())
    b.value("float", v.x()).value("float", v.y()).value("float", v.z()).end_record();
  b.value("float", 0.5).end_record();  // element camera 1
  const std::string count_type = list_type.substr(0, list_type.find(' '));
  const std::string index_type = list_type.substr(list_type.find(' ') + 1);
  for (const auto& q : cube_quads()) {
    b.value("uchar", 7);                                            // flag
    b.value("uchar", 2).value("float", 0.25).value("float", 0.75);  // texcoord list
    b.value(count_type, 4);
    for (int i : q) b.value(index_type, i);
    b.value("double", -1).end_record();  // quality
  }
  b.value("uchar", 3).value("int", 0).end_record();  // element edge: truncated
  return header(e,
                "element vertex 8\nproperty float x\nproperty float y\nproperty float z\n"
                "element camera 1\nproperty float focal\n"
                "element face 6\nproperty uchar flag\nproperty list uchar float texcoord\n"
                "property list " +
                    list_type +
                    " vertex_indices\nproperty double quality\n"
                    "element edge 5\nproperty list uchar int vertex_indices\n") +
         b.str();
}

TEST(PlyReader, FaceElementAfterTheVerticesIsReadPolygonsFanTriangulated) {
  TempDir tmp;
  for (Enc e : kAllEncodings) {
    for (const std::string list : {"uchar int", "uchar uint", "ushort ushort", "int uchar"}) {
      SCOPED_TRACE(std::string(format_name(e)) + " " + list);
      const std::string p = tmp.write(ext_for(e), cube_ply(e, list));
      auto r = read_ply(p);
      ASSERT_TRUE(r.ok()) << r.error().message;
      ASSERT_EQ(r->size(), 8u);
      ASSERT_EQ(r->triangles.size(), 12u);
      const auto quads = cube_quads();
      for (std::size_t q = 0; q < quads.size(); ++q) {
        const auto& c = quads[q];
        EXPECT_EQ(r->triangles[2 * q], (std::array<int, 3>{c[0], c[1], c[2]}));
        EXPECT_EQ(r->triangles[2 * q + 1], (std::array<int, 3>{c[0], c[2], c[3]}));
      }
      const TriMesh m{r->positions, r->triangles};
      EXPECT_DOUBLE_EQ(mesh_area(m), 6.0);
      EXPECT_DOUBLE_EQ(mesh_volume(m), 1.0);
    }
  }
}

TEST(PlyReader, AFaceElementWithoutVertexIndicesIsNoMesh) {
  TempDir tmp;
  for (Enc e : kAllEncodings) {
    SCOPED_TRACE(format_name(e));
    Body b(e);
    b.value("float", 1).value("float", 2).value("float", 3).end_record();
    b.value("uchar", 3).value("int", 0).value("int", 0).value("int", 0).end_record();
    const std::string p = tmp.write(
        ext_for(e), header(e,
                           "element vertex 1\nproperty float x\nproperty float y\n"
                           "property float z\nelement face 1\nproperty list uchar int idx\n") +
                        b.str());
    auto r = read_ply(p);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->size(), 1u);
    EXPECT_FALSE(r->has_faces());
  }
}

// A cube whose first face's corners are `corners` (a list of `type`).
std::string cube_with_bad_face(Enc e, const std::string& type, std::vector<double> corners) {
  Body b(e);
  for (const auto& v : cube_vertices())
    b.value("float", v.x()).value("float", v.y()).value("float", v.z()).end_record();
  b.value("uchar", static_cast<double>(corners.size()));
  for (double c : corners) b.value(type, c);
  b.end_record();
  b.value("uchar", 3).value(type, 0).value(type, 1).value(type, 2).end_record();
  return header(e,
                "element vertex 8\nproperty float x\nproperty float y\nproperty float z\n"
                "element face 2\nproperty list uchar " +
                    type + " vertex_indices\n") +
         b.str();
}

TEST(PlyReaderErrors, FaceIndexOutOfRange) {
  TempDir tmp;
  for (Enc e : kAllEncodings) {
    SCOPED_TRACE(format_name(e));
    const std::string p = tmp.write(ext_for(e), cube_with_bad_face(e, "int", {0, 1, 8}));
    EXPECT_TRUE(IsInputError(read_ply(p), p,
                             {e == Enc::kAscii ? "line 19: " : "byte offset ",
                              "face 0: corner 2 refers to vertex 8 but the file has 8 vertices"}));
    const std::string n = tmp.write("neg_" + ext_for(e), cube_with_bad_face(e, "int", {0, -1, 2}));
    EXPECT_TRUE(IsInputError(read_ply(n), n, {"face 0: corner 1 refers to vertex -1"}));
  }
}

TEST(PlyReaderErrors, FaceWithTooFewCorners) {
  TempDir tmp;
  for (Enc e : kAllEncodings) {
    SCOPED_TRACE(format_name(e));
    const std::string p = tmp.write(ext_for(e), cube_with_bad_face(e, "int", {0, 1}));
    EXPECT_TRUE(IsInputError(read_ply(p), p, {"face 0 has 2 corners, needs at least 3"}));
  }
}

TEST(PlyReaderErrors, FloatFaceIndices) {
  TempDir tmp;
  const std::string p =
      tmp.write(ext_for(Enc::kLE), cube_with_bad_face(Enc::kLE, "float", {0, 1, 2}));
  EXPECT_TRUE(IsInputError(read_ply(p), p,
                           {"line 8: ", "face property 'vertex_indices' has non-integer entries"}));
}

TEST(PlyReaderErrors, TruncatedFaces) {
  TempDir tmp;
  for (Enc e : kAllEncodings) {
    SCOPED_TRACE(format_name(e));
    std::string s = cube_with_bad_face(e, "int", {0, 1, 2});
    // Cut inside the second face: its last index is gone.
    s.resize(s.size() - (e == Enc::kAscii ? 2 : 4));
    const std::string p = tmp.write(ext_for(e), s);
    if (e == Enc::kAscii) {
      EXPECT_TRUE(IsInputError(read_ply(p), p,
                               {"line 20: ",
                                "face 1 has too few values: entry 2 of list "
                                "'vertex_indices' is missing"}));
    } else {
      EXPECT_TRUE(IsInputError(read_ply(p), p,
                               {"face 1 of 2 is truncated (its list 'vertex_indices')",
                                "the file ends at byte offset"}));
    }
  }
}

TEST(PlyReaderErrors, HugeFaceCountAfterVerticesFailsFast) {
  TempDir tmp;
  for (Enc e : {Enc::kLE, Enc::kAscii}) {
    SCOPED_TRACE(format_name(e));
    std::string s = cube_with_bad_face(e, "int", {0, 1, 2});
    const std::string from = "element face 2\n", to = "element face 1000000000000\n";
    s.replace(s.find(from), from.size(), to);
    const std::string p = tmp.write(ext_for(e), s);
    reset_max_allocation();
    auto r = read_ply(p);
    EXPECT_LT(max_allocation(), std::size_t{8} << 20);
    EXPECT_TRUE(IsInputError(
        r, p, {e == Enc::kAscii ? "only 2 face lines" : "face 2 of 1000000000000 is truncated"}));
  }
}

TEST(PlyReader, EachIntensityAlias) {
  TempDir tmp;
  for (const char* alias : {"intensity", "confidence", "scalar_intensity", "quality"}) {
    for (Enc e : kAllEncodings) {
      SCOPED_TRACE(std::string(alias) + " " + format_name(e));
      Body b(e);
      b.value("float", 1).value("float", 2).value("float", 3).value("double", 0.75).end_record();
      b.value("float", 4).value("float", 5).value("float", 6).value("double", 0.125).end_record();
      const std::string p = tmp.write(
          ext_for(e), header(e, std::string("element vertex 2\nproperty float x\nproperty float y\n"
                                            "property float z\nproperty double ") +
                                    alias + "\n") +
                          b.str());
      auto r = read_ply(p);
      ASSERT_TRUE(r.ok()) << r.error().message;
      ASSERT_TRUE(r->has_intensity());
      EXPECT_EQ(r->intensity[0], 0.75f);
      EXPECT_EQ(r->intensity[1], 0.125f);
    }
  }
}

TEST(PlyReader, IntensityAliasPrecedenceFollowsTheAliasOrder) {
  TempDir tmp;
  // quality comes first in the file, confidence earlier in the alias list: confidence wins.
  const std::string p = tmp.write(
      "alias.ply",
      header(Enc::kAscii,
             "element vertex 1\nproperty float quality\nproperty float x\nproperty float y\n"
             "property float z\nproperty float confidence\nproperty float scalar_intensity\n") +
          "9 1 2 3 0.5 7\n");
  auto r = read_ply(p);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->intensity[0], 0.5f);
  EXPECT_EQ(r->positions[0], Eigen::Vector3d(1, 2, 3));
}

TEST(PlyReader, NoIntensityWhenNoAliasIsPresent) {
  TempDir tmp;
  const std::string p = tmp.write(
      "noint.ply", header(Enc::kAscii,
                          "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                          "property uchar red\nproperty float value\n") +
                       "1 2 3 255 0.5\n");
  auto r = read_ply(p);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_FALSE(r->has_intensity());
}

TEST(PlyReader, CrLfHeaderAndAsciiBody) {
  TempDir tmp;
  const std::string p = tmp.write(
      "crlf.ply",
      "ply\r\nformat ascii 1.0\r\nobj_info scanner x\r\nelement vertex 2\r\nproperty double x\r\n"
      "property double y\r\nproperty double z\r\nend_header\r\n0.1 0.2 0.3\r\n\r\n+4 -5 6e2\r\n");
  auto r = read_ply(p);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->size(), 2u);
  EXPECT_EQ(r->positions[0], Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_EQ(r->positions[1], Eigen::Vector3d(4, -5, 600));
}

TEST(PlyReader, BinaryCrLfEndHeader) {
  TempDir tmp;
  Bytes b;
  b.raw(
      "ply\r\nformat binary_little_endian 1.0\r\nelement vertex 1\r\nproperty double x\r\n"
      "property double y\r\nproperty double z\r\nend_header\r\n");
  b.put(1.25).put(-2.5).put(1e300);
  auto r = read_ply(tmp.write("crlf_bin.ply", b.str()));
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->positions[0], Eigen::Vector3d(1.25, -2.5, 1e300));
}

TEST(PlyReader, LargeBinaryFileSpanningManyChunks) {
  TempDir tmp;
  const PointCloud want = random_cloud(120000, true, 7);  // ~3.4 MB: several 1 MiB chunks
  for (Enc e : {Enc::kLE, Enc::kBE}) {
    Bytes b(e == Enc::kBE);
    b.raw(header(e,
                 "element vertex 120000\nproperty double x\nproperty double y\nproperty double z\n"
                 "property float intensity\n"));
    for (std::size_t i = 0; i < want.size(); ++i) {
      b.put(want.positions[i].x())
          .put(want.positions[i].y())
          .put(want.positions[i].z())
          .put(want.intensity[i]);
    }
    auto r = read_ply(tmp.write(ext_for(e), b.str()));
    ASSERT_TRUE(r.ok()) << r.error().message;
    expect_same_cloud(r.value(), want);
  }
}

// ---- errors ---------------------------------------------------------------

const std::string kXyz = "element vertex 2\nproperty float x\nproperty float y\nproperty float z\n";

TEST(PlyReaderErrors, EmptyFile) {
  TempDir tmp;
  const std::string p = tmp.write("empty.ply", "");
  EXPECT_TRUE(IsInputError(read_ply(p), p, {"file is empty"}));
}

TEST(PlyReaderErrors, WrongMagic) {
  TempDir tmp;
  const std::string p = tmp.write("magic.ply", "plx\nformat ascii 1.0\nend_header\n");
  EXPECT_TRUE(IsInputError(read_ply(p), p, {"line 1: ", "not a PLY file", "'plx'"}));
}

TEST(PlyReaderErrors, UnknownFormat) {
  TempDir tmp;
  const std::string p =
      tmp.write("fmt.ply", "ply\nformat binary_middle_endian 1.0\n" + kXyz + "end_header\n");
  EXPECT_TRUE(
      IsInputError(read_ply(p), p, {"line 2: ", "unknown PLY format", "binary_middle_endian"}));
}

TEST(PlyReaderErrors, BadFormatLine) {
  TempDir tmp;
  const std::string p = tmp.write("fmt2.ply", "ply\nformat ascii\n" + kXyz + "end_header\n");
  EXPECT_TRUE(IsInputError(read_ply(p), p, {"line 2: ", "bad format line"}));
}

TEST(PlyReaderErrors, UnsupportedVersion) {
  TempDir tmp;
  const std::string p = tmp.write("ver.ply", "ply\nformat ascii 2.0\n" + kXyz + "end_header\n");
  EXPECT_TRUE(IsInputError(read_ply(p), p, {"line 2: ", "unsupported PLY version", "'2.0'"}));
}

TEST(PlyReaderErrors, NoFormatLine) {
  TempDir tmp;
  const std::string p = tmp.write("nofmt.ply", "ply\n" + kXyz + "end_header\n1 2 3\n4 5 6\n");
  EXPECT_TRUE(IsInputError(read_ply(p), p, {"line 6: ", "no format line"}));
}

TEST(PlyReaderErrors, UnknownPropertyType) {
  TempDir tmp;
  const std::string p = tmp.write(
      "type.ply",
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty real y\nend_header\n");
  EXPECT_TRUE(IsInputError(read_ply(p), p, {"line 5: ", "unknown property type", "'real'"}));
}

TEST(PlyReaderErrors, UnknownListItemType) {
  TempDir tmp;
  const std::string p = tmp.write(
      "ltype.ply", "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar integer idx\n" +
                       kXyz + "end_header\n");
  EXPECT_TRUE(IsInputError(read_ply(p), p, {"line 4: ", "unknown property type", "'integer'"}));
}

TEST(PlyReaderErrors, FloatListCount) {
  TempDir tmp;
  const std::string p = tmp.write(
      "lcount.ply", "ply\nformat ascii 1.0\nelement face 1\nproperty list float int idx\n" + kXyz +
                        "end_header\n");
  EXPECT_TRUE(
      IsInputError(read_ply(p), p, {"line 4: ", "list count type 'float' is not an integer type"}));
}

TEST(PlyReaderErrors, PropertyBeforeElement) {
  TempDir tmp;
  const std::string p =
      tmp.write("prop.ply", "ply\nformat ascii 1.0\nproperty float x\n" + kXyz + "end_header\n");
  EXPECT_TRUE(IsInputError(read_ply(p), p, {"line 3: ", "property line before any element"}));
}

TEST(PlyReaderErrors, UnknownHeaderKeyword) {
  TempDir tmp;
  const std::string p =
      tmp.write("kw.ply", "ply\nformat ascii 1.0\n" + kXyz + "elephant vertex 3\nend_header\n");
  EXPECT_TRUE(IsInputError(read_ply(p), p, {"line 7: ", "unknown header keyword", "'elephant'"}));
}

TEST(PlyReaderErrors, MissingEndHeaderBeforeData) {
  TempDir tmp;
  const std::string p = tmp.write("noend.ply", "ply\nformat ascii 1.0\n" + kXyz + "1 2 3\n4 5 6\n");
  EXPECT_TRUE(IsInputError(read_ply(p), p, {"line 7: ", "missing end_header"}));
}

TEST(PlyReaderErrors, MissingEndHeaderAtEndOfFile) {
  TempDir tmp;
  const std::string p = tmp.write("noend2.ply", "ply\nformat binary_little_endian 1.0\n" + kXyz);
  EXPECT_TRUE(
      IsInputError(read_ply(p), p, {"line 6: ", "missing end_header", "ends inside the header"}));
}

TEST(PlyReaderErrors, NoVertexElement) {
  TempDir tmp;
  const std::string p =
      tmp.write("novert.ply",
                "ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int idx\nend_header\n");
  EXPECT_TRUE(IsInputError(read_ply(p), p, {"line 5: ", "no 'vertex' element"}));
}

TEST(PlyReaderErrors, MissingCoordinate) {
  TempDir tmp;
  for (const char* missing : {"x", "y", "z"}) {
    std::string props;
    for (const char* c : {"x", "y", "z"}) {
      if (std::string(c) != missing) props += std::string("property float ") + c + "\n";
    }
    const std::string p = tmp.write(
        std::string("no") + missing + ".ply",
        "ply\nformat ascii 1.0\ncomment c\nelement vertex 1\n" + props + "end_header\n1 2\n");
    EXPECT_TRUE(
        IsInputError(read_ply(p), p, {"line 4: ", std::string("no property '") + missing + "'"}));
  }
}

TEST(PlyReaderErrors, ListCoordinate) {
  TempDir tmp;
  const std::string p = tmp.write(
      "listx.ply",
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty list uchar float x\nproperty float y\n"
      "property float z\nend_header\n1 1 2 3\n");
  EXPECT_TRUE(IsInputError(read_ply(p), p, {"line 3: ", "'x' is a list"}));
}

TEST(PlyReaderErrors, ZeroVertices) {
  TempDir tmp;
  const std::string p = tmp.write("zero.ply",
                                  "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\n"
                                  "property float y\nproperty float z\nend_header\n");
  EXPECT_TRUE(IsInputError(read_ply(p), p, {"line 3: ", "0 vertices"}));
}

TEST(PlyReaderErrors, CountDoesNotParse) {
  TempDir tmp;
  for (const char* count : {"abc", "-5", "1.5", "12x"}) {
    const std::string p =
        tmp.write("count.ply", std::string("ply\nformat ascii 1.0\nelement vertex ") + count +
                                   "\nproperty float x\nend_header\n");
    EXPECT_TRUE(
        IsInputError(read_ply(p), p, {"line 3: ", "bad count", std::string("'") + count + "'"}));
  }
}

TEST(PlyReaderErrors, CountAboveTwoToTheForty) {
  TempDir tmp;
  const std::string p =
      tmp.write("count40.ply",
                "ply\nformat binary_little_endian 1.0\nelement vertex 1099511627777\n"
                "property float x\nproperty float y\nproperty float z\nend_header\n");
  EXPECT_TRUE(
      IsInputError(read_ply(p), p, {"line 3: ", "1099511627777", "exceeds the limit of 2^40"}));
  const std::string q =
      tmp.write("count64.ply",
                "ply\nformat binary_little_endian 1.0\nelement vertex 99999999999999999999999\n"
                "property float x\nproperty float y\nproperty float z\nend_header\n");
  EXPECT_TRUE(IsInputError(read_ply(q), q, {"line 3: ", "bad count"}));
}

TEST(PlyReaderErrors, TruncatedBinaryBody) {
  TempDir tmp;
  for (Enc e : {Enc::kLE, Enc::kBE}) {
    const std::string h =
        header(e, "element vertex 10\nproperty float x\nproperty float y\nproperty float z\n");
    Bytes b(e == Enc::kBE);
    b.raw(h);
    for (int i = 0; i < 13; ++i) b.put(1.0f);  // 52 of the 120 bytes
    const std::string p = tmp.write(ext_for(e), b.str());
    const std::string o = std::to_string(h.size());
    const std::string end = std::to_string(h.size() + 52);
    EXPECT_TRUE(IsInputError(
        read_ply(p), p,
        {"byte offset " + o + ": ", "header promises 10 vertices (120 bytes from byte offset " + o +
                                        ") but the file ends at byte offset " + end}));
  }
}

TEST(PlyReaderErrors, HugeBinaryCountFailsFastWithoutAllocating) {
  TempDir tmp;
  const std::string h = header(Enc::kLE,
                               "element vertex 100000000000\nproperty double x\nproperty double y\n"
                               "property double z\nproperty float intensity\n");
  const std::string p = tmp.write("huge.ply", h + std::string(56, '\0'));
  reset_max_allocation();
  auto r = read_ply(p);
  EXPECT_LT(max_allocation(), std::size_t{8} << 20);
  EXPECT_TRUE(
      IsInputError(r, p,
                   {"byte offset " + std::to_string(h.size()) + ": ",
                    "header promises 100000000000 vertices (2800000000000 bytes from byte offset " +
                        std::to_string(h.size()) + ") but the file ends at byte offset " +
                        std::to_string(h.size() + 56)}));
}

TEST(PlyReaderErrors, HugeAsciiCountFailsFastWithoutAllocating) {
  TempDir tmp;
  const std::string p = tmp.write(
      "huge_ascii.ply", header(Enc::kAscii,
                               "element vertex 100000000000\nproperty double x\nproperty double y\n"
                               "property double z\n") +
                            "1 2 3\n4 5 6\n");
  reset_max_allocation();
  auto r = read_ply(p);
  EXPECT_LT(max_allocation(), std::size_t{8} << 20);
  EXPECT_TRUE(IsInputError(
      r, p, {"line 10: ", "header promises 100000000000 vertices", "only 2 vertex lines"}));
}

TEST(PlyReaderErrors, HugeFaceCountBeforeVertexFailsFast) {
  TempDir tmp;
  for (Enc e : {Enc::kLE, Enc::kAscii}) {
    SCOPED_TRACE(format_name(e));
    const std::string h =
        header(e, "element face 1000000000000\nproperty list uchar int idx\n" + kXyz);
    const std::string p =
        tmp.write(ext_for(e), h + std::string(e == Enc::kAscii ? "3 0 1 2\n" : "\x03\x01"));
    reset_max_allocation();
    auto r = read_ply(p);
    EXPECT_LT(max_allocation(), std::size_t{8} << 20);
    if (e == Enc::kAscii) {
      EXPECT_TRUE(IsInputError(
          r, p, {"line 11: ", "header promises 1000000000000 'face' items", "ends after 1"}));
    } else {
      EXPECT_TRUE(IsInputError(
          r, p,
          {"byte offset " + std::to_string(h.size()) + ": ", "'face' item 0", "is truncated"}));
    }
  }
}

TEST(PlyReaderErrors, TruncatedFixedElementBeforeVertex) {
  TempDir tmp;
  const std::string h = header(Enc::kLE, "element camera 1000\nproperty double a\n" + kXyz);
  const std::string p = tmp.write("cam.ply", h + std::string(100, '\0'));
  EXPECT_TRUE(IsInputError(read_ply(p), p,
                           {"byte offset " + std::to_string(h.size()) + ": ",
                            "header promises 1000 'camera' items (8000 bytes from byte offset " +
                                std::to_string(h.size()) + ")"}));
}

TEST(PlyReaderErrors, TruncatedVertexWithListProperty) {
  TempDir tmp;
  const std::string h =
      header(Enc::kLE,
             "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
             "property list uchar float tags\n");
  Bytes b;
  b.raw(h);
  b.put(1.0f).put(2.0f).put(3.0f).put(std::uint8_t{0});
  b.put(1.0f).put(2.0f).put(3.0f).put(std::uint8_t{200}).put(1.0f);  // list cut short
  const std::string p = tmp.write("vlist.ply", b.str());
  EXPECT_TRUE(IsInputError(read_ply(p), p,
                           {"byte offset " + std::to_string(h.size() + 13) + ": ",
                            "ends in vertex 1", "header promises 3 vertices"}));
}

TEST(PlyReaderErrors, AsciiFewerVertexLinesThanPromised) {
  TempDir tmp;
  const std::string p = tmp.write("few.ply", header(Enc::kAscii,
                                                    "element vertex 5\nproperty float x\n"
                                                    "property float y\nproperty float z\n") +
                                                 "1 2 3\n4 5 6\n7 8 9\n");
  EXPECT_TRUE(IsInputError(read_ply(p), p,
                           {"line 11: ", "header promises 5 vertices", "only 3 vertex lines"}));
}

TEST(PlyReaderErrors, AsciiNonNumberToken) {
  TempDir tmp;
  const std::string p = tmp.write("nan_tok.ply", header(Enc::kAscii, kXyz) + "1 2 3\n4 five 6\n");
  EXPECT_TRUE(IsInputError(read_ply(p), p,
                           {"line 10: ", "column 2", "property 'y'", "'five' is not a number"}));
}

TEST(PlyReaderErrors, AsciiTooFewAndTooManyValues) {
  TempDir tmp;
  const std::string p = tmp.write("short.ply", header(Enc::kAscii, kXyz) + "1 2 3\n4 5\n");
  EXPECT_TRUE(IsInputError(read_ply(p), p, {"line 10: ", "vertex 1 has too few values", "'z'"}));
  const std::string q = tmp.write("long.ply", header(Enc::kAscii, kXyz) + "1 2 3 4\n4 5 6\n");
  EXPECT_TRUE(IsInputError(read_ply(q), q, {"line 9: ", "vertex 0 has more values"}));
}

TEST(PlyReaderErrors, AsciiNonFiniteCoordinate) {
  TempDir tmp;
  for (const char* bad : {"nan", "inf", "-inf", "NaN"}) {
    const std::string p = tmp.write(
        "nonfinite.ply", header(Enc::kAscii, kXyz) + "1 2 3\n4 " + std::string(bad) + " 6\n");
    EXPECT_TRUE(
        IsInputError(read_ply(p), p, {"line 10: ", "vertex 1 has a non-finite coordinate"}));
  }
}

TEST(PlyReaderErrors, AsciiOutOfRangeNumber) {
  TempDir tmp;
  const std::string p = tmp.write("range.ply", header(Enc::kAscii, kXyz) + "1 2 1e99\n");
  EXPECT_TRUE(IsInputError(read_ply(p), p, {"line 9: ", "property 'z'", "'1e99' is out of range"}));
}

TEST(PlyReaderErrors, BinaryNonFiniteCoordinate) {
  TempDir tmp;
  for (Enc e : {Enc::kLE, Enc::kBE}) {
    const std::string h =
        header(e, "element vertex 3\nproperty double x\nproperty double y\nproperty double z\n");
    Bytes b(e == Enc::kBE);
    b.raw(h);
    b.put(1.0).put(2.0).put(3.0);
    b.put(1.0).put(2.0).put(3.0);
    b.put(std::numeric_limits<double>::quiet_NaN()).put(2.0).put(3.0);
    const std::string p = tmp.write(ext_for(e), b.str());
    EXPECT_TRUE(IsInputError(read_ply(p), p,
                             {"byte offset " + std::to_string(h.size() + 48) + ": ",
                              "vertex 2 has a non-finite coordinate"}));
    Bytes c(e == Enc::kBE);
    c.raw(h);
    c.put(1.0).put(std::numeric_limits<double>::infinity()).put(3.0);
    c.put(1.0).put(2.0).put(3.0).put(1.0).put(2.0).put(3.0);
    const std::string q = tmp.write("inf_" + ext_for(e), c.str());
    EXPECT_TRUE(IsInputError(
        read_ply(q), q,
        {"byte offset " + std::to_string(h.size()) + ": ", "vertex 0 has a non-finite"}));
  }
}

TEST(PlyReaderErrors, NegativeListCount) {
  TempDir tmp;
  const std::string h = header(Enc::kLE, "element face 1\nproperty list char int idx\n" + kXyz);
  Bytes b;
  b.raw(h).put(std::int8_t{-1});
  const std::string p = tmp.write("neg.ply", b.str() + std::string(40, '\0'));
  EXPECT_TRUE(IsInputError(
      read_ply(p), p, {"byte offset " + std::to_string(h.size()) + ": ", "negative list count"}));
}

TEST(PlyReaderErrors, MissingFile) {
  TempDir tmp;
  const std::string p = tmp.path("nope.ply");
  EXPECT_TRUE(IsInputError(read_ply(p), p, {"cannot open", "No such file or directory"}));
}

}  // namespace
}  // namespace bodyskin::iotest
