#include "core/closest_point.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace bodyskin {

using Vec3 = Eigen::Vector3d;

// In plain doubles: the instrumented build compiles at -O1, where Eigen's expression
// templates stay calls, and this runs for every triangle near every query.
Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const double abx = b.x() - a.x(), aby = b.y() - a.y(), abz = b.z() - a.z();
  const double acx = c.x() - a.x(), acy = c.y() - a.y(), acz = c.z() - a.z();
  const auto dot_ab = [&](double x, double y, double z) { return abx * x + aby * y + abz * z; };
  const auto dot_ac = [&](double x, double y, double z) { return acx * x + acy * y + acz * z; };
  const double apx = p.x() - a.x(), apy = p.y() - a.y(), apz = p.z() - a.z();
  const double d1 = dot_ab(apx, apy, apz), d2 = dot_ac(apx, apy, apz);
  if (d1 <= 0 && d2 <= 0) return a;
  const double bpx = p.x() - b.x(), bpy = p.y() - b.y(), bpz = p.z() - b.z();
  const double d3 = dot_ab(bpx, bpy, bpz), d4 = dot_ac(bpx, bpy, bpz);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return {a.x() + v * abx, a.y() + v * aby, a.z() + v * abz};
  }
  const double cpx = p.x() - c.x(), cpy = p.y() - c.y(), cpz = p.z() - c.z();
  const double d5 = dot_ab(cpx, cpy, cpz), d6 = dot_ac(cpx, cpy, cpz);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return {a.x() + w * acx, a.y() + w * acy, a.z() + w * acz};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {b.x() + w * (c.x() - b.x()), b.y() + w * (c.y() - b.y()), b.z() + w * (c.z() - b.z())};
  }
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return {a.x() + abx * v + acx * w, a.y() + aby * v + acy * w, a.z() + abz * v + acz * w};
}

using Cells = Eigen::Array<long, 3, 1>;

