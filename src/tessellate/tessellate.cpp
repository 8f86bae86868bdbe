#include "tessellate/tessellate.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <unordered_map>

#include "measure/measure.h"

namespace bodyskin {

namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

// Exact bit pattern of a point, with -0.0 folded onto +0.0 (equal values, one key).
struct PointKey {
  std::uint64_t x, y, z;
  bool operator==(const PointKey&) const = default;
};
std::uint64_t bits_of(double d) {
  if (d == 0.0) d = 0.0;
  std::uint64_t b;
  std::memcpy(&b, &d, sizeof b);
  return b;
}
PointKey key_of(const Vector3d& p) { return {bits_of(p.x()), bits_of(p.y()), bits_of(p.z())}; }
struct PointKeyHash {
  std::size_t operator()(const PointKey& k) const {
    std::uint64_t h = k.x * 0x9E3779B97F4A7C15ULL;
    h ^= k.y + 0x9E3779B97F4A7C15ULL + (h << 6) + (h >> 2);
    h ^= k.z + 0x9E3779B97F4A7C15ULL + (h << 6) + (h >> 2);
    return static_cast<std::size_t>(h ^ (h >> 31));
  }
};

int find_root(std::vector<int>& parent, int i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

// Corners: 0 = (u0, v0) cp[0][0], 1 = (u1, v0) cp[0][3], 2 = (u0, v1) cp[3][0],
// 3 = (u1, v1) cp[3][3]. The corners at t = 0 and t = 1 of each side as walked.
constexpr int kSideStart[4] = {0, 1, 2, 0};
constexpr int kSideEnd[4] = {1, 3, 3, 2};

const Vector3d& corner_point(const ControlNet& cp, int c) {
  return cp[c >= 2 ? 3 : 0][(c & 1) ? 3 : 0];
}

// Bernstein values and derivatives at k / n, k = 0..n, one table per count in use.
struct BernsteinTable {
  std::vector<std::array<double, 4>> b, d;
};
// Precondition: tables.size() > n (sized once, so earlier references stay valid).
const BernsteinTable& table_for(std::vector<BernsteinTable>& tables, int n) {
  BernsteinTable& t = tables[static_cast<std::size_t>(n)];
  if (t.b.empty()) {
    t.b.resize(static_cast<std::size_t>(n) + 1);
    t.d.resize(t.b.size());
    for (int k = 0; k <= n; ++k)
      bernstein(static_cast<double>(k) / n, t.b[k].data(), t.d[k].data());
  }
  return t;
}

// The control net contracted over its rows at one v: S(u, v) and Sv(u, v) are then cubics
// in u. Grid rows and single side points both go through it, so a point evaluated twice
// (a side's polyline, the same point as a grid point) has the same bits.
struct Row {
  Vector3d p[4], d[4];
  Row(const ControlNet& cp, const std::array<double, 4>& bv, const std::array<double, 4>& dv) {
    for (int j = 0; j < 4; ++j) {
      p[j] = bv[0] * cp[0][j] + bv[1] * cp[1][j] + bv[2] * cp[2][j] + bv[3] * cp[3][j];
      d[j] = dv[0] * cp[0][j] + dv[1] * cp[1][j] + dv[2] * cp[2][j] + dv[3] * cp[3][j];
    }
  }
  Vector3d point(const std::array<double, 4>& bu) const {
    return bu[0] * p[0] + bu[1] * p[1] + bu[2] * p[2] + bu[3] * p[3];
  }
  // Unit normal at (u0, v0), the patch's limit normal where Su x Sv vanishes (tessellate.h);
  // zero where even that is undefined.
  Vector3d normal(const ControlNet& cp, const std::array<double, 4>& bu,
                  const std::array<double, 4>& du, double u0, double v0, double min_cross) const {
    const Vector3d su = du[0] * p[0] + du[1] * p[1] + du[2] * p[2] + du[3] * p[3];
    const Vector3d sv = bu[0] * d[0] + bu[1] * d[1] + bu[2] * d[2] + bu[3] * d[3];
    Vector3d c = su.cross(sv);
    double len = c.norm();
    if (!(len >= min_cross && std::isfinite(len))) {
      // Collapsed corner or row: the limit normal, a little towards the patch centre.
      for (double step : kNormalSteps) {
        Vector3d su2, sv2;
        patch_derivatives(cp, u0 + 2.0 * step * (0.5 - u0), v0 + 2.0 * step * (0.5 - v0), nullptr,
                          &su2, &sv2);
        c = su2.cross(sv2);
        len = c.norm();
        if (len >= min_cross && std::isfinite(len)) break;
      }
    }
    return (len >= min_cross && std::isfinite(len)) ? Vector3d(c / len) : Vector3d::Zero();
  }
};

// Point k of side s with m segments, as Bernstein table rows (u row, v row) and (u, v).
struct SideParam {
  const std::array<double, 4>*bu, *du, *bv, *dv;
  Vector2d uv;
};
SideParam side_param(std::vector<BernsteinTable>& tables, int s, int k, int m) {
  const BernsteinTable& along = table_for(tables, m);
  const BernsteinTable& end = table_for(tables, 1);
  const int e = (s == 1 || s == 2) ? 1 : 0;  // sides 1, 2 lie at u = 1, v = 1
  const double t = static_cast<double>(k) / m;
  if (s == 0 || s == 2) return {&along.b[k], &along.d[k], &end.b[e], &end.d[e], {t, e}};
  return {&end.b[e], &end.d[e], &along.b[k], &along.d[k], {static_cast<double>(e), t}};
}

// The welded tessellation with grid[p] = {n_u, n_v} interior segments on patch p and
// sides[p][s] segments on its side s (each >= 1; a side shared by two patches has the
// same count on both; a degenerate side has the grid's count; a side whose count is not
// the grid's leaves room for a strip: the grid must keep at least one column/row then,
// n_u >= 2 when both sides 1 and 3 are stitched, n_v >= 2 for sides 0 and 2).
Tessellation tessellate_counts(const PatchSurface& surface, std::vector<std::array<int, 2>> grid,
                               std::vector<std::array<int, 4>> sides) {
  Tessellation out;
  const int np = static_cast<int>(surface.patches.size());
  if (np == 0) return out;
  out.patch_grid = std::move(grid);
  out.side_segments = std::move(sides);
  const auto& counts = out.patch_grid;
  const auto& side_counts = out.side_segments;

  std::vector<Vector3d>& verts = out.mesh.vertices;
  std::size_t estimate = 2;
  for (const auto& c : counts) estimate += static_cast<std::size_t>(c[0]) * c[1];
  verts.reserve(estimate);

  // ---- Corners: one id per exact position, degenerate sides merge their two ends ----
  std::unordered_map<PointKey, int, PointKeyHash> corner_ids;
  corner_ids.reserve(static_cast<std::size_t>(np) * 2);
  std::vector<int> corner_id(static_cast<std::size_t>(np) * 4);
  std::vector<Vector3d> corner_pos;
  std::vector<char> degenerate(static_cast<std::size_t>(np) * 4);
  for (int p = 0; p < np; ++p) {
    for (int c = 0; c < 4; ++c) {
      const Vector3d& x = corner_point(surface.patches[p].cp, c);
      auto [it, fresh] = corner_ids.try_emplace(key_of(x), static_cast<int>(corner_pos.size()));
      if (fresh) corner_pos.push_back(x);
      corner_id[static_cast<std::size_t>(p) * 4 + c] = it->second;
    }
  }
  std::vector<int> parent(corner_pos.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (int p = 0; p < np; ++p) {
    for (int s = 0; s < 4; ++s) {
      const bool d = side_is_degenerate(surface.patches[p], s);
      degenerate[static_cast<std::size_t>(p) * 4 + s] = d;
      if (!d) continue;
      const int a = find_root(parent, corner_id[static_cast<std::size_t>(p) * 4 + kSideStart[s]]);
      const int b = find_root(parent, corner_id[static_cast<std::size_t>(p) * 4 + kSideEnd[s]]);
      if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
    }
  }
  std::vector<int> corner_vertex(corner_pos.size(), -1);
  for (int i = 0; i < static_cast<int>(corner_pos.size()); ++i) {
    const int r = find_root(parent, i);
    if (corner_vertex[static_cast<std::size_t>(r)] < 0) {
      corner_vertex[static_cast<std::size_t>(r)] = static_cast<int>(verts.size());
      verts.push_back(corner_pos[static_cast<std::size_t>(r)]);
    }
    corner_vertex[static_cast<std::size_t>(i)] = corner_vertex[static_cast<std::size_t>(r)];
  }

  // ---- Per patch: sides, grid, strips; triangles and normals ----
  // side_vert[side_start[4p + s] + k - 1]: vertex of inner point k of side s of patch p.
  std::vector<std::size_t> side_start(static_cast<std::size_t>(np) * 4 + 1, 0);
  int max_count = 1;
  for (int p = 0; p < np; ++p) {
    for (int s = 0; s < 4; ++s) {
      const std::size_t i = static_cast<std::size_t>(p) * 4 + s;
      side_start[i + 1] = side_start[i] + static_cast<std::size_t>(side_counts[p][s] - 1);
      max_count = std::max(max_count, side_counts[p][s]);
    }
    max_count = std::max({max_count, counts[p][0], counts[p][1]});
  }
  std::vector<int> side_vert(side_start.back());
  std::vector<Vector3d> acc;  // per vertex, sum of unit normals
  acc.reserve(estimate);
  std::vector<BernsteinTable> tables(static_cast<std::size_t>(max_count) + 1);
  std::vector<int> idx;
  std::vector<std::pair<int, Vector3d>> point_normals;  // the patch's points: vertex, normal
  out.mesh.triangles.reserve(2 * estimate);
  out.triangle_patch.reserve(out.mesh.triangles.capacity());
  out.triangle_uvs.reserve(out.mesh.triangles.capacity());

  for (int p = 0; p < np; ++p) {
    const ControlNet& cp = surface.patches[p].cp;
    const int nu = counts[p][0], nv = counts[p][1];
    const std::size_t pc = static_cast<std::size_t>(p) * 4;
    const double diag = control_net_diagonal(cp);
    const double min_cross = kUndefinedNormalRelTol * diag * diag;
    point_normals.clear();
    auto new_vertex = [&](const Vector3d& x) {
      verts.push_back(x);
      return static_cast<int>(verts.size()) - 1;
    };
    bool stitched[4];
    for (int s = 0; s < 4; ++s) {
      stitched[s] =
          !degenerate[pc + static_cast<std::size_t>(s)] && side_counts[p][s] != counts[p][s & 1];
    }
    // Sides: collapsed, copied from the owner, or owned here.
    for (int s = 0; s < 4; ++s) {
      const int n = side_counts[p][s];
      int* mine = side_vert.data() + side_start[pc + static_cast<std::size_t>(s)];
      if (degenerate[pc + static_cast<std::size_t>(s)]) {
        const int v = corner_vertex[static_cast<std::size_t>(
            corner_id[pc + static_cast<std::size_t>(kSideStart[s])])];
        std::fill(mine, mine + (n - 1), v);
        continue;
      }
      const PatchSide& link = surface.adjacency.size() > static_cast<std::size_t>(p)
                                  ? surface.adjacency[p][s]
                                  : PatchSide{};
      const bool from_owner = n > 1 && check_link(surface, p, s) == LinkState::kShared &&
                              (link.patch < p || (link.patch == p && link.side < s)) &&
                              side_counts[link.patch][link.side] == n;
      if (from_owner) {
        const int* src = side_vert.data() + side_start[static_cast<std::size_t>(link.patch) * 4 +
                                                       static_cast<std::size_t>(link.side)];
        for (int k = 1; k < n; ++k) mine[k - 1] = src[(link.reversed ? n - k : k) - 1];
      } else {
        for (int k = 1; k < n; ++k) {
          const SideParam sp = side_param(tables, s, k, n);
          mine[k - 1] = new_vertex(Row(cp, *sp.bv, *sp.dv).point(*sp.bu));
        }
      }
    }
    auto side_vertex = [&](int s, int k) {
      const int n = side_counts[p][s];
      if (k == 0 || k == n) {
        return corner_vertex[static_cast<std::size_t>(
            corner_id[pc + static_cast<std::size_t>(k == 0 ? kSideStart[s] : kSideEnd[s])])];
      }
      return side_vert[side_start[pc + static_cast<std::size_t>(s)] + static_cast<std::size_t>(k) -
                       1];
    };

    // The grid: columns a0..a1, rows b0..b1 (a stitched side's row or column left out).
    const int a0 = stitched[3] ? 1 : 0, a1 = stitched[1] ? nu - 1 : nu;
    const int b0 = stitched[0] ? 1 : 0, b1 = stitched[2] ? nv - 1 : nv;
    const int g = a1 - a0 + 1;
    auto at = [&](int a, int b) { return static_cast<std::size_t>((b - b0) * g + (a - a0)); };
    const BernsteinTable& tu = table_for(tables, nu);
    const BernsteinTable& tv = table_for(tables, nv);
    idx.resize(static_cast<std::size_t>(g * (b1 - b0 + 1)));
    for (int b = b0; b <= b1; ++b) {
      for (int a = a0; a <= a1; ++a) {
        int v;
        if (a == 0 || a == nu || b == 0 || b == nv) {
          // On an unstitched side, whose count is the grid's: that side's point.
          const int s = b == 0 ? 0 : b == nv ? 2 : a == 0 ? 3 : 1;
          v = side_vertex(s, (s == 0 || s == 2) ? a : b);
        } else {
          v = -1;  // interior, made below in the same row-major order
        }
        idx[at(a, b)] = v;
      }
    }
    for (int b = b0; b <= b1; ++b) {
      const Row row(cp, tv.b[b], tv.d[b]);
      for (int a = a0; a <= a1; ++a) {
        int& v = idx[at(a, b)];
        if (v < 0) v = new_vertex(row.point(tu.b[a]));
        point_normals.emplace_back(v, row.normal(cp, tu.b[a], tu.d[a], static_cast<double>(a) / nu,
                                                 static_cast<double>(b) / nv, min_cross));
      }
    }
    // The patch's other points: stitched sides' inner points, corners outside the grid.
    for (int s = 0; s < 4; ++s) {
      if (!stitched[s]) continue;
      const int n = side_counts[p][s];
      for (int k = 1; k < n; ++k) {
        const SideParam sp = side_param(tables, s, k, n);
        point_normals.emplace_back(
            side_vertex(s, k),
            Row(cp, *sp.bv, *sp.dv).normal(cp, *sp.bu, *sp.du, sp.uv.x(), sp.uv.y(), min_cross));
      }
    }
    for (int c = 0; c < 4; ++c) {
      const int a = (c & 1) ? nu : 0, b = c >= 2 ? nv : 0;
      if (a >= a0 && a <= a1 && b >= b0 && b <= b1) continue;
      const BernsteinTable& t1 = table_for(tables, 1);
      const int eu = c & 1, ev = c >= 2 ? 1 : 0;
      point_normals.emplace_back(
          corner_vertex[static_cast<std::size_t>(corner_id[pc + static_cast<std::size_t>(c)])],
          Row(cp, t1.b[ev], t1.d[ev]).normal(cp, t1.b[eu], t1.d[eu], eu, ev, min_cross));
    }
    acc.resize(verts.size(), Vector3d::Zero());
    for (const auto& [v, nrm] : point_normals) acc[static_cast<std::size_t>(v)] += nrm;

    // Triangles, counter-clockwise in (u, v); drop those with a repeated vertex.
    auto emit = [&](int x, int y, int z, const Vector2d& ux, const Vector2d& uy,
                    const Vector2d& uz) {
      if (x == y || y == z || z == x) return;
      out.mesh.triangles.push_back({x, y, z});
      out.triangle_patch.push_back(p);
      out.triangle_uvs.push_back({ux, uy, uz});
    };
    auto grid_uv = [&](int a, int b) {
      return Vector2d(static_cast<double>(a) / nu, static_cast<double>(b) / nv);
    };
    for (int b = b0; b < b1; ++b) {
      for (int a = a0; a < a1; ++a) {
        const int v00 = idx[at(a, b)], v10 = idx[at(a + 1, b)];
        const int v01 = idx[at(a, b + 1)], v11 = idx[at(a + 1, b + 1)];
        emit(v00, v10, v11, grid_uv(a, b), grid_uv(a + 1, b), grid_uv(a + 1, b + 1));
        emit(v00, v11, v01, grid_uv(a, b), grid_uv(a + 1, b + 1), grid_uv(a, b + 1));
      }
    }
    // Strips: the side's polyline (m segments) zipped to the grid's outer row or column
    // along it, always advancing the chain whose next point comes first in the side's
    // parameter (ties: the side). Each triangle then spans at most one grid cell in both
    // directions, which is what the counts were chosen for. Seen from the strip, the grid
    // lies to the left of the walking direction on sides 0 and 1, to the right on 2 and 3.
    for (int s = 0; s < 4; ++s) {
      if (!stitched[s]) continue;
      const int m = side_counts[p][s];
      const bool along_u = s == 0 || s == 2;
      const int c0 = along_u ? a0 : b0, c1 = along_u ? a1 : b1;  // grid chain, t = c / n
      const int n = along_u ? nu : nv;
      const int fixed = s == 0 ? b0 : s == 2 ? b1 : s == 1 ? a1 : a0;
      auto grid_at = [&](int c) { return along_u ? std::array{c, fixed} : std::array{fixed, c}; };
      const bool flip = s >= 2;
      auto tri = [&](int x, int y, int z, const Vector2d& ux, const Vector2d& uy,
                     const Vector2d& uz) {
        if (flip) {
          emit(x, z, y, ux, uz, uy);
        } else {
          emit(x, y, z, ux, uy, uz);
        }
      };
      int i = 0, c = c0;
      while (i < m || c < c1) {
        const std::array<int, 2> gc = grid_at(c);
        const int vc = idx[at(gc[0], gc[1])];
        // Next side point (i + 1) / m against next grid point (c + 1) / n, in integers.
        const bool side_first =
            c == c1 || (i < m && static_cast<long>(i + 1) * n <= static_cast<long>(c + 1) * m);
        const Vector2d ui = side_param(tables, s, i, m).uv;
        if (side_first) {
          tri(side_vertex(s, i), side_vertex(s, i + 1), vc, ui, side_param(tables, s, i + 1, m).uv,
              grid_uv(gc[0], gc[1]));
          ++i;
        } else {
          const std::array<int, 2> gn = grid_at(c + 1);
          tri(side_vertex(s, i), idx[at(gn[0], gn[1])], vc, ui, grid_uv(gn[0], gn[1]),
              grid_uv(gc[0], gc[1]));
          ++c;
        }
      }
    }
  }

  // ---- Normals: normalise; fall back to the triangles' normals where undefined ----
  acc.resize(verts.size(), Vector3d::Zero());
  std::vector<char> undefined(verts.size(), 0);
  bool any_undefined = false;
  for (std::size_t v = 0; v < verts.size(); ++v) {
    if (acc[v].squaredNorm() == 0.0) undefined[v] = any_undefined = true;
  }
  if (any_undefined) {
    for (const auto& t : out.mesh.triangles) {
      const Vector3d f = (verts[t[1]] - verts[t[0]]).cross(verts[t[2]] - verts[t[0]]);
      for (int k = 0; k < 3; ++k) {
        if (undefined[static_cast<std::size_t>(t[k])]) acc[static_cast<std::size_t>(t[k])] += f;
      }
    }
  }
  out.normals.resize(verts.size());
  for (std::size_t v = 0; v < verts.size(); ++v) {
    const double len = acc[v].norm();
    out.normals[v] = len > 0.0 && std::isfinite(len) ? Vector3d(acc[v] / len) : Vector3d::UnitZ();
  }
  return out;
}

int capped_count(double n) {
  if (!(n < kMaxSideSegments)) return kMaxSideSegments;  // beyond the cap, or NaN
  return std::max(1, static_cast<int>(n));
}

// Segments {n_u, n_v} under the proved control-net bound (tessellate.h, "Bound").
std::array<int, 2> bound_segments(const ControlNet& cp, double tol) {
  double duu = 0, dvv = 0, duv = 0;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 2; ++j) {
      duu = std::max(duu, (cp[i][j] - 2.0 * cp[i][j + 1] + cp[i][j + 2]).norm());
      dvv = std::max(dvv, (cp[j][i] - 2.0 * cp[j + 1][i] + cp[j + 2][i]).norm());
    }
  }
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      duv = std::max(duv, (cp[i + 1][j + 1] - cp[i + 1][j] - cp[i][j + 1] + cp[i][j]).norm());
    }
  }
  return {capped_count(std::ceil(std::sqrt((1.5 * duu + 2.25 * duv) / tol))),
          capped_count(std::ceil(std::sqrt((1.5 * dvv + 2.25 * duv) / tol)))};
}

