#include "exporters/gltf/gltf_export.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <set>

#include "gltf_read_back.h"
#include "io/scan_reader.h"
#include "reconstruct/reconstruct.h"
#include "sample_body.h"
#include "test_files.h"
#include "test_surfaces.h"

namespace bodyskin {
namespace {

namespace fs = std::filesystem;
using test::files_in;
using test::rel;
using test::scratch_dir;

struct Body {
  PatchSurface surface;
  SurfaceMeasures measures;
  Tessellation tess;
};

// The sample body, tessellated at 0.5 mm: the files' structure does not depend on the
// tolerance, and the welding checks below run in a few seconds at this size. (The node
// check, tests/exporters/gltf/js, runs on the 0.1 mm default.)
class GltfSampleBody : public ::testing::Test {
 protected:
  static constexpr double kTolerance = 0.5;  // mm, chordal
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
  static ExportInput input() { return {&body_->surface, &body_->measures, "neutral_scan", {}}; }

  // Structure, extras, and the primitives welded back into one closed mesh whose area
  // and volume are the tessellation's (to float rounding, or Draco's quantization).
  static void check(const test::ReadGltf& g, double tolerance, bool quantized) {
    ASSERT_TRUE(g.error.empty()) << g.error;
    const auto& asset = g.json.at("asset");
    EXPECT_EQ(asset.at("version"), "2.0");
    EXPECT_EQ(asset.at("generator"), "bodyskin");
    const auto& extras = asset.at("extras");
    EXPECT_EQ(extras.at("product"), "neutral_scan");
    EXPECT_DOUBLE_EQ(extras.at("area_m2").get<double>(), body_->measures.area_mm2 * 1e-6);
    EXPECT_DOUBLE_EQ(extras.at("volume_m3").get<double>(), body_->measures.volume_mm3 * 1e-9);
    for (Segment s : kAllSegments) {
      EXPECT_DOUBLE_EQ(extras.at("segment_area_m2").at(to_string(s)).get<double>(),
                       body_->measures.segment_area_mm2[index_of(s)] * 1e-6);
    }
    // One node, mesh and primitive per segment, under the root node.
    std::set<std::string> names, nodes;
    for (const auto& p : g.primitives) names.insert(p.name);
    for (const auto& n : g.json.at("nodes")) nodes.insert(n.at("name").get<std::string>());
    EXPECT_EQ(g.primitives.size(), static_cast<std::size_t>(kSegmentCount));
    EXPECT_EQ(g.json.at("nodes")[0].at("children").size(), static_cast<std::size_t>(kSegmentCount));
    for (Segment s : kAllSegments) {
      EXPECT_TRUE(names.count(to_string(s))) << to_string(s);
      EXPECT_TRUE(nodes.count(to_string(s))) << to_string(s);
    }
    for (const auto& p : g.primitives) {
      EXPECT_EQ(p.normals.size(), p.positions.size());
      for (std::size_t i = 0; i < p.normals.size(); i += 3) {
        const double len = std::hypot(p.normals[i], p.normals[i + 1], p.normals[i + 2]);
        ASSERT_NEAR(len, 1.0, 1e-3) << p.name;
      }
    }
    const TriMesh welded = test::weld_exact(g.primitives);
    const test::MeshTopology top = test::topology(welded);
    EXPECT_EQ(top.boundary_edges, 0);
    EXPECT_EQ(top.nonmanifold_edges, 0);
    EXPECT_EQ(top.euler, 2);
    const std::size_t lost = body_->tess.mesh.triangles.size() - welded.triangles.size();
    if (quantized) {
      EXPECT_LT(lost, welded.triangles.size() / 100);  // 0.2 % seen
      std::printf("quantization merged vertices: %zu of %zu triangles dropped\n", lost,
                  body_->tess.mesh.triangles.size());
    } else {
      EXPECT_EQ(lost, 0u);
    }
    EXPECT_LT(rel(mesh_area(welded) * 1e6, mesh_area(body_->tess.mesh)), tolerance);
    EXPECT_LT(rel(mesh_volume(welded) * 1e9, mesh_volume(body_->tess.mesh)), tolerance);
    // And the report's figures, to the tessellation's error: every surface point within the
    // tolerance bounds the volume error by tolerance x area (the file's rounding adds far
    // less); the area is inscribed and closer.
    EXPECT_LT(rel(mesh_area(welded) * 1e6, body_->measures.area_mm2), 1e-3);
    EXPECT_LE(std::abs(mesh_volume(welded) * 1e9 - body_->measures.volume_mm3),
              kTolerance * body_->measures.area_mm2);
  }

