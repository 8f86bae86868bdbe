// Issue 13, item 1: a mesh is a surface. Closed body meshes as a scanner's software writes
// them (tests/data/meshes: the MakeHuman bodies decimated to 10k and 15k vertices, and
// remeshed with long thin triangles; 15-40 mm between vertices on the torso and legs, mm,
// Y up) reconstruct within 1.5 % of their own area and 1 % of their own volume. From their
// vertices alone (before the change) one in three failed to segment and the others were
// off by up to +7.5 % in area.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "core/axes.h"
#include "core/tri_mesh.h"
#include "io/scan_reader.h"
#include "reconstruct/reconstruct.h"
#include "sanitized.h"
#include "simulate/placement.h"
#include "simulate/pose.h"

namespace bodyskin {
namespace {

namespace fs = std::filesystem;

// The targets of issue 13 for a closed 10k-vertex body mesh.
constexpr double kAreaTolerance = 0.015;
constexpr double kVolumeTolerance = 0.01;

// The options of the tests that reconstruct a mesh several times: in the instrumented
// build (tests/sanitized.h) a coarser sampling, 4x fewer points through the same code.
ReconstructOptions options_for_repeats() {
  ReconstructOptions o;
  if (test::small_inputs()) o.sample.spacing_mm = 5.0;
  return o;
}

std::string mesh_path(const std::string& name) {
  return std::string(BODYSKIN_MESHES_DIR) + "/" + name + ".ply";
}

// The mesh's own area and volume, in mm after the same automatic axes.
struct Truth {
  double area = 0, volume = 0;
};
Truth truth_of(const PointCloud& scan) {
  TriMesh m{scan.positions, scan.triangles};
  auto axes = normalize_axes(m.vertices, Units::kAuto, UpAxis::kAuto);
  EXPECT_TRUE(axes.ok());
  return {mesh_area(m), mesh_volume(m)};
}

void expect_matches_the_mesh(const std::string& name) {
  auto scan = read_scan(mesh_path(name));
  ASSERT_TRUE(scan.ok()) << scan.error().message;
  ASSERT_TRUE(scan->has_faces());
  const Truth truth = truth_of(*scan);
  const std::size_t vertices = scan->size(), triangles = scan->triangles.size();
  auto r = reconstruct(std::move(*scan), {});
  ASSERT_TRUE(r.ok()) << r.error().message;
  // Read as mm, Y up, as the scanner's software writes them.
  EXPECT_EQ(r->axes.units, Units::kMillimetres);
  EXPECT_EQ(r->axes.up, UpAxis::kY);
  const MeshInput& in = r->mesh_input;
  EXPECT_TRUE(in.sampled);
  EXPECT_EQ(in.vertices, vertices);
  EXPECT_EQ(in.triangles, triangles);
  EXPECT_TRUE(in.edges.closed());
  EXPECT_TRUE(in.clean_skipped);
  EXPECT_NEAR(in.area_mm2, truth.area, 1e-9 * truth.area);
  EXPECT_NEAR(in.volume_mm3, truth.volume, 1e-9 * truth.volume);
  EXPECT_EQ(in.spacing_mm, 2.5);
  EXPECT_EQ(r->clean.body.size(), in.samples);
  const SurfaceMeasures& m = r->measures;
  EXPECT_TRUE(m.watertight);
  EXPECT_NEAR(m.area_mm2 / truth.area, 1.0, kAreaTolerance);
  EXPECT_NEAR(m.volume_mm3 / truth.volume, 1.0, kVolumeTolerance);
}

// One mesh in the instrumented quick level; the other eleven in the Release suite and the
// long level (ScannerMeshes/..., LONG_TESTS in tools/run-sanitizers.sh).
TEST(MeshInput, DecimatedNeutralBodyOfTenThousandVertices) {
  expect_matches_the_mesh("mh_neutral_10k");
}

class ScannerMesh : public ::testing::TestWithParam<std::string> {};

TEST_P(ScannerMesh, AreaAndVolumeOfTheMeshItself) { expect_matches_the_mesh(GetParam()); }

std::vector<std::string> other_meshes() {
  std::vector<std::string> names;
  for (const char* body : {"raw", "neutral", "female", "male"}) {
    for (const char* kind : {"10k", "15k", "thin"}) {
      const std::string n = std::string("mh_") + body + "_" + kind;
      if (n != "mh_neutral_10k") names.push_back(n);
    }
  }
  return names;
}

INSTANTIATE_TEST_SUITE_P(ScannerMeshes, ScannerMesh, ::testing::ValuesIn(other_meshes()),
                         [](const auto& p) { return p.param; });

// Issue 13, point 3, as a scanner's software writes it: decimated bodies with the arms
// raised to about horizontal (swing_arms -50, a T-pose), as meshes. Before the joins over
// held-out arms were reworked (the head's rows level from 1.25x the arm rings' top, not 2x;
// the arms' openings in the head field filled along chords; the front of an arm's root
// given to the arm) the shoulders between armpit and neck came out 20-30 % over their
// area, the whole +2.4 % (raw) and +1.7 % (male); measured now +1.1 % and +1.0 %, volume
// within 0.2 %. (The 1.95 m versions of the same two bodies are still +1.6-1.9 %:
// tools/evaluate_corpus.)
TEST(MeshInput, TPoseMeshesAreWithinTheTargets) {
  // One body with small inputs (tests/sanitized.h): the same code, half the reconstructions.
  for (const char* name : test::small_inputs()
                              ? std::vector<const char*>{"mh_raw_15k"}
                              : std::vector<const char*>{"mh_raw_15k", "mh_male_15k"}) {
    SCOPED_TRACE(name);
    auto scan = read_scan(mesh_path(name));
    ASSERT_TRUE(scan.ok()) << scan.error().message;
    TriMesh m{scan->positions, scan->triangles};
    ASSERT_TRUE(normalize_axes(m.vertices, Units::kAuto, UpAxis::kAuto).ok());
    stand_in_scanner(m, {});
    swing_arms(m, -50);
    const double area = mesh_area(m), volume = mesh_volume(m);
    PointCloud posed;
    posed.positions = m.vertices;
    posed.triangles = m.triangles;
    auto r = reconstruct(std::move(posed), {});
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_TRUE(r->segmentation.landmarks.arms_held_out);
    EXPECT_TRUE(r->measures.watertight);
    std::cout << "[ t-pose mesh ] " << name << ": area " << 100 * (r->measures.area_mm2 / area - 1)
              << " %, volume " << 100 * (r->measures.volume_mm3 / volume - 1) << " %\n";
    EXPECT_NEAR(r->measures.area_mm2 / area, 1.0, kAreaTolerance);
    EXPECT_NEAR(r->measures.volume_mm3 / volume, 1.0, kVolumeTolerance);
  }
}

// The same triangles written as binary STL and as OBJ (each reader's faces) give exactly
// the surface the PLY gives: the sampling depends on the triangles' corners and order only.
TEST(MeshInput, StlObjAndPlyOfOneMeshGiveTheSameSurface) {
  auto ply = read_scan(mesh_path("mh_female_10k"));
  ASSERT_TRUE(ply.ok()) << ply.error().message;
  const fs::path dir =
      fs::temp_directory_path() / ("bodyskin_mesh_input_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path stl = dir / "female.stl", obj = dir / "female.obj";
  {
    std::ofstream s(stl, std::ios::binary);
    s << std::string(80, ' ');
    const auto count = static_cast<std::uint32_t>(ply->triangles.size());
    s.write(reinterpret_cast<const char*>(&count), 4);
    for (const auto& t : ply->triangles) {
      float rec[12] = {0, 0, 0};
      for (int k = 0; k < 3; ++k)
        for (int c = 0; c < 3; ++c)
          rec[3 + 3 * k + c] = static_cast<float>(ply->positions[t[k]][c]);
      s.write(reinterpret_cast<const char*>(rec), sizeof rec);
      s.write("\0\0", 2);
    }
    std::ofstream o(obj);
    o.precision(17);  // the doubles exactly
    for (const auto& p : ply->positions) o << "v " << p.x() << " " << p.y() << " " << p.z() << "\n";
    for (const auto& t : ply->triangles)
      o << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
  }
  auto from_ply = reconstruct(std::move(*ply), options_for_repeats());
  ASSERT_TRUE(from_ply.ok()) << from_ply.error().message;
  for (const fs::path& p : {stl, obj}) {
    SCOPED_TRACE(p.string());
    auto scan = read_scan(p.string());
    ASSERT_TRUE(scan.ok()) << scan.error().message;
    auto r = reconstruct(std::move(*scan), options_for_repeats());
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->mesh_input.samples, from_ply->mesh_input.samples);
    EXPECT_EQ(r->measures.area_mm2, from_ply->measures.area_mm2);
    EXPECT_EQ(r->measures.volume_mm3, from_ply->measures.volume_mm3);
  }
  fs::remove_all(dir);
}

// A mesh with holes is no closed surface: it may hold more than the body (a scanner's
// software can leave a floor or a wall in), so it goes through the clean stage like a
// cloud. Its surface is still what is sampled.
TEST(MeshInput, AnOpenMeshIsCleanedAClosedOneIsNot) {
  auto scan = read_scan(mesh_path("mh_male_10k"));
  ASSERT_TRUE(scan.ok()) << scan.error().message;
  PointCloud open = *scan;
  open.triangles.resize(open.triangles.size() - 3);  // the last three triangles gone
  auto closed = reconstruct(std::move(*scan), options_for_repeats());
  auto holed = reconstruct(std::move(open), options_for_repeats());
  ASSERT_TRUE(closed.ok()) << closed.error().message;
  ASSERT_TRUE(holed.ok()) << holed.error().message;
  EXPECT_TRUE(closed->mesh_input.clean_skipped);
  EXPECT_FALSE(holed->mesh_input.clean_skipped);
  EXPECT_FALSE(holed->mesh_input.edges.closed());
  EXPECT_GT(holed->mesh_input.edges.open, 0u);
  EXPECT_EQ(closed->clean.report.kept, closed->mesh_input.samples);
  EXPECT_EQ(holed->clean.report.input, holed->mesh_input.samples);
  EXPECT_NEAR(holed->measures.volume_mm3 / closed->measures.volume_mm3, 1.0, 0.005);
}

// --vertices-only (use_faces false): the vertices are the points, as before issue 13, and
// they are too sparse and too uneven for the later stages: the clean stage's wall filter,
// its voxel threshold set by the dense hands and face, drops most of the torso, and what is
// left is no standing body.
TEST(MeshInput, WithoutItsFacesTheDecimatedBodyIsTooSparseToReconstruct) {
  auto scan = read_scan(mesh_path("mh_raw_15k"));
  ASSERT_TRUE(scan.ok()) << scan.error().message;
  ReconstructOptions o;
  o.sample.use_faces = false;
  auto r = reconstruct(std::move(*scan), o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("segment: not a standing human"), std::string::npos)
      << r.error().message;
}

}  // namespace
}  // namespace bodyskin
