// read_obj_points and read_stl_points.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "core/tri_mesh.h"
#include "io/scan_reader.h"
#include "io_test_util.h"

namespace bodyskin::iotest {
namespace {

// ---- OBJ ------------------------------------------------------------------

TEST(ObjPoints, VertexLinesRoundTripExactlyOtherLinesIgnored) {
  TempDir tmp;
  const PointCloud want = random_cloud(400, false);
  std::string s = "# scan\nmtllib body.mtl\no body\n";
  for (std::size_t i = 0; i < want.size(); ++i) {
    const auto& p = want.positions[i];
    s += "v " + g17(p.x()) + " " + g17(p.y()) + " " + g17(p.z());
    if (i % 3 == 1) s += " 1.0";             // w
    if (i % 3 == 2) s += " 0.5 0.25 0.125";  // vertex colour
    s += "\n";
    if (i % 50 == 0) s += "vn 0 0 1\nvt 0.5 0.5\n";
  }
  s += "f 1 2 3\nf 1/1/1 2/2/2 3/3/3\ng group\ns off\nl 1 2\n";
  auto r = read_obj_points(tmp.write("scan.obj", s));
  ASSERT_TRUE(r.ok()) << r.error().message;
  expect_same_cloud(r.value(), want);
}

TEST(ObjPoints, TabsCrLfAndNoTrailingNewline) {
  TempDir tmp;
  auto r = read_obj_points(tmp.write("tabs.obj", "v\t1\t2\t3\r\nv  +4 -5e1 6"));
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->size(), 2u);
  EXPECT_EQ(r->positions[1], Eigen::Vector3d(4, -50, 6));
}

TEST(ObjPoints, Utf8ByteOrderMarkDoesNotHideTheFirstVertex) {
  TempDir tmp;
  const std::string p = tmp.write("bom.obj", "\xEF\xBB\xBFv 1 2 3\nv 4 5 6\n");
  auto f = detect_scan_format(p);
  ASSERT_TRUE(f.ok()) << f.error().message;
  EXPECT_EQ(f.value(), ScanFormat::kObj);
  auto r = read_obj_points(p);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->size(), 2u);
  EXPECT_EQ(r->positions[0], Eigen::Vector3d(1, 2, 3));
}

TEST(ObjPointsErrors, TooFewCoordinates) {
  TempDir tmp;
  const std::string p = tmp.write("few.obj", "v 1 2 3\n# c\nv 1 2\n");
  EXPECT_TRUE(
      IsInputError(read_obj_points(p), p, {"line 3: ", "vertex has 2 values, needs x y z"}));
}

TEST(ObjPointsErrors, NotANumber) {
  TempDir tmp;
  const std::string p = tmp.write("word.obj", "v 1 2 3\nv 1 two 3\n");
  EXPECT_TRUE(
      IsInputError(read_obj_points(p), p, {"line 2: ", "vertex value 2", "'two' is not a number"}));
}

TEST(ObjPointsErrors, NonFinite) {
  TempDir tmp;
  const std::string p = tmp.write("nan.obj", "v 1 2 3\nv 1 nan 3\n");
  EXPECT_TRUE(
      IsInputError(read_obj_points(p), p, {"line 2: ", "vertex 2 has a non-finite coordinate"}));
}

TEST(ObjPointsErrors, NoVertices) {
  TempDir tmp;
  const std::string p = tmp.write("none.obj", "# nothing\nvn 0 0 1\nf 1 2 3\n");
  EXPECT_TRUE(IsInputError(read_obj_points(p), p, {"line 3: ", "no vertices"}));
}

// ---- STL ------------------------------------------------------------------

// Random triangles over a small pool of float-exact points, so corners repeat.
struct Soup {
  std::vector<Triangle> tris;
  std::vector<Eigen::Vector3d> unique_in_order;
};
Soup random_soup(std::size_t n_tris, bool float_exact) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> coord(-500.0, 1800.0);
  std::vector<Eigen::Vector3d> pool;
  for (int i = 0; i < 300; ++i) {
    Eigen::Vector3d p(coord(rng), coord(rng), coord(rng));
    if (float_exact) p = p.cast<float>().cast<double>();
    pool.push_back(p);
  }
  std::uniform_int_distribution<std::size_t> pick(0, pool.size() - 1);
  Soup s;
  std::vector<bool> seen(pool.size(), false);
  for (std::size_t t = 0; t < n_tris; ++t) {
    Triangle tri;
    for (auto& corner : tri) {
      const std::size_t k = pick(rng);
      corner = pool[k];
      if (!seen[k]) {
        seen[k] = true;
        s.unique_in_order.push_back(pool[k]);
      }
    }
    s.tris.push_back(tri);
  }
  return s;
}