// Largest deviation of the surface from the chord at the midpoints of a grid's u edges,
// v edges and cell diagonals (both ways: strips use either), mm.
struct MidpointError {
  double u = 0, v = 0, diagonal = 0;
};
MidpointError midpoint_error(const ControlNet& cp, int nu, int nv,
                             std::vector<BernsteinTable>& tables, std::vector<Vector3d>& f) {
  // The grid at half steps: even indices are grid points, odd ones midpoints.
  const BernsteinTable& tu = table_for(tables, 2 * nu);
  const BernsteinTable& tv = table_for(tables, 2 * nv);
  const int w = 2 * nu + 1;
  f.resize(static_cast<std::size_t>(w) * (2 * nv + 1));
  for (int b = 0; b <= 2 * nv; ++b) {
    const Row row(cp, tv.b[b], tv.d[b]);
    for (int a = 0; a < w; ++a) f[static_cast<std::size_t>(b * w + a)] = row.point(tu.b[a]);
  }
  auto x = [&](int a, int b) -> const Vector3d& { return f[static_cast<std::size_t>(b * w + a)]; };
  auto dev = [](const Vector3d& mid, const Vector3d& p, const Vector3d& q) {
    return (mid - 0.5 * (p + q)).norm();
  };
  MidpointError e;
  for (int b = 0; b <= 2 * nv; ++b) {
    for (int a = 0; a < w; ++a) {
      if ((a & 1) && !(b & 1)) {
        e.u = std::max(e.u, dev(x(a, b), x(a - 1, b), x(a + 1, b)));
      } else if (!(a & 1) && (b & 1)) {
        e.v = std::max(e.v, dev(x(a, b), x(a, b - 1), x(a, b + 1)));
      } else if ((a & 1) && (b & 1)) {
        e.diagonal = std::max({e.diagonal, dev(x(a, b), x(a - 1, b - 1), x(a + 1, b + 1)),
                               dev(x(a, b), x(a + 1, b - 1), x(a - 1, b + 1))});
      }
    }
  }
  return e;
}

