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

// Segments along side `side`: n_u on sides 0 and 2, n_v on sides 1 and 3.
int side_count(const std::array<int, 2>& grid, int side) { return grid[side & 1]; }

// Grid coordinates (a along u, b along v) of point k of side `side` (as walked).
void side_grid(int side, int k, const std::array<int, 2>& grid, int* a, int* b) {
  switch (side) {
    case 0:
      *a = k;
      *b = 0;
      break;
    case 1:
      *a = grid[0];
      *b = k;
      break;
    case 2:
      *a = k;
      *b = grid[1];
      break;
    default:
      *a = 0;
      *b = k;
      break;
  }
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

// The welded tessellation with grid[p] = {n_u, n_v} segments on patch p (each >= 1).
Tessellation tessellate_grid(const PatchSurface& surface, std::vector<std::array<int, 2>> grid) {
  Tessellation out;
  const int np = static_cast<int>(surface.patches.size());
  if (np == 0) return out;
  out.patch_grid = std::move(grid);
  const auto& counts = out.patch_grid;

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

  // ---- Per patch: evaluate the grid, index it, emit triangles and normals ----
  // side_vert[side_start[4p + s] + k - 1]: vertex of inner point k of side s of patch p.
  std::vector<std::size_t> side_start(static_cast<std::size_t>(np) * 4 + 1, 0);
  for (int p = 0; p < np; ++p) {
    for (int s = 0; s < 4; ++s) {
      const std::size_t i = static_cast<std::size_t>(p) * 4 + s;
      side_start[i + 1] = side_start[i] + static_cast<std::size_t>(side_count(counts[p], s) - 1);
    }
  }
  std::vector<int> side_vert(side_start.back());
  std::vector<Vector3d> acc;  // per vertex, sum of unit normals
  acc.reserve(estimate);
  int max_count = 1;
  for (const auto& c : counts) max_count = std::max({max_count, c[0], c[1]});
  std::vector<BernsteinTable> tables(static_cast<std::size_t>(max_count) + 1);
  std::vector<Vector3d> gs, gn;
  std::vector<int> idx;
  out.mesh.triangles.reserve(2 * estimate);
  out.triangle_patch.reserve(out.mesh.triangles.capacity());
  out.triangle_cell.reserve(out.mesh.triangles.capacity());

  for (int p = 0; p < np; ++p) {
    const ControlNet& cp = surface.patches[p].cp;
    const int nu = counts[p][0], nv = counts[p][1];
    const int g = nu + 1;
    auto at = [g](int a, int b) { return static_cast<std::size_t>(b * g + a); };
    const BernsteinTable& tu = table_for(tables, nu);
    const BernsteinTable& tv = table_for(tables, nv);
    gs.resize(static_cast<std::size_t>(g * (nv + 1)));
    gn.resize(gs.size());
    idx.resize(gs.size());
    const double diag = control_net_diagonal(cp);
    const double min_cross = kUndefinedNormalRelTol * diag * diag;
    for (int b = 0; b <= nv; ++b) {
      const auto& bv = tv.b[b];
      const auto& dv = tv.d[b];
      Vector3d rowp[4], rowd[4];  // contracted over the rows (v direction)
      for (int j = 0; j < 4; ++j) {
        rowp[j] = bv[0] * cp[0][j] + bv[1] * cp[1][j] + bv[2] * cp[2][j] + bv[3] * cp[3][j];
        rowd[j] = dv[0] * cp[0][j] + dv[1] * cp[1][j] + dv[2] * cp[2][j] + dv[3] * cp[3][j];
      }
      for (int a = 0; a <= nu; ++a) {
        const auto& bu = tu.b[a];
        const auto& du = tu.d[a];
        gs[at(a, b)] = bu[0] * rowp[0] + bu[1] * rowp[1] + bu[2] * rowp[2] + bu[3] * rowp[3];
        const Vector3d su = du[0] * rowp[0] + du[1] * rowp[1] + du[2] * rowp[2] + du[3] * rowp[3];
        const Vector3d sv = bu[0] * rowd[0] + bu[1] * rowd[1] + bu[2] * rowd[2] + bu[3] * rowd[3];
        Vector3d c = su.cross(sv);
        double len = c.norm();
        if (!(len >= min_cross && std::isfinite(len))) {
          // Collapsed corner or row: the limit normal, a little towards the patch centre.
          const double u0 = static_cast<double>(a) / nu, v0 = static_cast<double>(b) / nv;
          for (double step : kNormalSteps) {
            Vector3d su2, sv2;
            patch_derivatives(cp, u0 + 2.0 * step * (0.5 - u0), v0 + 2.0 * step * (0.5 - v0),
                              nullptr, &su2, &sv2);
            c = su2.cross(sv2);
            len = c.norm();
            if (len >= min_cross && std::isfinite(len)) break;
          }
        }
        gn[at(a, b)] =
            (len >= min_cross && std::isfinite(len)) ? Vector3d(c / len) : Vector3d::Zero();
      }
    }

    auto new_vertex = [&](const Vector3d& x) {
      verts.push_back(x);
      return static_cast<int>(verts.size()) - 1;
    };
    // Corners.
    const std::size_t pc = static_cast<std::size_t>(p) * 4;
    idx[at(0, 0)] = corner_vertex[static_cast<std::size_t>(corner_id[pc + 0])];
    idx[at(nu, 0)] = corner_vertex[static_cast<std::size_t>(corner_id[pc + 1])];
    idx[at(0, nv)] = corner_vertex[static_cast<std::size_t>(corner_id[pc + 2])];
    idx[at(nu, nv)] = corner_vertex[static_cast<std::size_t>(corner_id[pc + 3])];
    // Sides: collapsed, copied from the owner, or owned here.
    for (int s = 0; s < 4; ++s) {
      const int n = side_count(counts[p], s);
      int* mine = side_vert.data() + side_start[pc + static_cast<std::size_t>(s)];
      if (degenerate[pc + static_cast<std::size_t>(s)]) {
        const int v = corner_vertex[static_cast<std::size_t>(
            corner_id[pc + static_cast<std::size_t>(kSideStart[s])])];
        std::fill(mine, mine + (n - 1), v);
      } else {
        const PatchSide& link = surface.adjacency.size() > static_cast<std::size_t>(p)
                                    ? surface.adjacency[p][s]
                                    : PatchSide{};
        const bool from_owner = n > 1 && check_link(surface, p, s) == LinkState::kShared &&
                                (link.patch < p || (link.patch == p && link.side < s)) &&
                                side_count(counts[link.patch], link.side) == n;
        if (from_owner) {
          const int* src = side_vert.data() + side_start[static_cast<std::size_t>(link.patch) * 4 +
                                                         static_cast<std::size_t>(link.side)];
          for (int k = 1; k < n; ++k) mine[k - 1] = src[(link.reversed ? n - k : k) - 1];
        } else {
          for (int k = 1; k < n; ++k) {
            int a, b;
            side_grid(s, k, counts[p], &a, &b);
            mine[k - 1] = new_vertex(gs[at(a, b)]);
          }
        }
      }
      for (int k = 1; k < n; ++k) {
        int a, b;
        side_grid(s, k, counts[p], &a, &b);
        idx[at(a, b)] = mine[k - 1];
      }
    }
    // Interior.
    for (int b = 1; b < nv; ++b) {
      for (int a = 1; a < nu; ++a) idx[at(a, b)] = new_vertex(gs[at(a, b)]);
    }
    // Normals.
    acc.resize(verts.size(), Vector3d::Zero());
    for (std::size_t i = 0; i < idx.size(); ++i) acc[static_cast<std::size_t>(idx[i])] += gn[i];
    // Triangles, counter-clockwise in (u, v); drop those with a repeated vertex.
    auto emit = [&](int x, int y, int z, std::uint32_t cell) {
      if (x == y || y == z || z == x) return;
      out.mesh.triangles.push_back({x, y, z});
      out.triangle_patch.push_back(p);
      out.triangle_cell.push_back(cell);
    };
    for (int b = 0; b < nv; ++b) {
      for (int a = 0; a < nu; ++a) {
        const int v00 = idx[at(a, b)], v10 = idx[at(a + 1, b)];
        const int v01 = idx[at(a, b + 1)], v11 = idx[at(a + 1, b + 1)];
        const auto cell = static_cast<std::uint32_t>(2 * (b * nu + a));
        emit(v00, v10, v11, cell);
        emit(v00, v11, v01, cell + 1);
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

// Segments {n_u, n_v} a patch needs for the tolerance on its own (tessellate.h, "Bound").
std::array<int, 2> needed_segments(const ControlNet& cp, double tol) {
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
  auto count = [tol](double need) {
    const double n = std::ceil(std::sqrt(need / tol));
    if (!(n < kMaxSideSegments)) return kMaxSideSegments;  // beyond the cap, or NaN
    return std::max(1, static_cast<int>(n));
  };
  return {count(1.5 * duu + 2.25 * duv), count(1.5 * dvv + 2.25 * duv)};
}

}  // namespace

std::array<Eigen::Vector2d, 3> triangle_uv(const Tessellation& tess, std::size_t t) {
  const std::array<int, 2>& grid =
      tess.patch_grid[static_cast<std::size_t>(tess.triangle_patch[t])];
  const std::uint32_t cell = tess.triangle_cell[t];
  const int half = static_cast<int>(cell & 1u);
  const int a = static_cast<int>((cell >> 1) % static_cast<std::uint32_t>(grid[0]));
  const int b = static_cast<int>((cell >> 1) / static_cast<std::uint32_t>(grid[0]));
  auto uv = [&](int i, int j) {
    return Eigen::Vector2d(static_cast<double>(i) / grid[0], static_cast<double>(j) / grid[1]);
  };
  if (half == 0) return {uv(a, b), uv(a + 1, b), uv(a + 1, b + 1)};
  return {uv(a, b), uv(a + 1, b + 1), uv(a, b + 1)};
}

Tessellation tessellate_uniform(const PatchSurface& surface, int n) {
  n = std::max(n, 1);
  return tessellate_grid(surface, std::vector<std::array<int, 2>>(surface.patches.size(), {n, n}));
}

Tessellation tessellate_adaptive(const PatchSurface& surface, double chordal_tolerance_mm) {
  const int np = static_cast<int>(surface.patches.size());
  // Node 2p: the u count of patch p (sides 0, 2); node 2p + 1: its v count (sides 1, 3).
  std::vector<int> parent(static_cast<std::size_t>(np) * 2);
  std::iota(parent.begin(), parent.end(), 0);
  for (int p = 0; p < np; ++p) {
    for (int s = 0; s < 4; ++s) {
      if (check_link(surface, p, s) != LinkState::kShared) continue;
      const PatchSide& link = surface.adjacency[p][s];
      const int a = find_root(parent, 2 * p + (s & 1));
      const int b = find_root(parent, 2 * link.patch + (link.side & 1));
      if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
    }
  }
  std::vector<int> class_count(parent.size(), 1);
  std::vector<std::array<int, 2>> grid(static_cast<std::size_t>(np));
  for (int p = 0; p < np; ++p) {
    grid[p] = needed_segments(surface.patches[p].cp, chordal_tolerance_mm);
    for (int d = 0; d < 2; ++d) {
      int& c = class_count[static_cast<std::size_t>(find_root(parent, 2 * p + d))];
      c = std::max(c, grid[p][d]);
    }
  }
  for (int p = 0; p < np; ++p) {
    for (int d = 0; d < 2; ++d) {
      grid[p][d] = class_count[static_cast<std::size_t>(find_root(parent, 2 * p + d))];
    }
  }
  return tessellate_grid(surface, std::move(grid));
}

}  // namespace bodyskin
