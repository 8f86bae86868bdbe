// Closed PatchSurfaces for the measure and tessellate tests, built here (the patch
// stage builds its surfaces its own way):
//  - a cube of six flat patches (optionally warped in its faces' planes, or with a
//    bulged top), adjacency found by matching side control points;
//  - tensor-product uniform cubic B-spline surfaces converted to Bezier patches
//    (Piegl & Tiller, ch. 5): periodic in u; in v either periodic (torus) or clamped
//    with collapsed end rows (poles: a sphere-like surface of triangular patches).
// Every shared side is cut from one global Bezier control grid, so neighbours share
// their boundary control points bit for bit, as the PatchSurface contract asks.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <map>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "core/patch_surface.h"
#include "core/tri_mesh.h"

namespace bodyskin::test {

using Eigen::Vector3d;
using Grid = std::vector<std::vector<Vector3d>>;  // [row: v][column: u]

// ---------------------------------------------------------------- adjacency by points

inline std::uint64_t bits(double d) {
  if (d == 0.0) d = 0.0;
  std::uint64_t b;
  std::memcpy(&b, &d, sizeof b);
  return b;
}
inline std::array<std::uint64_t, 12> side_key(const std::array<Vector3d, 4>& pts, bool reversed) {
  std::array<std::uint64_t, 12> k{};
  for (int i = 0; i < 4; ++i) {
    const Vector3d& p = pts[reversed ? 3 - i : i];
    for (int c = 0; c < 3; ++c) k[static_cast<std::size_t>(3 * i + c)] = bits(p[c]);
  }
  return k;
}
inline bool all_same(const std::array<Vector3d, 4>& pts) {
  return pts[0] == pts[1] && pts[0] == pts[2] && pts[0] == pts[3];
}

// Links every side to the one other side with exactly the same four control points
// (in either order); sides whose points all coincide stay unlinked (collapsed rows).
// Throws when a side matches zero or several others.
inline void link_by_points(PatchSurface& s) {
  struct Entry {
    int patch, side;
    bool forward;
  };
  std::map<std::array<std::uint64_t, 12>, std::vector<Entry>> sides;
  for (int p = 0; p < static_cast<int>(s.patches.size()); ++p) {
    for (int e = 0; e < 4; ++e) {
      const auto pts = side_points(s.patches[p], e);
      if (all_same(pts)) continue;
      const auto f = side_key(pts, false), r = side_key(pts, true);
      const bool forward = f <= r;
      sides[forward ? f : r].push_back({p, e, forward});
    }
  }
  s.adjacency.assign(s.patches.size(), {});
  for (const auto& [key, v] : sides) {
    if (v.size() != 2) throw std::runtime_error("link_by_points: a side without exactly one match");
    const bool rev = v[0].forward != v[1].forward;
    s.adjacency[v[0].patch][v[0].side] = {v[1].patch, static_cast<std::int8_t>(v[1].side), rev,
                                          false};
    s.adjacency[v[1].patch][v[1].side] = {v[0].patch, static_cast<std::int8_t>(v[0].side), rev,
                                          false};
  }
}

// ---------------------------------------------------------------- cube

// Six flat patches on [0, s]^3 + origin, control points on a 4 x 4 lattice of each face
// (linear parametrisation), Su x Sv outwards. `warp` (if set) maps each local
// coordinate in [0, s] (same input, same output: shared points stay identical).
// `interior` (if set) moves each face's four interior control points.
inline PatchSurface make_cube(double s, const Vector3d& origin,
                              const std::function<double(double)>& warp = {},
                              const std::function<void(int face, ControlNet&)>& interior = {}) {
  struct Face {
    Vector3d o, eu, ev;
  };
  const Vector3d X = Vector3d::UnitX(), Y = Vector3d::UnitY(), Z = Vector3d::UnitZ();
  const Vector3d O = Vector3d::Zero();
  const std::array<Face, 6> faces = {{
      {X, Y, Z},  // +x
      {O, Z, Y},  // -x
      {Y, Z, X},  // +y
      {O, X, Z},  // -y
      {Z, X, Y},  // +z (face 4)
      {O, Y, X},  // -z
  }};
  PatchSurface out;
  for (int f = 0; f < 6; ++f) {
    Patch p;
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) {
        Vector3d local;
        for (int c = 0; c < 3; ++c) {
          // Every term is 0, s or s * (k / 3): bit-identical on both faces of an edge.
          local[c] =
              s * faces[f].o[c] + s * (j / 3.0) * faces[f].eu[c] + s * (i / 3.0) * faces[f].ev[c];
          if (warp) local[c] = warp(local[c]);
        }
        p.cp[i][j] = local;
      }
    }
    if (interior) interior(f, p.cp);
    for (auto& row : p.cp) {
      for (auto& q : row) q += origin;
    }
    out.patches.push_back(p);
  }
  link_by_points(out);
  return out;
}