std::vector<ClosestPoint> closest_points(const TriMesh& mesh, const std::vector<Vec3>& queries,
                                         double max_distance) {
  const Bounds bb = bounds_of(mesh.vertices);
  // Cells about twice the mean edge length: few triangles per cell, few cells per query;
  // coarser where the box would need more cells than a dense grid should hold.
  double edge = 0;
  for (const auto& t : mesh.triangles) edge += (mesh.vertices[t[1]] - mesh.vertices[t[0]]).norm();
  double cell = std::max(1e-9, 2.0 * edge / static_cast<double>(mesh.triangles.size()));
  const Vec3 extent = bb.extent();
  constexpr double kMaxCells = 1 << 22;
  const auto cells_for = [&](double c) { return ((extent / c).array().floor() + 1).prod(); };
  while (cells_for(cell) > kMaxCells) cell *= 2;
  const Cells dims = ((extent / cell).array().floor() + 1).cast<long>();
  const auto clamp_cell = [&](double v, double lo, long n) {
    return std::clamp(static_cast<long>(std::floor((v - lo) / cell)), 0L, n - 1);
  };
  const auto index = [&](long x, long y, long z) { return (z * dims.y() + y) * dims.x() + x; };
  // The triangles of each cell of the dense grid (compressed rows: counted, then filled).
  std::vector<int> start(static_cast<std::size_t>(dims.prod()) + 1, 0), in_cell;
  std::vector<std::array<long, 6>> span(mesh.triangles.size());
  std::vector<std::array<double, 6>> box(mesh.triangles.size());  // lo x y z, hi x y z
  for (int pass = 0; pass < 2; ++pass) {
    for (int t = 0; t < static_cast<int>(mesh.triangles.size()); ++t) {
      auto& s = span[t];
      if (pass == 0) {
        Vec3 lo = mesh.vertices[mesh.triangles[t][0]], hi = lo;
        for (int k = 1; k < 3; ++k) {
          lo = lo.cwiseMin(mesh.vertices[mesh.triangles[t][k]]);
          hi = hi.cwiseMax(mesh.vertices[mesh.triangles[t][k]]);
        }
        for (int a = 0; a < 3; ++a) {
          box[t][a] = lo[a];
          box[t][a + 3] = hi[a];
          s[a] = clamp_cell(lo[a], bb.min[a], dims[a]);
          s[a + 3] = clamp_cell(hi[a], bb.min[a], dims[a]);
        }
      }
      for (long z = s[2]; z <= s[5]; ++z)
        for (long y = s[1]; y <= s[4]; ++y)
          for (long x = s[0]; x <= s[3]; ++x) {
            if (pass == 0) {
              ++start[index(x, y, z) + 1];
            } else {
              in_cell[start[index(x, y, z)]++] = t;
            }
          }
    }
    if (pass == 0) {
      for (std::size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
      in_cell.resize(start.back());
    } else {  // filling moved each start to the next cell's: back by one cell
      for (std::size_t c = start.size() - 1; c > 0; --c) start[c] = start[c - 1];
      start[0] = 0;
    }
  }

  std::vector<ClosestPoint> out(queries.size());
  // A triangle within max_distance of p has a point in a cell at most this many rings out.
  long max_ring = std::numeric_limits<long>::max();
  if (max_distance < extent.maxCoeff()) {
    max_ring = static_cast<long>(std::floor(max_distance / cell)) + 1;
  }
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const Vec3& p = queries[i];
    // The query's cell, which may lie outside the grid: rings are walked from there and
    // cut to the grid.
    const Cells c = ((p - bb.min).array() / cell).floor().cast<long>();
    ClosestPoint best{1e300, -1, p};
    const long last_ring = std::min(max_ring, c.max(dims - 1 - c).abs().maxCoeff());
    for (long ring = 0; ring <= last_ring; ++ring) {
      // Rings 0..ring-1 hold every triangle with a point within (ring - 1) * cell of p.
      if (best.triangle >= 0 && best.distance <= static_cast<double>(ring - 1) * cell) break;
      const double bound = std::min(best.distance, max_distance);
      const Cells lo = (c - ring).max(0), hi = (c + ring).min(dims - 1);
      for (long z = lo.z(); z <= hi.z(); ++z)
        for (long y = lo.y(); y <= hi.y(); ++y)
          for (long x = lo.x(); x <= hi.x(); ++x) {
            if (std::max({std::abs(x - c.x()), std::abs(y - c.y()), std::abs(z - c.z())}) != ring)
              continue;
            // A cell farther than the nearest triangle so far (or than max_distance) holds
            // no nearer point: every triangle is in each cell its box meets, so the nearest
            // point of a triangle lies in one of its cells.
            const Vec3 box_lo = bb.min + Cells(x, y, z).cast<double>().matrix() * cell;
            const Vec3 gap = (box_lo - p).cwiseMax(p - box_lo - Vec3::Constant(cell)).cwiseMax(0.0);
            if (gap.squaredNorm() > bound * bound) continue;
            for (int k = start[index(x, y, z)]; k < start[index(x, y, z) + 1]; ++k) {
              const int t = in_cell[k];
              // The triangle's box first: most triangles of a cell are farther than that.
              const auto& b = box[t];
              double gap2 = 0;
              for (int a = 0; a < 3; ++a) {
                const double g = std::max({b[a] - p[a], p[a] - b[a + 3], 0.0});
                gap2 += g * g;
              }
              if (gap2 >= best.distance * best.distance || gap2 > bound * bound) continue;
              const auto& tri = mesh.triangles[t];
              const Vec3 q = closest_point_on_triangle(
                  p, mesh.vertices[tri[0]], mesh.vertices[tri[1]], mesh.vertices[tri[2]]);
              const double d =
                  std::sqrt((q.x() - p.x()) * (q.x() - p.x()) + (q.y() - p.y()) * (q.y() - p.y()) +
                            (q.z() - p.z()) * (q.z() - p.z()));
              if (d < best.distance) best = {d, t, q};
            }
          }
    }
    out[i] = best;
  }
  return out;
}

}  // namespace bodyskin