// Safety factor on the sampled midpoint deviation (tessellate.h, "Sampling").
constexpr double kSampleSafety = 5.0 / 3.0;

// Segments {n_u, n_v} for patch `cp`: the fewest the sampled midpoint deviation allows,
// never more than the bound `most` (which is proved).
std::array<int, 2> sampled_segments(const ControlNet& cp, double tol, std::array<int, 2> most,
                                    std::vector<BernsteinTable>& tables,
                                    std::vector<Vector3d>& scratch) {
  const double limit = tol / kSampleSafety;
  auto passes = [&](int nu, int nv) {
    const MidpointError e = midpoint_error(cp, nu, nv, tables, scratch);
    return e.u <= limit && e.v <= limit && e.diagonal <= limit;
  };
  // Grow from one segment: the deviation falls as 1 / n^2, so scale each failing direction
  // by the square root of its excess (a diagonal failure by either direction's).
  std::array<int, 2> n = {1, 1};
  for (;;) {
    if (n[0] >= most[0] && n[1] >= most[1]) return most;
    const MidpointError e = midpoint_error(cp, n[0], n[1], tables, scratch);
    if (e.u <= limit && e.v <= limit && e.diagonal <= limit) break;
    const double excess[2] = {std::max(e.u, e.diagonal) / limit, std::max(e.v, e.diagonal) / limit};
    const std::array<int, 2> before = n;
    for (int d = 0; d < 2; ++d) {
      if (!(excess[d] <= 1.0)) {
        n[d] = std::min(most[d],
                        std::max(n[d] + 1, capped_count(std::ceil(n[d] * std::sqrt(excess[d])))));
      }
    }
    if (n == before) return most;  // the failing direction is at the bound already
  }
  // The growth steps may overshoot by a segment or so.
  for (int d = 0; d < 2; ++d) {
    while (n[d] > 1) {
      std::array<int, 2> fewer = n;
      --fewer[d];
      if (!passes(fewer[0], fewer[1])) break;
      n = fewer;
    }
  }
  return n;
}

}  // namespace