// Sets the cusp flag on both sides of every link that satisfies `pred(patch, other)`.
inline void flag_cusps(PatchSurface& s, const std::function<bool(int, int)>& pred) {
  for (int p = 0; p < static_cast<int>(s.adjacency.size()); ++p) {
    for (auto& link : s.adjacency[p]) {
      if (link.patch >= 0 && pred(p, link.patch)) link.cusp = true;
    }
  }
}

// ---------------------------------------------------------------- B-spline -> Bezier

// Periodic uniform cubic B-spline with control points P[0..N-1] (wrapping): span k runs
// over P[k-1..k+2]; its Bezier points are global points 3k .. 3k+3 (mod 3N). Written
// as offsets from P[k] so that equal inputs give exactly that point (collapsed rows stay
// exactly collapsed).
inline std::vector<Vector3d> periodic_to_bezier(const std::vector<Vector3d>& P) {
  const int n = static_cast<int>(P.size());
  std::vector<Vector3d> b(static_cast<std::size_t>(3 * n));
  for (int k = 0; k < n; ++k) {
    const Vector3d& a = P[static_cast<std::size_t>((k + n - 1) % n)];
    const Vector3d& m = P[static_cast<std::size_t>(k)];
    const Vector3d& c = P[static_cast<std::size_t>((k + 1) % n)];
    b[static_cast<std::size_t>(3 * k)] = m + ((a - m) + (c - m)) / 6.0;
    b[static_cast<std::size_t>(3 * k + 1)] = m + (c - m) / 3.0;
    b[static_cast<std::size_t>(3 * k + 2)] = m + 2.0 * (c - m) / 3.0;
  }
  return b;
}

// Clamped uniform cubic B-spline, knots {0,0,0,0,1,2,...,M-1,M,M,M,M}, M + 3 control
// points: Boehm knot insertion of each inner knot up to multiplicity 3 gives the
// 3M + 1 Bezier points. The end points are kept exactly.
inline std::vector<Vector3d> clamped_to_bezier(const std::vector<Vector3d>& P) {
  const int m = static_cast<int>(P.size()) - 3;
  if (m < 1) throw std::runtime_error("clamped_to_bezier: need at least 4 control points");
  std::vector<double> U;
  for (int i = 0; i < 4; ++i) U.push_back(0.0);
  for (int i = 1; i < m; ++i) U.push_back(i);
  for (int i = 0; i < 4; ++i) U.push_back(m);
  std::vector<Vector3d> Q = P;
  for (int knot = 1; knot < m; ++knot) {
    for (int rep = 0; rep < 2; ++rep) {
      const double t = knot;
      int k = 0;  // last index with U[k] <= t
      while (k + 1 < static_cast<int>(U.size()) && U[static_cast<std::size_t>(k + 1)] <= t) ++k;
      std::vector<Vector3d> R(Q.size() + 1);
      for (int i = 0; i <= static_cast<int>(Q.size()); ++i) {
        if (i <= k - 3) {
          R[static_cast<std::size_t>(i)] = Q[static_cast<std::size_t>(i)];
        } else if (i <= k) {
          const double a = (t - U[static_cast<std::size_t>(i)]) /
                           (U[static_cast<std::size_t>(i + 3)] - U[static_cast<std::size_t>(i)]);
          R[static_cast<std::size_t>(i)] =
              (1.0 - a) * Q[static_cast<std::size_t>(i - 1)] + a * Q[static_cast<std::size_t>(i)];
        } else {
          R[static_cast<std::size_t>(i)] = Q[static_cast<std::size_t>(i - 1)];
        }
      }
      U.insert(U.begin() + k + 1, t);
      Q = std::move(R);
    }
  }
  return Q;
}

