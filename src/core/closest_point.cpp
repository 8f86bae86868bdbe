#include "core/closest_point.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace bodyskin {

using Vec3 = Eigen::Vector3d;

Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

std::vector<ClosestPoint> closest_points(const TriMesh& mesh, const std::vector<Vec3>& queries,
                                         double max_distance) {
  const Bounds bb = bounds_of(mesh.vertices);
  // Cells about twice the mean edge length: few triangles per cell, few cells per query.
  double edge = 0;
  for (const auto& t : mesh.triangles) edge += (mesh.vertices[t[1]] - mesh.vertices[t[0]]).norm();
  const double cell = std::max(1e-9, 2.0 * edge / static_cast<double>(mesh.triangles.size()));
  const auto key = [&](long x, long y, long z) {
    return (x * 73856093L) ^ (y * 19349663L) ^ (z * 83492791L);
  };
  const auto cell_of = [&](double v, double lo) {
    return static_cast<long>(std::floor((v - lo) / cell));
  };
  std::unordered_map<long, std::vector<int>> grid;
  for (int t = 0; t < static_cast<int>(mesh.triangles.size()); ++t) {
    Vec3 lo = mesh.vertices[mesh.triangles[t][0]], hi = lo;
    for (int k = 1; k < 3; ++k) {
      lo = lo.cwiseMin(mesh.vertices[mesh.triangles[t][k]]);
      hi = hi.cwiseMax(mesh.vertices[mesh.triangles[t][k]]);
    }
    for (long x = cell_of(lo.x(), bb.min.x()); x <= cell_of(hi.x(), bb.min.x()); ++x)
      for (long y = cell_of(lo.y(), bb.min.y()); y <= cell_of(hi.y(), bb.min.y()); ++y)
        for (long z = cell_of(lo.z(), bb.min.z()); z <= cell_of(hi.z(), bb.min.z()); ++z)
          grid[key(x, y, z)].push_back(t);
  }
  std::vector<ClosestPoint> out(queries.size());
  long max_ring = static_cast<long>(bb.extent().maxCoeff() / cell) + 2;
  // A triangle within max_distance of p has a point in a cell at most this many rings out.
  if (max_distance < bb.extent().maxCoeff()) {
    max_ring = std::min(max_ring, static_cast<long>(std::floor(max_distance / cell)) + 1);
  }
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const Vec3& p = queries[i];
    const long cx = cell_of(p.x(), bb.min.x()), cy = cell_of(p.y(), bb.min.y()),
               cz = cell_of(p.z(), bb.min.z());
    ClosestPoint best{1e300, -1, p};
    for (long ring = 0; ring <= max_ring; ++ring) {
      // Rings 0..ring-1 hold every triangle with a point within (ring - 2) * cell of p.
      if (best.triangle >= 0 && best.distance <= static_cast<double>(ring - 2) * cell) break;
      for (long x = cx - ring; x <= cx + ring; ++x)
        for (long y = cy - ring; y <= cy + ring; ++y)
          for (long z = cz - ring; z <= cz + ring; ++z) {
            if (std::max({std::abs(x - cx), std::abs(y - cy), std::abs(z - cz)}) != ring) continue;
            auto it = grid.find(key(x, y, z));
            if (it == grid.end()) continue;
            for (int t : it->second) {
              const auto& tri = mesh.triangles[t];
              const Vec3 q = closest_point_on_triangle(
                  p, mesh.vertices[tri[0]], mesh.vertices[tri[1]], mesh.vertices[tri[2]]);
              const double d = (q - p).norm();
              if (d < best.distance) best = {d, t, q};
            }
          }
    }
    out[i] = best;
  }
  return out;
}

}  // namespace bodyskin
