#include "exporters/mesh/mesh_export.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "chordal_sampler.h"
#include "io/mesh_reader.h"
#include "io/scan_reader.h"
#include "measure/measure.h"
#include "reconstruct/reconstruct.h"
#include "sample_body.h"
#include "test_files.h"
#include "test_surfaces.h"

namespace bodyskin {
namespace {

namespace fs = std::filesystem;
using Eigen::Vector3d;
using test::files_in;
using test::scratch_dir;
using test::slurp;

// The tessellation as STL stores it: every coordinate rounded to float.
TriMesh rounded_to_float(const TriMesh& m) {
  TriMesh r = m;
  for (Vector3d& v : r.vertices) v = v.cast<float>().cast<double>();
  return r;
}

// ---------------------------------------------------------------- the sample body

struct Body {
  PatchSurface surface;
  SurfaceMeasures measures;
  Tessellation tess;  // at 0.1 mm, the export default
};

class SampleBody : public ::testing::Test {
 protected:
  static constexpr double kTolerance = 0.1;
  static void SetUpTestSuite() {
    test::SampleSurface sample = test::reconstruct_sample();
    body_ = new Body{std::move(sample.surface), sample.measures, {}};
    body_->tess = tessellate_adaptive(body_->surface, kTolerance);
    dir_ = new fs::path(scratch_dir("body"));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete body_;
    delete dir_;
  }
  static Body* body_;
  static fs::path* dir_;
};
Body* SampleBody::body_ = nullptr;
fs::path* SampleBody::dir_ = nullptr;

TEST_F(SampleBody, AdaptiveTessellationIsClosedAndWithinTolerance) {
  const Tessellation& t = body_->tess;
  const test::MeshTopology top = test::topology(t.mesh);
  EXPECT_EQ(top.boundary_edges, 0);
  EXPECT_EQ(top.nonmanifold_edges, 0);
  EXPECT_EQ(top.degenerate_triangles, 0);
  EXPECT_EQ(top.euler, 2);
  // Denser than the counts were chosen with (tessellate.h, "Sampling"): 15 points more
  // per triangle, strips included.
  const test::ChordalSample e = test::sample_chordal_error(body_->surface, t, 4);
  EXPECT_LE(e.max_distance, kTolerance);
  EXPECT_LT(e.max_vertex_error, 1e-9);
  // Every surface point within the tolerance: the volume differs by at most tolerance x area.
  const double da = mesh_area(t.mesh) - body_->measures.area_mm2;
  const double dv = mesh_volume(t.mesh) - body_->measures.volume_mm3;
  EXPECT_LE(std::abs(dv), kTolerance * body_->measures.area_mm2);
  EXPECT_LT(std::abs(da), 1e-3 * body_->measures.area_mm2);
  int lo = kMaxSideSegments, hi = 1;
  for (const auto& g : t.patch_grid) {
    lo = std::min({lo, g[0], g[1]});
    hi = std::max({hi, g[0], g[1]});
  }
  EXPECT_LT(lo, hi);  // adaptive: not one count everywhere
  std::printf(
      "body at %.2f mm: %zu patches, %zu triangles, segments per side %d..%d; sampled error "
      "%.3f mm; area %+.2e, volume %+.2e relative to the quadrature\n",
      kTolerance, t.patch_grid.size(), t.mesh.triangles.size(), lo, hi, e.max_distance,
      da / body_->measures.area_mm2, dv / body_->measures.volume_mm3);
}

// Edges shorter than one 14-bit Draco quantization step of the body (0.11 mm on 1.8 m): their
// ends decode onto each other, giving degenerate and, once welded, non-manifold triangles.
// Next to collapsed sides the grid lines are thinned (tessellate.h, "Thinned lines"): there
// such edges are rare (with every grid point kept there were ~1,900 on this body; those left
// are mostly strip edges from a side's first point to the first grid line). Elsewhere they
// come from patches whose parametrization crowds its points and are counted, not bounded.
TEST_F(SampleBody, FewEdgesNextToPolesAreShorterThanADracoStep) {
  const Tessellation& t = body_->tess;
  constexpr double kDracoStep = 0.11;  // mm
  std::vector<char> pole(body_->surface.patches.size(), 0);
  for (std::size_t p = 0; p < pole.size(); ++p) {
    for (int s = 0; s < 4; ++s) pole[p] |= side_is_degenerate(body_->surface.patches[p], s);
  }
  std::map<std::pair<int, int>, bool> edges;  // edge: on a patch with a collapsed side
  for (std::size_t i = 0; i < t.mesh.triangles.size(); ++i) {
    const auto& tri = t.mesh.triangles[i];
    for (int k = 0; k < 3; ++k) {
      const int a = tri[k], b = tri[(k + 1) % 3];
      edges[{std::min(a, b), std::max(a, b)}] |=
          pole[static_cast<std::size_t>(t.triangle_patch[i])] != 0;
    }
  }
  int short_edges = 0, short_at_poles = 0;
  double shortest = 1e300;
  for (const auto& [e, at_pole] : edges) {
    const double len = (t.mesh.vertices[e.first] - t.mesh.vertices[e.second]).norm();
    short_edges += len < kDracoStep;
    short_at_poles += len < kDracoStep && at_pole;
    shortest = std::min(shortest, len);
  }
  const int pole_patches = static_cast<int>(std::count(pole.begin(), pole.end(), 1));
  EXPECT_LE(short_at_poles, pole_patches);  // fewer than one per such patch
  std::printf(
      "edges: %zu, shorter than %.2f mm: %d (%d on the %d patches with a collapsed side); "
      "shortest %.4f mm\n",
      edges.size(), kDracoStep, short_edges, short_at_poles, pole_patches, shortest);

  // The thinned lines' triangles, sampled four times denser than they were chosen with.
  Tessellation at_poles;
  at_poles.mesh.vertices = t.mesh.vertices;
  for (std::size_t i = 0; i < t.mesh.triangles.size(); ++i) {
    if (!pole[static_cast<std::size_t>(t.triangle_patch[i])]) continue;
    at_poles.mesh.triangles.push_back(t.mesh.triangles[i]);
    at_poles.triangle_patch.push_back(t.triangle_patch[i]);
    at_poles.triangle_uvs.push_back(t.triangle_uvs[i]);
  }
  const test::ChordalSample e = test::sample_chordal_error(body_->surface, at_poles, 24);
  EXPECT_LE(e.max_distance, kTolerance);
  std::printf("patches with a collapsed side: %zu triangles, sampled error %.3f mm\n",
              at_poles.mesh.triangles.size(), e.max_distance);
}

TEST_F(SampleBody, StlReadsBackWithTheSameTrianglesAreaAndVolume) {
  const fs::path path = *dir_ / "body.stl";
  ASSERT_TRUE(write_stl(path.string(), body_->tess, "neutral_scan").ok());
  const std::string bytes = slurp(path);
  EXPECT_EQ(bytes.size(), 84 + 50 * body_->tess.mesh.triangles.size());
  EXPECT_EQ(bytes.substr(0, 8), "bodyskin");
  EXPECT_NE(bytes.substr(0, 80).find("neutral_scan"), std::string::npos);

  auto back = read_mesh(path.string());
  ASSERT_TRUE(back.ok()) << back.error().message;
  const TriMesh want = rounded_to_float(body_->tess.mesh);
  EXPECT_EQ(back->triangles.size(), want.triangles.size());
  EXPECT_EQ(back->vertices.size(), want.vertices.size());  // welded again by the reader
  EXPECT_NEAR(mesh_area(*back), mesh_area(want), 1e-12 * mesh_area(want));
  EXPECT_NEAR(mesh_volume(*back), mesh_volume(want), 1e-12 * mesh_volume(want));
  EXPECT_EQ(test::topology(*back).boundary_edges, 0);
}

TEST_F(SampleBody, ObjReadsBackWithGroupsPerSegment) {
  const fs::path path = *dir_ / "body.obj";
  const Tessellation& t = body_->tess;
  ASSERT_TRUE(write_obj(path.string(), t, body_->surface).ok());
  auto back = read_mesh(path.string());
  ASSERT_TRUE(back.ok()) << back.error().message;
  ASSERT_EQ(back->vertices.size(), t.mesh.vertices.size());
  ASSERT_EQ(back->triangles.size(), t.mesh.triangles.size());
  double worst = 0;
  for (std::size_t v = 0; v < t.mesh.vertices.size(); ++v) {
    worst = std::max(worst, (back->vertices[v] - t.mesh.vertices[v]).cwiseAbs().maxCoeff());
  }
  EXPECT_LE(worst, 0.5e-6 * (1 + 1e-9));  // six decimals, correctly rounded
  // 1e-6 mm on ~1 m coordinates: area and volume to ~1e-9 relative.
  EXPECT_NEAR(mesh_area(*back), mesh_area(t.mesh), 1e-8 * mesh_area(t.mesh));
  EXPECT_NEAR(mesh_volume(*back), mesh_volume(t.mesh), 1e-8 * mesh_volume(t.mesh));
  EXPECT_EQ(test::topology(*back).boundary_edges, 0);

  // Groups: each segment's faces under its own o/g lines, normals indexed like vertices.
  std::map<std::string, std::size_t> faces, want;
  for (std::size_t i = 0; i < t.triangle_patch.size(); ++i) {
    ++want[to_string(
        body_->surface.patches[static_cast<std::size_t>(t.triangle_patch[i])].segment)];
  }
  std::istringstream in(slurp(path));
  std::string line, group, object;
  std::size_t normals = 0, bad_faces = 0;
  while (std::getline(in, line)) {
    if (line.rfind("o ", 0) == 0) object = line.substr(2);
    if (line.rfind("g ", 0) == 0) group = line.substr(2);
    if (line.rfind("vn ", 0) == 0) ++normals;
    if (line.rfind("f ", 0) == 0) {
      ++faces[group];
      bad_faces += object != group;
      std::istringstream f(line.substr(2));
      std::string corner;
      while (f >> corner) {
        const auto s = corner.find("//");
        bad_faces += s == std::string::npos || corner.substr(0, s) != corner.substr(s + 2);
      }
    }
  }
  EXPECT_EQ(normals, t.normals.size());
  EXPECT_EQ(bad_faces, 0u);
  EXPECT_EQ(faces, want);
  EXPECT_GE(want.size(), 6u);  // head, torso, two arms, two legs
}

// ---------------------------------------------------------------- failures

Tessellation small_tessellation() { return tessellate_uniform(test::make_cube(10, {0, 0, 0}), 8); }

// Issue 11, 17: the triangle budget. The estimate from a sample of patches is the real
// count within 10 % (measured: 826,525 for 762,760 at 0.1 mm, +8.4 %; it counts no
// thinned lines), and the tolerance an over-budget error suggests does fit.
TEST_F(SampleBody, TriangleEstimateIsCloseAndTheSuggestedToleranceFits) {
  const std::size_t real = body_->tess.mesh.triangles.size();
  const std::size_t estimate = estimate_adaptive_triangles(body_->surface, kTolerance);
  EXPECT_NEAR(static_cast<double>(estimate) / static_cast<double>(real), 1.0, 0.10)
      << estimate << " vs " << real;
  EXPECT_TRUE(check_triangle_budget(body_->surface, kTolerance).ok());
  // A budget of half the real count: refused, with a tolerance that fits it.
  const std::size_t budget = real / 2;
  Status s = check_triangle_budget(body_->surface, kTolerance, budget);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ExitCode::kUsage);
  const std::string& m = s.error().message;
  const std::string key = "a tolerance of ";
  ASSERT_NE(m.find(key), std::string::npos) << m;
  const double fits = std::stod(m.substr(m.find(key) + key.size()));
  EXPECT_GT(fits, kTolerance);
  EXPECT_TRUE(check_triangle_budget(body_->surface, fits, budget).ok()) << m;
  EXPECT_LE(tessellate_adaptive(body_->surface, fits, false).mesh.triangles.size(), budget) << m;
}

TEST(MeshExport, MissingDirectoryIsAnOutputErrorAndLeavesNothing) {
  const fs::path d = scratch_dir("missing");
  const Tessellation t = small_tessellation();
  const PatchSurface cube = test::make_cube(10, {0, 0, 0});
  const std::string stl = (d / "no" / "body.stl").string(), obj = (d / "no" / "body.obj").string();
  Status s = write_stl(stl, t, "x");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ExitCode::kOutput);
  EXPECT_NE(s.error().message.find(stl), std::string::npos);
  s = write_obj(obj, t, cube);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ExitCode::kOutput);
  EXPECT_NE(s.error().message.find(obj), std::string::npos);
  EXPECT_EQ(files_in(d), 0u);
  fs::remove_all(d);
}