void expect_points(const PointCloud& got, const std::vector<Eigen::Vector3d>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    ASSERT_EQ(got.positions[i].x(), want[i].x()) << i;
    ASSERT_EQ(got.positions[i].y(), want[i].y()) << i;
    ASSERT_EQ(got.positions[i].z(), want[i].z()) << i;
  }
  EXPECT_FALSE(got.has_intensity());
}

TEST(StlPoints, BinaryDeduplicatesInFirstSeenOrder) {
  TempDir tmp;
  const Soup s = random_soup(2000, true);
  auto r = read_stl_points(tmp.write("soup.stl", binary_stl(s.tris)));
  ASSERT_TRUE(r.ok()) << r.error().message;
  expect_points(r.value(), s.unique_in_order);
}

TEST(StlPoints, BinaryWhoseHeaderStartsWithSolid) {
  TempDir tmp;
  const Soup s = random_soup(500, true);
  // Even with the word "facet" in the header: the size decides.
  auto r = read_stl_points(
      tmp.write("solid.stl", binary_stl(s.tris, "solid exported by CAD facet normal")));
  ASSERT_TRUE(r.ok()) << r.error().message;
  expect_points(r.value(), s.unique_in_order);
}

TEST(StlPoints, AsciiDeduplicatesExactly) {
  TempDir tmp;
  const Soup s = random_soup(800, false);
  auto r = read_stl_points(tmp.write("soup_ascii.stl", ascii_stl(s.tris)));
  ASSERT_TRUE(r.ok()) << r.error().message;
  expect_points(r.value(), s.unique_in_order);
}

TEST(StlPoints, CubeHasEightCorners) {
  TempDir tmp;
  for (const std::string& content : {binary_stl(cube_triangles()), ascii_stl(cube_triangles())}) {
    auto r = read_stl_points(tmp.write("cube.stl", content));
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->size(), 8u);
  }
}

// Issue 13: a mesh is a surface. The facets come back as faces over the deduplicated
// corners, in the file's order and orientation, through read_scan too.
TEST(StlPoints, FacetsAreFacesOverTheCorners) {
  TempDir tmp;
  const std::vector<Triangle> tris = cube_triangles();
  for (const std::string& content : {binary_stl(tris), ascii_stl(tris)}) {
    auto r = read_scan(tmp.write("cube.stl", content));
    ASSERT_TRUE(r.ok()) << r.error().message;
    ASSERT_EQ(r->triangles.size(), tris.size());
    for (std::size_t t = 0; t < tris.size(); ++t) {
      for (int k = 0; k < 3; ++k) EXPECT_EQ(r->positions[r->triangles[t][k]], tris[t][k]);
    }
    const TriMesh m{r->positions, r->triangles};
    EXPECT_DOUBLE_EQ(mesh_area(m), 6.0);
    EXPECT_DOUBLE_EQ(mesh_volume(m), 1.0);
  }
}

TEST(ObjPoints, FaceLinesAreFacesPolygonsFanTriangulated) {
  TempDir tmp;
  std::string s;
  for (const auto& v : cube_vertices())
    s += "v " + g17(v.x()) + " " + g17(v.y()) + " " + g17(v.z()) + "\n";
  s += "vt 0 0\nvn 0 0 1\n";
  for (const auto& q : cube_quads()) {
    // Mixed corner forms; negative (relative) indices on the last quad.
    s += "f " + std::to_string(q[0] + 1) + "/1 " + std::to_string(q[1] + 1) + "//1 " +
         std::to_string(q[2] + 1) + "/1/1 " + std::to_string(q[3] - 8) + "\n";
  }
  auto r = read_scan(tmp.write("cube.obj", s));
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->size(), 8u);
  ASSERT_EQ(r->triangles.size(), 12u);
  const auto quads = cube_quads();
  for (std::size_t q = 0; q < quads.size(); ++q) {
    EXPECT_EQ(r->triangles[2 * q], (std::array<int, 3>{quads[q][0], quads[q][1], quads[q][2]}));
    EXPECT_EQ(r->triangles[2 * q + 1], (std::array<int, 3>{quads[q][0], quads[q][2], quads[q][3]}));
  }
  const TriMesh m{r->positions, r->triangles};
  EXPECT_DOUBLE_EQ(mesh_volume(m), 1.0);
}

TEST(ObjPoints, VerticesAloneAreNoMesh) {
  TempDir tmp;
  auto r = read_scan(tmp.write("points.obj", "v 1 2 3\nv 4 5 6\nv 7 8 10\n"));
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->size(), 3u);
  EXPECT_FALSE(r->has_faces());
}

TEST(StlPoints, BitwiseDedupKeepsMinusZeroApart) {
  TempDir tmp;
  const std::vector<Triangle> tris = {
      {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(-0.0, 0, 0), Eigen::Vector3d(1, 0, 0)},
      {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 1, 0)}};
  auto r = read_stl_points(tmp.write("zero.stl", binary_stl(tris)));
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->size(), 4u);
  EXPECT_TRUE(std::signbit(r->positions[1].x()));
}

