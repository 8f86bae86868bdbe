#include "cli/debug_output.h"

#include <cstdio>
#include <filesystem>
#include <string>

#include "core/atomic_file.h"
#include "io/ply_writer.h"
#include "tessellate/tessellate.h"

namespace bodyskin::cli {

namespace {

void put_vertex(AtomicOutput& f, const Eigen::Vector3d& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "v %.4f %.4f %.4f\n", p.x(), p.y(), p.z());
  f.write(buf);
}

Status write_quadmesh(const std::string& path, const QuadMesh& m,
                      const std::vector<Eigen::Vector3d>& vertices) {
  auto f = AtomicOutput::create(path);
  BODYSKIN_TRY(f);
  for (const auto& v : vertices) put_vertex(*f, v);
  for (Segment s : kAllSegments) {
    f->write(std::string("g ") + to_string(s) + "\n");
    for (std::size_t q = 0; q < m.quads.size(); ++q) {
      if (m.quad_segment[q] != s) continue;
      const auto& c = m.quads[q];
      if (c[0] == c[1]) {
        f->write("f " + std::to_string(c[1] + 1) + " " + std::to_string(c[2] + 1) + " " +
                 std::to_string(c[3] + 1) + "\n");
      } else {
        f->write("f " + std::to_string(c[0] + 1) + " " + std::to_string(c[1] + 1) + " " +
                 std::to_string(c[2] + 1) + " " + std::to_string(c[3] + 1) + "\n");
      }
    }
  }
  return f->commit();
}

Status write_control_nets(const std::string& path, const PatchSurface& s) {
  auto f = AtomicOutput::create(path);
  BODYSKIN_TRY(f);
  for (const Patch& p : s.patches) {
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) put_vertex(*f, p.cp[i][j]);
    }
  }
  for (std::size_t k = 0; k < s.patches.size(); ++k) {
    const std::size_t base = 16 * k + 1;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        const std::size_t a = base + 4 * i + j;
        f->write("f " + std::to_string(a) + " " + std::to_string(a + 1) + " " +
                 std::to_string(a + 5) + " " + std::to_string(a + 4) + "\n");
      }
    }
  }
  return f->commit();
}

Status write_tessellation(const std::string& path, const PatchSurface& s) {
  const Tessellation t = tessellate_uniform(s, 8);
  auto f = AtomicOutput::create(path);
  BODYSKIN_TRY(f);
  for (const auto& v : t.mesh.vertices) put_vertex(*f, v);
  for (const auto& tri : t.mesh.triangles) {
    f->write("f " + std::to_string(tri[0] + 1) + " " + std::to_string(tri[1] + 1) + " " +
             std::to_string(tri[2] + 1) + "\n");
  }
  return f->commit();
}

}  // namespace

std::vector<std::string> debug_output_paths(const std::string& dir) {
  const std::string d = dir + "/";
  std::vector<std::string> paths = {d + "clean.ply"};
  for (Segment s : kAllSegments) paths.push_back(d + "segment_" + to_string(s) + ".ply");
  for (const char* name : {"quadmesh.obj", "control_nets.obj", "surface.obj"}) {
    paths.push_back(d + name);
  }
  return paths;
}

Result<std::vector<std::string>> write_debug_outputs(const std::string& dir,
                                                     const ReconstructRun& run) {
  const Reconstruction& r = run.result;
  const std::vector<std::string> paths = debug_output_paths(dir);
  std::vector<std::string> written;
  // Writes the next file of `paths` with `write(path)`.
  const auto next = [&](auto&& write) -> Status {
    const std::string& path = paths[written.size()];
    BODYSKIN_RETURN_IF_ERROR(write(path));
    written.push_back(path);
    return ok_status();
  };
  if (!run.ran(PipelineStage::kClean)) return written;
  BODYSKIN_RETURN_IF_ERROR(next([&](const std::string& p) { return write_ply(p, r.clean.body); }));
  if (!run.completed(PipelineStage::kSegment)) return written;
  for (Segment s : kAllSegments) {
    PointCloud part;
    for (std::size_t i = 0; i < r.clean.body.size(); ++i) {
      if (r.segmentation.label[i] != s) continue;
      part.positions.push_back(r.clean.body.positions[i]);
      if (r.clean.body.has_intensity()) part.intensity.push_back(r.clean.body.intensity[i]);
    }
    BODYSKIN_RETURN_IF_ERROR(next([&](const std::string& p) { return write_ply(p, part); }));
  }
  if (!run.completed(PipelineStage::kJoin)) return written;
  // The vertices after spoke placement, or as joined when patch failed.
  const bool patched = run.completed(PipelineStage::kPatch);
  BODYSKIN_RETURN_IF_ERROR(next([&](const std::string& p) {
    return write_quadmesh(p, r.body_mesh.mesh,
                          patched ? r.patches.vertices : r.body_mesh.mesh.vertices);
  }));
  if (!patched) return written;
  BODYSKIN_RETURN_IF_ERROR(
      next([&](const std::string& p) { return write_control_nets(p, r.patches.surface); }));
  BODYSKIN_RETURN_IF_ERROR(
      next([&](const std::string& p) { return write_tessellation(p, r.patches.surface); }));
  return written;
}

}  // namespace bodyskin::cli
