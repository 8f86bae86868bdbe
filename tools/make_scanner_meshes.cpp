// make_scanner_meshes: the test meshes of issue 13 (tests/data/meshes), made from the four
// MakeHuman bodies of tests/data/bodies as a commercial body scanner's software writes its
// output: closed triangle meshes decimated to 10k-15k vertices, 15-40 mm between vertices
// on the torso and legs, in millimetres with Y up.
//
//   build/tools/make_scanner_meshes [--bodies DIR] [--out DIR]   (writes DIR/*.ply, prints
//                                                                  the README's table)
//
// For each body (metres, Y up; quads split in two):
//  1. in mm, subdivided twice at the edge midpoints (every triangle into four; the same
//     surface, 16x the triangles): a dense, even base like a scanner's raw mesh, whose
//     vertices the simplifier can choose among;
//  2. `_10k`, `_15k`: meshoptimizer's quadric simplifier (meshopt_simplify; Debian's
//     libmeshoptimizer-dev, a tool-only dependency) down to 10,000 and 15,000 vertices (a
//     closed genus-0 mesh of V vertices has 2V - 4 triangles): it keeps vertices where the
//     surface bends (face, hands, feet) and spends few on the flat torso and thighs;
//  3. `_thin`: the 10k mesh remeshed with long thin triangles: its edges flipped to the
//     longer diagonal wherever two triangles are nearly coplanar (tools/scanner_mesh.cpp),
//     as poor remeshers leave a surface: the same vertices, fans of slivers.
// The simplifier keeps a subset of the base's vertices, so every mesh lies on the body's
// surface; each is checked closed (every edge shared by two triangles, in opposite
// directions) and written as binary little-endian PLY: float x y z, `uchar int`
// vertex_indices. The figures printed (area, volume, edge lengths, triangle aspect) are
// those of the written files, read back.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "core/tri_mesh.h"
#include "io/mesh_reader.h"
#include "io/scan_reader.h"
#include "sample/surface_sample.h"
#include "scanner_mesh.h"

using namespace bodyskin;
using namespace bodyskin::tools;

namespace {

constexpr int kSubdivisions = 2;
// The torso for the edge statistics: within this distance of the body's mid-plane.
constexpr double kTorsoHalfWidthMm = 130.0;

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// The table row of a written mesh: its figures as read back.
bool describe(const std::string& path, const std::string& name) {
  auto cloud = read_scan(path);
  if (!cloud.ok()) {
    std::fprintf(stderr, "error: %s\n", cloud.error().message.c_str());
    return false;
  }
  const TriMesh m{cloud->positions, cloud->triangles};
  const SurfaceEdges e = surface_edges(m.triangles);
  // Edge lengths (each edge once) and aspect (longest edge over the height onto it).
  std::vector<double> edges, aspect;
  for (const auto& t : m.triangles) {
    double longest = 0;
    for (int k = 0; k < 3; ++k) {
      const double l = (m.vertices[t[k]] - m.vertices[t[(k + 1) % 3]]).norm();
      longest = std::max(longest, l);
      if (t[k] < t[(k + 1) % 3]) edges.push_back(l);
    }
    const double twice_area =
        (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]).norm();
    if (twice_area > 0) aspect.push_back(longest * longest / twice_area);
  }
  // The torso's edges (|x| < kTorsoHalfWidthMm, 50-70 % of the height: no arm, no hand),
  // where a scanner's software spends the fewest vertices.
  const Bounds b = bounds_of(m.vertices);
  const double h = b.extent().y();
  std::vector<double> torso;
  for (const auto& t : m.triangles) {
    bool inside = true;
    for (int k : t) {
      const Eigen::Vector3d& p = m.vertices[k];
      inside = inside && std::abs(p.x()) < kTorsoHalfWidthMm && p.y() - b.min.y() > 0.5 * h &&
               p.y() - b.min.y() < 0.7 * h;
    }
    if (!inside) continue;
    for (int k = 0; k < 3; ++k) {
      if (t[k] < t[(k + 1) % 3])
        torso.push_back((m.vertices[t[k]] - m.vertices[t[(k + 1) % 3]]).norm());
    }
  }
  std::printf(
      "| %s | %zu | %zu | %s | %zu | %.4f | %.5f | %.0f / %.0f / %.0f | %.0f / %.0f / %.0f | "
      "%.1f / %.1f |\n",
      name.c_str(), m.vertices.size(), m.triangles.size(), e.closed() ? "yes" : "NO",
      e.non_manifold, mesh_area(m) / 1e6, mesh_volume(m) / 1e9, percentile(edges, 0.1),
      percentile(edges, 0.5), percentile(edges, 0.9), percentile(torso, 0.1),
      percentile(torso, 0.5), percentile(torso, 0.9), percentile(aspect, 0.5),
      percentile(aspect, 0.9));
  return e.closed();
}

}  // namespace

int main(int argc, char** argv) {
  std::string bodies = BODYSKIN_DEFAULT_BODIES_DIR, out = BODYSKIN_DEFAULT_MESHES_DIR;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--bodies" || a == "--out") && i + 1 < argc) {
      (a == "--bodies" ? bodies : out) = argv[++i];
    } else {
      std::fprintf(stderr, "usage: make_scanner_meshes [--bodies DIR] [--out DIR]\n");
      return 2;
    }
  }
  std::filesystem::create_directories(out);
  std::printf(
      "| file | vertices | triangles | closed | pinched edges | area m² | volume m³ | edge mm "
      "p10 / p50 / p90 | torso edge mm p10 / p50 / p90 | aspect p50 / p90 |\n"
      "|---|---|---|---|---|---|---|---|---|---|\n");
  bool ok = true;
  for (const char* body : {"raw", "neutral", "female", "male"}) {
    auto mesh = read_mesh(bodies + "/mh_body_" + std::string(body) + ".obj");
    if (!mesh.ok()) {
      std::fprintf(stderr, "error: %s\n", mesh.error().message.c_str());
      return 3;
    }
    for (auto& p : mesh->vertices) p *= 1000.0;  // metres to mm, Y up kept
    const std::vector<TriMesh> meshes = scanner_meshes(*mesh, kSubdivisions);
    for (std::size_t i = 0; i < meshes.size(); ++i) {
      const TriMesh& m = meshes[i];
      const ScannerVariant& v = kScannerVariants[i];
      const std::string name = "mh_" + std::string(body) + "_" + v.suffix + ".ply";
      const std::string path = out + "/" + name;
      if (!write_ply_mesh(path, m, "bodyskin tools/make_scanner_meshes: mm, Y up")) {
        std::fprintf(stderr, "error: cannot write %s\n", path.c_str());
        return 4;
      }
      ok = describe(path, name) && ok;
    }
  }
  if (!ok) std::fprintf(stderr, "error: a mesh is not closed\n");
  return ok ? 0 : 1;
}