struct BSplineSurface {
  PatchSurface surface;
  int spans_u = 0, spans_v = 0;  // patch (a, b) is surface.patches[b * spans_u + a]
  Grid bezier;                   // the global Bezier grid the patches were cut from
};

// ctrl[row][col]: u (columns) periodic; v (rows) periodic or clamped. `edit` may change
// the global Bezier grid before patches are cut from it. Adjacency from the structure
// (no reversed links): side 1 of (a, b) <-> side 3 of (a + 1, b), side 2 <-> side 0 of
// (a, b + 1); clamped ends have no neighbour.
inline BSplineSurface bspline_surface(const Grid& ctrl, bool v_periodic,
                                      const std::function<void(Grid&)>& edit = {}) {
  const int rows = static_cast<int>(ctrl.size());
  const int cols = static_cast<int>(ctrl[0].size());
  BSplineSurface r;
  r.spans_u = cols;
  r.spans_v = v_periodic ? rows : rows - 3;
  const int brows = v_periodic ? 3 * rows : 3 * r.spans_v + 1;
  // v first (columns), then u (rows): the pole rows stay exact through both.
  Grid colwise(static_cast<std::size_t>(brows),
               std::vector<Vector3d>(static_cast<std::size_t>(cols)));
  for (int j = 0; j < cols; ++j) {
    std::vector<Vector3d> col;
    for (int i = 0; i < rows; ++i) col.push_back(ctrl[i][j]);
    const auto b = v_periodic ? periodic_to_bezier(col) : clamped_to_bezier(col);
    for (int i = 0; i < brows; ++i) colwise[i][j] = b[static_cast<std::size_t>(i)];
  }
  r.bezier.resize(static_cast<std::size_t>(brows));
  for (int i = 0; i < brows; ++i) r.bezier[i] = periodic_to_bezier(colwise[i]);
  if (edit) edit(r.bezier);
  const int bcols = 3 * cols;
  PatchSurface& s = r.surface;
  for (int b = 0; b < r.spans_v; ++b) {
    for (int a = 0; a < r.spans_u; ++a) {
      Patch p;
      for (int i = 0; i < 4; ++i) {
        for (int j = 0; j < 4; ++j) {
          p.cp[i][j] = r.bezier[static_cast<std::size_t>((3 * b + i) % brows)]
                               [static_cast<std::size_t>((3 * a + j) % bcols)];
        }
      }
      s.patches.push_back(p);
    }
  }
  s.adjacency.assign(s.patches.size(), {});
  auto id = [&](int a, int b) { return b * r.spans_u + a; };
  for (int b = 0; b < r.spans_v; ++b) {
    for (int a = 0; a < r.spans_u; ++a) {
      auto& adj = s.adjacency[id(a, b)];
      adj[1] = {id((a + 1) % r.spans_u, b), 3, false, false};
      adj[3] = {id((a + r.spans_u - 1) % r.spans_u, b), 1, false, false};
      if (v_periodic || b + 1 < r.spans_v) adj[2] = {id(a, (b + 1) % r.spans_v), 0, false, false};
      if (v_periodic || b > 0) adj[0] = {id(a, (b + r.spans_v - 1) % r.spans_v), 2, false, false};
    }
  }
  return r;
}

// Control grid of a lumpy torus (major radius R, minor r, radii jittered by up to
// `jitter` relative, seeded): u around the Z axis, v around the tube; outward.
inline Grid torus_grid(int nu, int nv, double R, double r, double jitter, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> d(-jitter, jitter);
  Grid g(static_cast<std::size_t>(nv), std::vector<Vector3d>(static_cast<std::size_t>(nu)));
  for (int i = 0; i < nv; ++i) {
    for (int j = 0; j < nu; ++j) {
      const double phi = 2 * std::numbers::pi * i / nv, th = 2 * std::numbers::pi * j / nu;
      const double rr = r * (1 + d(rng));
      g[i][j] = Vector3d((R + rr * std::cos(phi)) * std::cos(th),
                         (R + rr * std::cos(phi)) * std::sin(th), rr * std::sin(phi));
    }
  }
  return g;
}