  static Body* body_;
  static fs::path* dir_;
};
Body* GltfSampleBody::body_ = nullptr;
fs::path* GltfSampleBody::dir_ = nullptr;

TEST_F(GltfSampleBody, PlainGlbReadsBackClosed) {
  const std::string path = (*dir_ / "plain.glb").string();
  ASSERT_TRUE(write_gltf(path, body_->tess, body_->surface, input(), {true, false, 14}).ok());
  const test::ReadGltf g = test::read_plain(path, true);
  check(g, 1e-6, false);  // float32 positions
  EXPECT_FALSE(g.json.contains("extensionsUsed"));
}

TEST_F(GltfSampleBody, PlainGltfWritesItsBinBesideIt) {
  const std::string path = (*dir_ / "my body.gltf").string();
  ASSERT_TRUE(write_gltf(path, body_->tess, body_->surface, input(), {false, false, 14}).ok());
  EXPECT_TRUE(fs::exists(*dir_ / "my body.bin"));
  const test::ReadGltf g = test::read_plain(path, false);
  check(g, 1e-6, false);
  EXPECT_EQ(g.json.at("buffers")[0].at("uri"), "my%20body.bin");
}

TEST_F(GltfSampleBody, DracoGlbDecodesClosedOnOneQuantizationGrid) {
  const std::string path = (*dir_ / "draco.glb").string();
  ASSERT_TRUE(write_gltf(path, body_->tess, body_->surface, input(), {true, true, 14}).ok());
  const test::ReadGltf g = test::read_draco_glb(path);
  // Exact welding works because every primitive is quantized on the same grid. The
  // quantization (0.11 mm steps) adds noise to area and volume (below 1e-3) and merges the
  // few vertices closer than a step (their triangles vanish).
  check(g, 1e-3, true);
  EXPECT_EQ(g.json.at("extensionsUsed"), nlohmann::json::array({"KHR_draco_mesh_compression"}));
  EXPECT_EQ(g.json.at("extensionsRequired"), nlohmann::json::array({"KHR_draco_mesh_compression"}));
  // Accessors: no bufferView, counts and bounds of the decoded data.
  const auto& acc = g.json.at("accessors");
  std::size_t k = 0;
  for (const auto& mesh : g.json.at("meshes")) {
    const auto& p = mesh.at("primitives")[0];
    const auto& pos = acc.at(p.at("attributes").at("POSITION").get<std::size_t>());
    const auto& ind = acc.at(p.at("indices").get<std::size_t>());
    EXPECT_FALSE(pos.contains("bufferView"));
    EXPECT_FALSE(ind.contains("bufferView"));
    const test::ReadPrimitive& rp = g.primitives[k++];
    EXPECT_EQ(pos.at("count").get<std::size_t>(), rp.positions.size() / 3);
    EXPECT_EQ(ind.at("count").get<std::size_t>(), rp.indices.size());
    for (int c = 0; c < 3; ++c) {
      float lo = rp.positions[c], hi = rp.positions[c];
      for (std::size_t i = static_cast<std::size_t>(c); i < rp.positions.size(); i += 3) {
        lo = std::min(lo, rp.positions[i]);
        hi = std::max(hi, rp.positions[i]);
      }
      EXPECT_EQ(pos.at("min")[c].get<float>(), lo);
      EXPECT_EQ(pos.at("max")[c].get<float>(), hi);
    }
  }
  // Compression pays: the Draco file is much smaller than the plain one.
  const std::string plain = (*dir_ / "plain_for_size.glb").string();
  ASSERT_TRUE(write_gltf(plain, body_->tess, body_->surface, input(), {true, false, 14}).ok());
  EXPECT_GT(static_cast<double>(fs::file_size(plain)) / static_cast<double>(fs::file_size(path)),
            4.0);
}

TEST_F(GltfSampleBody, CoarserDracoBitsGiveASmallerFile) {
  const std::string a = (*dir_ / "b11.glb").string(), b = (*dir_ / "b16.glb").string();
  ASSERT_TRUE(write_gltf(a, body_->tess, body_->surface, input(), {true, true, 11}).ok());
  ASSERT_TRUE(write_gltf(b, body_->tess, body_->surface, input(), {true, true, 16}).ok());
  EXPECT_LT(fs::file_size(a), fs::file_size(b));
}

// ---------------------------------------------------------------- failures

struct Small {
  PatchSurface surface = test::make_cube(10, {0, 0, 0});
  SurfaceMeasures measures = measure_surface(surface);
  Tessellation tess = tessellate_uniform(surface, 16);  // 3,072 triangles: 100 kB plain
  ExportInput input() const { return {&surface, &measures, "cube", {}}; }
};

TEST(GltfExport, MissingDirectoryIsAnOutputErrorAndLeavesNothing) {
  const fs::path d = scratch_dir("missing");
  const Small s;
  for (bool binary : {true, false}) {
    for (bool draco : {true, false}) {
      const std::string path = (d / "no" / (binary ? "x.glb" : "x.gltf")).string();
      const Status st = write_gltf(path, s.tess, s.surface, s.input(), {binary, draco, 14});
      ASSERT_FALSE(st.ok());
      EXPECT_EQ(st.error().code, ExitCode::kOutput);
      EXPECT_NE(st.error().message.find(path), std::string::npos) << st.error().message;
    }
  }
  EXPECT_EQ(files_in(d), 0u);
  fs::remove_all(d);
}

TEST(GltfExport, UnwritableDirectoryIsAnOutputError) {
  // Root writes through permission bits, so for root use sysfs, which refuses new files to
  // everyone; otherwise a directory made read-only here.
  const fs::path d = scratch_dir("readonly");
  fs::path base = d;
  if (::geteuid() == 0) {
    ASSERT_TRUE(fs::exists("/sys")) << "need sysfs for the root case";
    base = "/sys";
  } else {
    fs::permissions(d, fs::perms::owner_read | fs::perms::owner_exec);
  }
  const Small s;
  const Status a = write_gltf((base / "bodyskin_x.glb").string(), s.tess, s.surface, s.input(),
                              {true, true, 14});
  const Status b = write_gltf((base / "bodyskin_x.gltf").string(), s.tess, s.surface, s.input(),
                              {false, false, 14});
  fs::permissions(d, fs::perms::owner_all);
  for (const Status* st : {&a, &b}) {
    ASSERT_FALSE(st->ok());
    EXPECT_EQ(st->error().code, ExitCode::kOutput);
  }
  for (const char* f : {"bodyskin_x.glb", "bodyskin_x.gltf", "bodyskin_x.bin"}) {
    EXPECT_FALSE(fs::exists(base / f)) << f;
  }
  fs::remove_all(d);
}

TEST(GltfExport, FailedWriteIsAnOutputErrorAndLeavesNothing) {
  // A file-size limit fails writes past 4 KiB (EFBIG) as a full disk would (ENOSPC):
  // the .bin of a .gltf is the file that fails, and neither file may stay.
  const fs::path d = scratch_dir("full");
  const Small s;
  Status a = ok_status(), b = ok_status();
  {
    const test::FileSizeLimit limit(4096);
    ASSERT_TRUE(limit.ok());
    a = write_gltf((d / "x.glb").string(), s.tess, s.surface, s.input(), {true, false, 14});
    b = write_gltf((d / "y.gltf").string(), s.tess, s.surface, s.input(), {false, false, 14});
  }
  for (const Status* st : {&a, &b}) {
    ASSERT_FALSE(st->ok());
    EXPECT_EQ(st->error().code, ExitCode::kOutput);
  }
  EXPECT_NE(a.error().message.find("x.glb"), std::string::npos);
  EXPECT_NE(b.error().message.find("y.bin"), std::string::npos);
  EXPECT_EQ(files_in(d), 0u);
  fs::remove_all(d);
}

TEST(GltfExport, DracoBitsOutOfRangeIsAUsageError) {
  const fs::path d = scratch_dir("bits");
  const Small s;
  for (int bits : {0, 31}) {
    const Status st =
        write_gltf((d / "x.glb").string(), s.tess, s.surface, s.input(), {true, true, bits});
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, ExitCode::kUsage);
  }
  EXPECT_EQ(files_in(d), 0u);
  fs::remove_all(d);
}

}  // namespace
}  // namespace bodyskin