std::array<Eigen::Vector2d, 3> triangle_uv(const Tessellation& tess, std::size_t t) {
  return tess.triangle_uvs[t];
}

Tessellation tessellate_uniform(const PatchSurface& surface, int n) {
  n = std::max(n, 1);
  return tessellate_counts(surface, std::vector<std::array<int, 2>>(surface.patches.size(), {n, n}),
                           std::vector<std::array<int, 4>>(surface.patches.size(), {n, n, n, n}));
}

Tessellation tessellate_adaptive(const PatchSurface& surface, double chordal_tolerance_mm) {
  const int np = static_cast<int>(surface.patches.size());
  std::vector<std::array<int, 2>> grid(static_cast<std::size_t>(np));
  std::vector<BernsteinTable> tables(2 * static_cast<std::size_t>(kMaxSideSegments) + 1);
  std::vector<Vector3d> scratch;
  for (int p = 0; p < np; ++p) {
    const ControlNet& cp = surface.patches[p].cp;
    grid[p] = sampled_segments(cp, chordal_tolerance_mm, bound_segments(cp, chordal_tolerance_mm),
                               tables, scratch);
  }
  std::vector<LinkState> state(static_cast<std::size_t>(np) * 4);
  std::vector<char> degenerate(state.size());
  for (int p = 0; p < np; ++p) {
    for (int s = 0; s < 4; ++s) {
      state[static_cast<std::size_t>(p) * 4 + s] = check_link(surface, p, s);
      degenerate[static_cast<std::size_t>(p) * 4 + s] = side_is_degenerate(surface.patches[p], s);
    }
  }
  // A shared side takes the larger of its two patches' counts along it; any other side
  // the patch's own. A patch with strips on two opposite sides keeps one grid line between
  // them (n >= 2 across), which may raise a side count elsewhere: repeat until settled
  // (counts only rise, so it ends).
  std::vector<std::array<int, 4>> sides(static_cast<std::size_t>(np));
  for (bool changed = true; changed;) {
    changed = false;
    for (int p = 0; p < np; ++p) {
      for (int s = 0; s < 4; ++s) {
        int m = grid[p][s & 1];
        if (state[static_cast<std::size_t>(p) * 4 + s] == LinkState::kShared) {
          const PatchSide& link = surface.adjacency[p][s];
          m = std::max(m, grid[static_cast<std::size_t>(link.patch)][link.side & 1]);
        }
        sides[p][s] = m;
      }
    }
    for (int p = 0; p < np; ++p) {
      auto stitched = [&](int s) {
        return !degenerate[static_cast<std::size_t>(p) * 4 + s] && sides[p][s] != grid[p][s & 1];
      };
      for (int d = 0; d < 2; ++d) {
        // Sides 1, 3 (along v) bound the grid's columns, sides 0, 2 its rows.
        if (grid[p][d] < 2 && stitched(d == 0 ? 1 : 0) && stitched(d == 0 ? 3 : 2)) {
          grid[p][d] = 2;
          changed = true;
        }
      }
    }
  }
  return tessellate_counts(surface, std::move(grid), std::move(sides));
}

}  // namespace bodyskin