TEST(StlPoints, AsciiMultipleSolidsAndCrLf) {
  TempDir tmp;
  std::string s = ascii_stl({cube_triangles()[0]}) + ascii_stl({cube_triangles()[1]});
  std::string crlf;
  for (char c : s) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  auto r = read_stl_points(tmp.write("two.stl", crlf));
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->size(), 4u);
}

TEST(StlPoints, AsciiWithByteOrderMark) {
  TempDir tmp;
  auto r = read_scan(tmp.write("bom.stl", "\xEF\xBB\xBF" + ascii_stl(cube_triangles())));
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->size(), 8u);
}

TEST(StlPointsErrors, BinaryTruncated) {
  TempDir tmp;
  std::string b = binary_stl(random_soup(10, true).tris);
  b.resize(84 + 50 * 7 + 20);
  const std::string p = tmp.write("cut.stl", b);
  EXPECT_TRUE(IsInputError(
      read_stl_points(p), p,
      {"byte offset 84: ", "header promises 10 triangles (500 bytes from byte offset 84)",
       "the file ends at byte offset 454"}));
}

TEST(StlPointsErrors, BinaryTruncatedWithSolidHeader) {
  TempDir tmp;
  std::string b = binary_stl(random_soup(10, true).tris, "solid but binary");
  b.resize(84 + 50 * 3);
  const std::string p = tmp.write("cut_solid.stl", b);
  EXPECT_TRUE(
      IsInputError(read_stl_points(p), p, {"byte offset 84: ", "header promises 10 triangles"}));
}

TEST(StlPointsErrors, BinaryExtraBytes) {
  TempDir tmp;
  const std::string b = binary_stl(random_soup(4, true).tris) + "junk";
  const std::string p = tmp.write("long.stl", b);
  EXPECT_TRUE(
      IsInputError(read_stl_points(p), p, {"byte offset 284: ", "goes on past the 4 triangles"}));
}

TEST(StlPointsErrors, BinaryShorterThanHeader) {
  TempDir tmp;
  const std::string p = tmp.write("tiny.stl", std::string(40, '\0'));
  EXPECT_TRUE(IsInputError(read_stl_points(p), p, {"byte offset 40: ", "needs an 84-byte header"}));
}

TEST(StlPointsErrors, BinaryZeroTriangles) {
  TempDir tmp;
  const std::string p = tmp.write("zero.stl", binary_stl({}));
  EXPECT_TRUE(IsInputError(read_stl_points(p), p, {"byte offset 80: ", "0 triangles"}));
}

TEST(StlPointsErrors, BinaryNonFinite) {
  TempDir tmp;
  std::vector<Triangle> t = cube_triangles();
  t[5][1].y() = std::numeric_limits<double>::infinity();
  const std::string p = tmp.write("inf.stl", binary_stl(t));
  EXPECT_TRUE(IsInputError(read_stl_points(p), p,
                           {"byte offset 334: ", "triangle 5 has a non-finite coordinate"}));
}

TEST(StlPointsErrors, AsciiStructure) {
  TempDir tmp;
  struct Case {
    std::string body, where, what;
  };
  const Case cases[] = {
      {"solid s\nfacet normal 0 0 1\nvertex 1 2 3\n",
       "line 3: ", "'vertex' outside an 'outer loop'"},
      {"solid s\nfacet normal 0 0 1\nouter loop\nvertex 1 2 3\nvertex 1 2 4\nendloop\n",
       "line 6: ", "a facet with 2 vertices, expected 3"},
      {"solid s\nfacet normal 0 0 1\nouter loop\nvertex 1 2 3\nvertex 1 2 4\nvertex 1 2 5\nvertex "
       "1 2 6\n",
       "line 7: ", "more than 3 vertices"},
      {"solid s\nfacet normal 0 0 1\nouter loop\nvertex 1 2 3\nvertex 1 x 4\n",
       "line 5: ", "vertex coordinate 2: 'x' is not a number"},
      {"solid s\nfacet normal 0 0 1\nouter loop\nvertex 1 2 3\nvertex 1 2\n",
       "line 5: ", "'vertex' with 2 coordinates, needs 3"},
      {"solid s\nfacet normal 0 0 1\nouter loop\nvertex 1 2 nan\n", "line 4: ", "non-finite"},
      {"solid s\nfacet normal 0 0 1\nouter loop\nvertex 1 2 3\n",
       "line 4: ", "ends inside the facet begun on line 3"},
      {"solid s\nhello world\n", "line 2: ", "unexpected 'hello' in an ascii STL"},
      {"solid s\nendsolid s\n", "line 2: ", "has no facets"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.body);
    const std::string p = tmp.write("bad_ascii.stl", c.body);
    EXPECT_TRUE(IsInputError(read_stl_points(p), p, {c.where, c.what}));
  }
}

}  // namespace
}  // namespace bodyskin::iotest