// Control grid of a lumpy sphere-like body of radius ~rad about `c`, for a clamped v
// with `m` spans (m + 3 rows): row 0 the south pole, row 1 a ring at the pole's height
// (so the pole has a horizontal tangent plane), rows 2 .. m latitudes, row m + 1 a ring
// at the north pole's height, row m + 2 the north pole. u around the Z axis; outward.
inline Grid sphere_grid(int nu, int m, double rad, const Vector3d& c, double jitter,
                        unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> d(-jitter, jitter);
  const int rows = m + 3;
  Grid g(static_cast<std::size_t>(rows), std::vector<Vector3d>(static_cast<std::size_t>(nu)));
  for (int j = 0; j < nu; ++j) {
    g[0][j] = c + Vector3d(0, 0, -rad);
    g[rows - 1][j] = c + Vector3d(0, 0, rad);
  }
  for (int i = 1; i < rows - 1; ++i) {
    for (int j = 0; j < nu; ++j) {
      const double th = 2 * std::numbers::pi * j / nu;
      double ring, z;
      if (i == 1 || i == rows - 2) {
        ring = 0.45 * rad * (1 + d(rng));
        z = i == 1 ? -rad : rad;
      } else {
        const double lat = std::numbers::pi * (static_cast<double>(i - 1) / (m)-0.5);
        ring = 1.15 * rad * std::cos(lat) * (1 + d(rng));
        z = 1.1 * rad * std::sin(lat) * (1 + d(rng));
      }
      g[i][j] = c + Vector3d(ring * std::cos(th), ring * std::sin(th), z);
    }
  }
  return g;
}

// ---------------------------------------------------------------- transforms

inline PatchSurface transformed(PatchSurface s, const Eigen::Isometry3d& T) {
  for (auto& p : s.patches) {
    for (auto& row : p.cp) {
      for (auto& q : row) q = T * q;
    }
  }
  return s;
}

inline Eigen::Isometry3d random_motion(std::mt19937& rng, double max_shift) {
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> u(-max_shift, max_shift);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  q.normalize();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q.toRotationMatrix();
  T.translation() = Vector3d(u(rng), u(rng), u(rng));
  return T;
}

// Same surface, patch domain turned by 90 degrees: S'(u, v) = S(v, 1 - u), which keeps
// Su x Sv's direction.
inline void rotate_domain(Patch& p) {
  ControlNet r;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) r[j][3 - i] = p.cp[i][j];
  }
  p.cp = r;
}

// Same surface, u reversed: S'(u, v) = S(1 - u, v), normals flipped.
inline void flip_u(Patch& p) {
  for (auto& row : p.cp) {
    std::swap(row[0], row[3]);
    std::swap(row[1], row[2]);
  }
}

// ---------------------------------------------------------------- mesh checks

struct MeshTopology {
  int boundary_edges = 0;     // directed edges whose reverse is missing
  int nonmanifold_edges = 0;  // directed edges used more than once (or misoriented pairs)
  int degenerate_triangles = 0;
  int bad_indices = 0;
  int unused_vertices = 0;
  long long euler = 0;  // V - E + F
};

inline MeshTopology topology(const TriMesh& m) {
  MeshTopology t;
  std::map<std::pair<int, int>, int> directed;
  std::vector<char> used(m.vertices.size(), 0);
  const int nv = static_cast<int>(m.vertices.size());
  for (const auto& tri : m.triangles) {
    bool ok = true;
    for (int k = 0; k < 3; ++k) {
      if (tri[k] < 0 || tri[k] >= nv) ok = false;
    }
    if (!ok) {
      ++t.bad_indices;
      continue;
    }
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[2] == tri[0]) ++t.degenerate_triangles;
    for (int k = 0; k < 3; ++k) {
      used[static_cast<std::size_t>(tri[k])] = 1;
      ++directed[{tri[k], tri[(k + 1) % 3]}];
    }
  }
  long long undirected = 0;
  for (const auto& [e, count] : directed) {
    if (count > 1) ++t.nonmanifold_edges;
    auto it = directed.find({e.second, e.first});
    if (it == directed.end()) {
      ++t.boundary_edges;
      ++undirected;
    } else if (e.first < e.second) {
      ++undirected;
    }
  }
  for (char u : used) t.unused_vertices += u ? 0 : 1;
  t.euler = static_cast<long long>(m.vertices.size()) - undirected +
            static_cast<long long>(m.triangles.size());
  return t;
}

inline double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

}  // namespace bodyskin::test
