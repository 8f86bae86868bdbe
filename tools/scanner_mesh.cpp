#include "scanner_mesh.h"

#include <meshoptimizer.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <map>
#include <numbers>
#include <utility>

namespace bodyskin::tools {

namespace {

// Long thin triangles: edges of `m` flipped to the longer diagonal of their two triangles
// (the opposite of a Delaunay flip) wherever the two are nearly coplanar, pass after pass,
// as poor remeshers leave a surface: the same vertices, fans of slivers. A flip is made when
// the dihedral angle is below kFlipMaxDeg, the new diagonal is no edge yet, neither new
// triangle turns more than kFlipMaxDeg from the old pair's normal, and neither gets an
// aspect (longest edge squared over twice the area) above kFlipMaxAspect.
constexpr double kFlipMaxDeg = 10.0;
constexpr double kFlipMaxAspect = 40.0;
constexpr int kFlipPasses = 6;

std::uint64_t edge_key(int a, int b) {
  const auto [lo, hi] = std::minmax(a, b);
  return static_cast<std::uint64_t>(lo) << 32 | static_cast<std::uint32_t>(hi);
}

double aspect(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const double l = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
  const double twice = (b - a).cross(c - a).norm();
  return twice > 0 ? l / twice : 1e300;
}

}  // namespace

// Every triangle into four at its edge midpoints (midpoints shared between neighbours).
TriMesh subdivide(const TriMesh& m) {
  TriMesh out;
  out.vertices = m.vertices;
  std::map<std::pair<int, int>, int> mid;
  const auto midpoint = [&](int a, int b) {
    const auto key = std::minmax(a, b);
    const auto it = mid.find(key);
    if (it != mid.end()) return it->second;
    const int id = static_cast<int>(out.vertices.size());
    out.vertices.push_back(0.5 * (m.vertices[a] + m.vertices[b]));
    mid.emplace(key, id);
    return id;
  };
  for (const auto& t : m.triangles) {
    const int ab = midpoint(t[0], t[1]), bc = midpoint(t[1], t[2]), ca = midpoint(t[2], t[0]);
    out.triangles.push_back({t[0], ab, ca});
    out.triangles.push_back({ab, t[1], bc});
    out.triangles.push_back({ca, bc, t[2]});
    out.triangles.push_back({ab, bc, ca});
  }
  return out;
}

TriMesh thin_triangles(TriMesh m) {
  const double cos_max = std::cos(kFlipMaxDeg * std::numbers::pi / 180);
  std::map<std::uint64_t, std::vector<int>> tris_of;  // undirected edge -> triangles
  for (int t = 0; t < static_cast<int>(m.triangles.size()); ++t)
    for (int k = 0; k < 3; ++k)
      tris_of[edge_key(m.triangles[t][k], m.triangles[t][(k + 1) % 3])].push_back(t);
  const auto unit_normal = [&](int a, int b, int c) {
    return (m.vertices[b] - m.vertices[a]).cross(m.vertices[c] - m.vertices[a]).normalized();
  };
  const auto drop = [&](std::uint64_t key, int t) {
    auto& v = tris_of[key];
    v.erase(std::find(v.begin(), v.end(), t));
    if (v.empty()) tris_of.erase(key);
  };
  for (int pass = 0; pass < kFlipPasses; ++pass) {
    int flips = 0;
    std::vector<std::uint64_t> keys;
    for (const auto& [key, ts] : tris_of) keys.push_back(key);
    for (const std::uint64_t key : keys) {
      const auto it = tris_of.find(key);
      if (it == tris_of.end() || it->second.size() != 2) continue;  // gone, or a pinch
      const int t1 = it->second[0], t2 = it->second[1];
      // t1 = (a, b, c) with the edge a -> b; t2 = (b, a, d).
      auto r1 = m.triangles[t1], r2 = m.triangles[t2];
      const int lo = static_cast<int>(key >> 32), hi = static_cast<int>(key & 0xffffffffu);
      int k1 = 0;
      while (
          !((r1[k1] == lo && r1[(k1 + 1) % 3] == hi) || (r1[k1] == hi && r1[(k1 + 1) % 3] == lo)))
        ++k1;
      const int a = r1[k1], b = r1[(k1 + 1) % 3], c = r1[(k1 + 2) % 3];
      int k2 = 0;
      while (!(r2[k2] == b && r2[(k2 + 1) % 3] == a)) {
        if (++k2 == 3) break;
      }
      if (k2 == 3) continue;  // misoriented pair
      const int d = r2[(k2 + 2) % 3];
      if (c == d || tris_of.count(edge_key(c, d))) continue;
      const Eigen::Vector3d &pa = m.vertices[a], &pb = m.vertices[b], &pc = m.vertices[c],
                            &pd = m.vertices[d];
      if ((pc - pd).squaredNorm() <= (pa - pb).squaredNorm()) continue;
      const Eigen::Vector3d n1 = unit_normal(a, b, c), n2 = unit_normal(b, a, d);
      if (n1.dot(n2) < cos_max) continue;
      const Eigen::Vector3d n = (n1 + n2).normalized();
      if (unit_normal(d, b, c).dot(n) < cos_max || unit_normal(d, c, a).dot(n) < cos_max) continue;
      if (aspect(pd, pb, pc) > kFlipMaxAspect || aspect(pd, pc, pa) > kFlipMaxAspect) continue;
      // Flip: (a, b, c), (b, a, d) -> (d, b, c), (d, c, a).
      drop(key, t1), drop(key, t2);
      drop(edge_key(c, a), t1), drop(edge_key(a, d), t2);
      m.triangles[t1] = {d, b, c};
      m.triangles[t2] = {d, c, a};
      tris_of[edge_key(d, b)].erase(
          std::find(tris_of[edge_key(d, b)].begin(), tris_of[edge_key(d, b)].end(), t2));
      tris_of[edge_key(d, b)].push_back(t1);
      tris_of[edge_key(c, d)] = {t1, t2};
      tris_of[edge_key(c, a)].push_back(t2);
      tris_of[edge_key(a, d)].push_back(t2);
      ++flips;
    }
    if (flips == 0) break;
  }
  return m;
}

// meshopt_simplify down to about `vertices` vertices; unused vertices dropped.
TriMesh simplify(const TriMesh& base, std::size_t vertices) {
  std::vector<float> pos;
  pos.reserve(3 * base.vertices.size());
  for (const auto& p : base.vertices) {
    pos.push_back(static_cast<float>(p.x()));
    pos.push_back(static_cast<float>(p.y()));
    pos.push_back(static_cast<float>(p.z()));
  }
  std::vector<unsigned> idx;
  for (const auto& t : base.triangles)
    for (int k : t) idx.push_back(static_cast<unsigned>(k));
  std::vector<unsigned> out(idx.size());
  const std::size_t target = 3 * (2 * vertices - 4);
  float error = 0;
  // No error bound (1.0 = the mesh's extent): the count decides.
  const std::size_t n =
      meshopt_simplify(out.data(), idx.data(), idx.size(), pos.data(), base.vertices.size(),
                       3 * sizeof(float), target, 1.0f, 0, &error);
  out.resize(n);
  TriMesh m;
  std::vector<int> remap(base.vertices.size(), -1);
  for (std::size_t i = 0; i < n; i += 3) {
    std::array<int, 3> t{};
    for (int k = 0; k < 3; ++k) {
      int& r = remap[out[i + k]];
      if (r < 0) {
        r = static_cast<int>(m.vertices.size());
        m.vertices.push_back(base.vertices[out[i + k]]);
      }
      t[k] = r;
    }
    m.triangles.push_back(t);
  }
  return m;
}

bool write_ply_mesh(const std::string& path, const TriMesh& m, const std::string& comment) {
  std::ofstream f(path, std::ios::binary);
  f << "ply\nformat binary_little_endian 1.0\ncomment " << comment << "\nelement vertex "
    << m.vertices.size() << "\nproperty float x\nproperty float y\nproperty float z\nelement face "
    << m.triangles.size() << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& p : m.vertices) {
    const float c[3] = {static_cast<float>(p.x()), static_cast<float>(p.y()),
                        static_cast<float>(p.z())};
    f.write(reinterpret_cast<const char*>(c), sizeof c);
  }
  for (const auto& t : m.triangles) {
    const char three = 3;
    f.write(&three, 1);
    const std::int32_t v[3] = {t[0], t[1], t[2]};
    f.write(reinterpret_cast<const char*>(v), sizeof v);
  }
  return static_cast<bool>(f);
}

std::vector<TriMesh> scanner_meshes(const TriMesh& body, int subdivisions) {
  TriMesh base = body;
  for (int s = 0; s < subdivisions; ++s) base = subdivide(base);
  std::vector<TriMesh> out;
  for (const ScannerVariant& v : kScannerVariants)
    out.push_back(v.thin ? thin_triangles(simplify(base, v.vertices)) : simplify(base, v.vertices));
  return out;
}

}  // namespace bodyskin::tools
