// read_mesh: OBJ (every face-index form) and STL (merged corners), checked by
// area and volume; the shared MakeHuman body when present.
#include "io/mesh_reader.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "core/tri_mesh.h"
#include "io_test_util.h"

namespace bodyskin::iotest {
namespace {

std::string cube_obj() {
  std::string s = "# unit cube\nmtllib cube.mtl\no cube\n";
  for (const auto& v : cube_vertices())
    s += "v " + g17(v.x()) + " " + g17(v.y()) + " " + g17(v.z()) + "\n";
  s += "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\nusemtl skin\ns 1\n";
  const auto q = cube_quads();
  auto i = [](int k) { return std::to_string(k + 1); };
  auto neg = [](int k) { return std::to_string(k - 8); };  // relative to the 8 vertices so far
  s += "f " + i(q[0][0]) + " " + i(q[0][1]) + " " + i(q[0][2]) + " " + i(q[0][3]) + "\n";
  s += "f " + i(q[1][0]) + "/1 " + i(q[1][1]) + "/2 " + i(q[1][2]) + "/3 " + i(q[1][3]) + "/4\n";
  s +=
      "f " + i(q[2][0]) + "//1 " + i(q[2][1]) + "//1 " + i(q[2][2]) + "//1 " + i(q[2][3]) + "//1\n";
  s += "f " + i(q[3][0]) + "/1/1 " + i(q[3][1]) + "/2/1 " + i(q[3][2]) + "/3/1 " + i(q[3][3]) +
       "/4/1\n";
  s += "f " + neg(q[4][0]) + " " + neg(q[4][1]) + "/2 " + neg(q[4][2]) + "//1 " + neg(q[4][3]) +
       "/4/1\n";
  // The last quad as two triangles.
  s += "f " + i(q[5][0]) + " " + i(q[5][1]) + " " + i(q[5][2]) + "\nf " + i(q[5][0]) + " " +
       i(q[5][2]) + " " + i(q[5][3]) + "\n";
  return s;
}

TEST(ReadMesh, ObjCubeAreaAndVolume) {
  TempDir tmp;
  auto r = read_mesh(tmp.write("cube.obj", cube_obj()));
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->vertices.size(), 8u);
  EXPECT_EQ(r->triangles.size(), 12u);
  EXPECT_NEAR(mesh_area(r.value()), 6.0, 1e-12);
  EXPECT_NEAR(mesh_volume(r.value()), 1.0, 1e-12);
}

TEST(ReadMesh, ObjPolygonIsFanTriangulated) {
  TempDir tmp;
  auto r = read_mesh(
      tmp.write("pent.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0.5 1.5 0\nv 0 1 0\nf 1 2 3 4 5\n"));
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->triangles.size(), 3u);
  EXPECT_EQ(r->triangles[0], (std::array<int, 3>{0, 1, 2}));
  EXPECT_EQ(r->triangles[1], (std::array<int, 3>{0, 2, 3}));
  EXPECT_EQ(r->triangles[2], (std::array<int, 3>{0, 3, 4}));
  EXPECT_NEAR(mesh_area(r.value()), 1.25, 1e-12);
}

TEST(ReadMesh, StlCubeBinaryAndAscii) {
  TempDir tmp;
  for (const std::string& content :
       {binary_stl(cube_triangles()), binary_stl(cube_triangles(), "solid cube"),
        ascii_stl(cube_triangles())}) {
    auto r = read_mesh(tmp.write("cube.stl", content));
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->vertices.size(), 8u);
    EXPECT_EQ(r->triangles.size(), 12u);
    EXPECT_NEAR(mesh_area(r.value()), 6.0, 1e-12);
    EXPECT_NEAR(mesh_volume(r.value()), 1.0, 1e-12);
  }
}

TEST(ReadMeshErrors, ObjFaceIndexOutOfRange) {
  TempDir tmp;
  const std::string p = tmp.write("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 4\n");
  EXPECT_TRUE(IsInputError(read_mesh(p), p,
                           {"line 5: ", "refers to vertex 4 but 3 vertices are defined so far"}));
  const std::string q = tmp.write("neg.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n");
  EXPECT_TRUE(IsInputError(read_mesh(q), q, {"line 4: ", "refers to vertex -4"}));
}

TEST(ReadMeshErrors, ObjFaceIndexZeroAndGarbage) {
  TempDir tmp;
  const std::string p = tmp.write("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
  EXPECT_TRUE(
      IsInputError(read_mesh(p), p, {"line 4: ", "vertex index 0 (OBJ indices start at 1)"}));
  const std::string q = tmp.write("word.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 b 3\n");
  EXPECT_TRUE(IsInputError(read_mesh(q), q, {"line 4: ", "face corner 'b' has no vertex index"}));
  const std::string t = tmp.write("slash.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 /2 3\n");
  EXPECT_TRUE(IsInputError(read_mesh(t), t, {"line 4: ", "face corner '/2' has no vertex index"}));
}

TEST(ReadMeshErrors, ObjFaceWithTooFewCorners) {
  TempDir tmp;
  const std::string p = tmp.write("two.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2\n");
  EXPECT_TRUE(IsInputError(read_mesh(p), p, {"line 5: ", "face has 2 corners, needs at least 3"}));
}

TEST(ReadMeshErrors, ObjWithoutFaces) {
  TempDir tmp;
  const std::string p = tmp.write("nofaces.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
  EXPECT_TRUE(IsInputError(read_mesh(p), p, {"line 3: ", "no faces"}));
}

TEST(ReadMeshErrors, ObjBadVertexLine) {
  TempDir tmp;
  const std::string p = tmp.write("badv.obj", "v 0 0 0\nv 1 0\nf 1 2 1\n");
  EXPECT_TRUE(IsInputError(read_mesh(p), p, {"line 2: ", "vertex has 2 values"}));
}

TEST(ReadMeshErrors, StlTruncated) {
  TempDir tmp;
  std::string b = binary_stl(cube_triangles());
  b.resize(b.size() - 10);
  const std::string p = tmp.write("cut.stl", b);
  EXPECT_TRUE(IsInputError(read_mesh(p), p, {"byte offset 84: ", "header promises 12 triangles"}));
}

TEST(ReadMeshErrors, NotAMeshFormat) {
  TempDir tmp;
  const std::string p = tmp.write("points.xyz", "1 2 3\n");
  EXPECT_TRUE(IsInputError(read_mesh(p), p, {"not a mesh", "OBJ or STL"}));
  const std::string missing = tmp.path("none.obj");
  EXPECT_TRUE(IsInputError(read_mesh(missing), missing, {"cannot open", "No such file"}));
}

TEST(ReadMesh, MakeHumanBody) {
  const std::filesystem::path file =
      std::filesystem::path(BODYSKIN_BODIES_DIR) / "mh_body_neutral.obj";
  auto r = read_mesh(file.string());
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->vertices.size(), 13380u);
  EXPECT_EQ(r->triangles.size(), 2u * 13378u);
  // README: 1.6125 m² and 0.05491 m³.
  EXPECT_NEAR(mesh_area(r.value()), 1.6125, 2e-3);
  EXPECT_NEAR(mesh_volume(r.value()), 0.05491, 2e-4);
}

}  // namespace
}  // namespace bodyskin::iotest