TEST(MeshExport, UnwritableDirectoryIsAnOutputError) {
  // Root writes through permission bits, so for root use sysfs, which refuses new files to
  // everyone; otherwise a directory made read-only here.
  const fs::path d = scratch_dir("readonly");
  std::string stl = (d / "body.stl").string(), obj = (d / "body.obj").string();
  if (::geteuid() == 0) {
    ASSERT_TRUE(fs::exists("/sys")) << "need sysfs for the root case";
    stl = "/sys/bodyskin_body.stl";
    obj = "/sys/bodyskin_body.obj";
  } else {
    fs::permissions(d, fs::perms::owner_read | fs::perms::owner_exec);
  }
  const Status a = write_stl(stl, small_tessellation(), "x");
  const Status b = write_obj(obj, small_tessellation(), test::make_cube(10, {0, 0, 0}));
  fs::permissions(d, fs::perms::owner_all);
  for (const Status* s : {&a, &b}) {
    ASSERT_FALSE(s->ok());
    EXPECT_EQ(s->error().code, ExitCode::kOutput);
  }
  EXPECT_FALSE(fs::exists(stl));
  EXPECT_FALSE(fs::exists(obj));
  fs::remove_all(d);
}

TEST(MeshExport, FailedWriteIsAnOutputErrorAndLeavesNothing) {
  // A file-size limit fails writes past 4 KiB (EFBIG) as a full disk would (ENOSPC).
  const fs::path d = scratch_dir("full");
  const Tessellation t = small_tessellation();  // 768 triangles: 38 kB of STL
  const PatchSurface cube = test::make_cube(10, {0, 0, 0});
  Status a = ok_status(), b = ok_status();
  {
    const test::FileSizeLimit limit(4096);
    ASSERT_TRUE(limit.ok());
    a = write_stl((d / "body.stl").string(), t, "x");
    b = write_obj((d / "body.obj").string(), t, cube);
  }
  for (const Status* s : {&a, &b}) {
    ASSERT_FALSE(s->ok());
    EXPECT_EQ(s->error().code, ExitCode::kOutput);
  }
  EXPECT_NE(a.error().message.find("body.stl"), std::string::npos);
  EXPECT_NE(b.error().message.find("body.obj"), std::string::npos);
  EXPECT_EQ(files_in(d), 0u);
  fs::remove_all(d);
}

}  // namespace
}  // namespace bodyskin
