#include "tessellate/tessellate.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <unordered_map>

#include "core/closest_point.h"
#include "core/disjoint_set.h"

// How tessellate.h's functions work (the contracts are in the header).
//
// Each patch gets a regular grid of {n_u, n_v} segments ("interior counts") and each side
// its own count; where a side's count differs from the grid's, the grid's outer row or
// column next to it is zipped to the side's polyline by a strip (below). The points on a
// shared side are computed once and used by both patches, a degenerate side is one vertex,
// so that a watertight patch surface gives a closed mesh. tessellate_uniform gives every
// patch and side n segments (no strips); tessellate_adaptive picks the counts for a
// chordal tolerance.
//
// Welding:
//  - patch corners by the exact bit pattern of the corner control point (shared
//    corners have identical control points, however many patches meet there: 3, 5 ...
//    at extraordinary vertices). Two corners that coincide exactly are one vertex even
//    if the patches are not linked (a surface touching itself would be pinched there).
//  - the inner points of a shared side (check_link == kShared) are evaluated once,
//    on the owner (the lower (patch, side) of the two), and indexed by both patches.
//    Sides whose link is missing, asymmetric or mismatched get their own points, so a
//    broken surface gives an open mesh rather than a silently stitched one.
//  - a degenerate side (side_is_degenerate) is one vertex: its two corners are merged,
//    and the grid row on it is that vertex n times, so the row of cells next to it
//    becomes a fan. Triangles with a repeated vertex are dropped.
//  - a shared side is welded only when both patches give it the same number of segments
//    (always so from tessellate_uniform and tessellate_adaptive).
//
// Strips. A side with m segments, whose grid has n along it: the side's polyline
// (parameters k / m) and the grid's first line inside (parameters c / n, the columns or
// rows the grid keeps) are zipped by always advancing the chain whose next point has the
// smaller parameter (ties: the side). A strip triangle thus spans at most one grid cell
// along the side (m >= n) and exactly one across it; the corners of adjacent strips meet
// on the cell diagonal from the patch corner.
//
// Thinned lines (tessellate_adaptive only). Next to a collapsed side the grid lines along
// it are short (the first one a fraction of a millimetre on the body), and n + 1 points on
// each would be hundredths of a millimetre apart: slivers, and vertices that a 14-bit
// Draco quantization (0.11 mm on a body) merges. So each inner grid line along a collapsed
// side keeps its own number of segments, a subset of the grid's points on it (evenly spread
// grid steps, its first and last always, so the side strips and the sides still meet it),
// and two consecutive lines are zipped as a side to its grid line is (ties: the line
// farther from the side, which gives a cell's two triangles where both keep a step). A
// pair of lines keeping every point is grid cells as elsewhere; the pole and a thinned
// first line are a fan, the pole taken at the middle grid step of each segment.
//
// Triangles are counter-clockwise in (u, v), hence face along Su x Sv (outwards).
// Normals: per vertex, the normalised mean of the exact unit normals of every patch
// point (grid or side polyline) that maps to the vertex (one patch inside a patch; at a
// cusp or crease the mean of both sides). Where Su x Sv vanishes (a collapsed corner or
// row) the patch contributes its normal a little inside (kNormalSteps towards the patch
// centre), the limit normal. A vertex with no defined normal at all (a wholly degenerate
// patch) gets the mean of its triangles' normals, or +Z if that is zero too.
//
// tessellate_adaptive's tolerance: no point of the exact surface farther than it from the
// triangle its (u, v) falls in, measured on the grid and the strips from the linear
// interpolant at the same parameters, between thinned lines from the triangle itself (the
// distance to the mesh is smaller still).
//
// Bound (proved, an upper limit on the counts). On a triangle spanning h_u x h_v in
// (u, v) the linear interpolant of S differs from S by at most
// (1/8) (h_u^2 M_uu + 2 h_u h_v M_uv + h_v^2 M_vv) (Taylor remainder at each vertex,
// weighted by the barycentric coordinates; the weighted variance of u over a triangle
// spanning h_u is at most h_u^2 / 4). For a bicubic Bezier patch |S_uu| <= 6 D_uu,
// |S_vv| <= 6 D_vv, |S_uv| <= 9 D_uv, D the largest second differences of the control net
// along u, along v and across (Piegl & Tiller, 2.5). With 2 h_u h_v <= h_u^2 + h_v^2 each
// direction takes half the tolerance:
//   n_u >= sqrt((3/2 D_uu + 9/4 D_uv) / tol),   n_v >= sqrt((3/2 D_vv + 9/4 D_uv) / tol).
//
// Sampling (the counts used). The bound is loose (convex-hull maxima, the two directions
// added), so each patch's {n_u, n_v} is the smallest pair (grown from {1, 1}, then trimmed)
// whose grid passes a sampled test: at the midpoint of every u edge, v edge and both cell
// diagonals, the surface is within tol / kSampleSafety (5/3) of the chord, or the bound
// when that is reached first. Why 5/3: to second order S - L on a triangle is
// sum_{i<j} c_ij l_i l_j (l barycentric), c_ij four times the deviation at the midpoint of
// edge ij, and sum l_i l_j <= 1/3: the triangle's worst point is at most 4/3 of its worst
// edge midpoint. A strip triangle's edges are not grid edges but span at most h_u x h_v;
// the midpoint deviation along such an edge is a quadratic in its slope, known at the
// slopes -1, 0, +1 (the two diagonals and the cross edge), and three-point interpolation
// on [-1, 1] amplifies by at most 5/4. 4/3 x 5/4 = 5/3; what is left (third-order terms,
// the variation of the second derivatives within a cell) is checked by the tests' denser
// sampling.
//
// Poles. Next to a collapsed side |S - L| is mostly parameter distortion within the surface
// (the row's points crowd together), which moves no surface point off the mesh, so the
// counts of thinned lines come from the distance to the triangles itself, within
// tol / kPoleSafety (1.25: the triangle itself is sampled, see kPoleSafety). Each inner
// grid line along a collapsed side starts from its own need (its chords within that of
// the line's curve at 1/4, 1/2, 3/4 of each chord); counts are made never to fall towards
// the pole (the running maximum outwards); then every triangle of every zipped or fanned
// pair of lines is sampled at the barycentric points (i, j, k) / 6 against the closest
// point of its mesh triangle, and a failure gives the line holding the triangle's base a
// quarter more segments (the other line when that one keeps all its points), until all
// pass. The outer lines (the pole, a side, a strip's grid line) keep all their points.
// What limits the thinning is mostly the twist term: an edge across two lines spanning
// du deviates by about du dv |S_uv| / 4, a quarter of the arc it spans along the line at
// the first line from the pole, so there the kept edges are a few tenths of a millimetre
// on the body (edges below a Draco step left next to poles are mostly strip edges from a
// side's first point to the first grid line, which the sides fix).
//
// Sides. A shared side takes the larger of its two patches' counts along it, so it
// depends on those two patches only; other sides take their patch's. A patch with strips
// on two opposite sides gets n >= 2 across them (one grid line left between the strips).
// Counts are capped at kMaxSideSegments (a 100 mm side then has 0.4 mm chords).
//
// Triangle budget. kMaxTessellationTriangles (10 M) is 13 times the 0.76 M of the sample
// body at the default tolerance (0.1 mm). Beyond it a run outgrows the 1 GiB memory
// budget of bench/bench_memory.sh (a welded mesh holds about 40 bytes a triangle, and the
// writers buffer as much again) and writes STL files of more than 500 MB; --tolerance
// 0.001 mm on the sample asked for about 76 M (3.8 GB of STL, 7.4 GB of memory, 293 s).
// estimate_adaptive_triangles takes the sampled counts of an even sample of
// kBudgetSamplePatches patches (all of them on a smaller surface), as 2 n_u n_v per patch
// scaled to the whole, so that a tolerance far too fine fails at once (the sample body at
// 0.001 mm: the command ends 0.5 s later than without outputs, 61 MB peak, instead of
// running 293 s in 7.4 GB). It comes out high, as it counts no thinned lines next to the
// poles: on the sample +8.4 % at 0.1 mm (826,525 for 762,760) and about +8 % at 0.001 mm
// (82.3 M; the STL of 3.8 GB held 76 M); mesh_export_test checks it.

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
  // Unit normal at (u0, v0), the patch's limit normal where Su x Sv vanishes (head of this file);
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

// The monotone zipper of two chains of points with m0 and m1 segments and common ends:
// tri(x, y, first) per triangle, with the points x, x + 1 of chain 0 and y of chain 1 when
// `first`, else x of chain 0 and y + 1, y of chain 1. Where both chains can advance,
// first_advances(x, y) chooses.
template <class First, class Tri>
void zip_chains(int m0, int m1, First first_advances, Tri tri) {
  for (int x = 0, y = 0; x < m0 || y < m1;) {
    const bool first = y == m1 || (x < m0 && first_advances(x, y));
    tri(x, y, first);
    if (first) {
      ++x;
    } else {
      ++y;
    }
  }
}

// Point k of a grid line keeping m of its w grid steps (1 <= m <= w): its grid step from the
// line's start. Strictly increasing in k, 0 at k = 0 and w at k = m.
int kept_step(int w, int m, int k) { return k * w / m; }

// Two grid lines keeping m0 and m1 of the same w steps, zipped by always advancing the line
// whose next point comes first (ties: line 1, which gives a grid cell's two triangles when
// both lines keep a step).
template <class Tri>
void zip_lines(int w, int m0, int m1, Tri tri) {
  zip_chains(
      m0, m1, [&](int x, int y) { return kept_step(w, m0, x + 1) < kept_step(w, m1, y + 1); }, tri);
}

// The triangles between two grid lines (as zip_lines), except that a collapsed line (a
// pole: every point one vertex) is fanned to the other: one triangle per segment, the
// pole taken at the middle grid step of the segment's span. The pole's parameter is free,
// and there its radial edges stay nearest their chords (from the pole at another u, an
// edge's surface curve spirals away from the chord, by up to a quarter of the row's radius
// times the angle between the two u).
template <class Tri>
void line_pair(int w, int m0, int m1, bool collapsed0, bool collapsed1, Tri tri) {
  auto middle = [&](int m, int k) { return (kept_step(w, m, k) + kept_step(w, m, k + 1)) / 2; };
  if (collapsed0 && !collapsed1) {
    for (int y = 0; y < m1; ++y) tri(middle(m1, y), y, false);
  } else if (collapsed1 && !collapsed0) {
    for (int x = 0; x < m0; ++x) tri(x, middle(m0, x), true);
  } else if (!collapsed0) {
    zip_lines(w, m0, m1, tri);
  }
}

// The sides of a patch that are stitched (their count is not the grid's along them), and the
// grid's columns a0..a1 and rows b0..b1 (a stitched side's row or column left out).
struct GridBox {
  std::array<bool, 4> stitched;
  int a0, a1, b0, b1;
};
GridBox grid_box(const std::array<int, 2>& grid, const std::array<int, 4>& sides,
                 const char* degenerate) {
  GridBox g;
  for (int s = 0; s < 4; ++s) g.stitched[s] = !degenerate[s] && sides[s] != grid[s & 1];
  g.a0 = g.stitched[3] ? 1 : 0;
  g.a1 = g.stitched[1] ? grid[0] - 1 : grid[0];
  g.b0 = g.stitched[0] ? 1 : 0;
  g.b1 = g.stitched[2] ? grid[1] - 1 : grid[1];
  return g;
}

// The grid lines of a patch next to a collapsed side that keep fewer points than the grid
// (head of this file, "Poles"). Lines run along u (rows, indexed by b) or, when `columns`, along v
// (indexed by a); line i keeps segments[i] of the w grid steps between the grid box's ends,
// the points kept_step(w, segments[i], k) from the start. Empty segments: the plain grid.
struct PoleLines {
  bool columns = false;
  std::vector<int> segments;  // per line index 0..n across; w on lines kept whole
};

// The state the steps of tessellate_counts share: the mesh being made, the corners' vertices,
// the vertices of every side's inner points, and the per-patch buffers.
struct CountsMesher {
  CountsMesher(const PatchSurface& s, const std::vector<PoleLines>& l, bool with_uvs)
      : surface(s), lines(l), uvs(with_uvs) {}

  const PatchSurface& surface;
  const std::vector<PoleLines>& lines;
  bool uvs;
  Tessellation out;
  int np = 0;
  std::size_t estimate = 2;        // vertices, about
  std::vector<int> corner_id;      // per patch corner 4p + c: the id of its exact position
  std::vector<int> corner_vertex;  // per position id: its class's vertex
  std::vector<char> degenerate;    // per patch side 4p + s
  // side_vert[side_start[4p + s] + k - 1]: vertex of inner point k of side s of patch p.
  std::vector<std::size_t> side_start;
  std::vector<int> side_vert;
  std::vector<Vector3d> acc;  // per vertex, sum of unit normals
  std::vector<BernsteinTable> tables;
  std::vector<int> idx;
  std::vector<char> keep;  // per grid box point: made (not left out by a thinned line)
  std::vector<std::pair<int, Vector3d>> point_normals;  // the patch's points: vertex, normal

  int new_vertex(const Vector3d& x) {
    out.mesh.vertices.push_back(x);
    return static_cast<int>(out.mesh.vertices.size()) - 1;
  }
  // Triangles, counter-clockwise in (u, v); drop those with a repeated vertex.
  void emit(int p, int x, int y, int z, const Vector2d& ux, const Vector2d& uy,
            const Vector2d& uz) {
    if (x == y || y == z || z == x) return;
    out.mesh.triangles.push_back({x, y, z});
    out.triangle_patch.push_back(p);
    if (uvs) out.triangle_uvs.push_back({ux, uy, uz});
  }
};

// One patch of tessellate_counts: its counts and its grid, columns a0..a1 and rows b0..b1
// of box (a stitched side's row or column left out), less the points that thinned lines
// leave out.
struct PatchPass {
  int p;
  const ControlNet& cp;
  int nu, nv;
  std::size_t pc;  // 4p: the patch's corners and sides
  double min_cross;
  GridBox box;
  int g;                  // grid box columns
  const PoleLines* thin;  // nullptr: no thinned lines
  int w;                  // grid steps along a thinned line

  std::size_t at(int a, int b) const {
    return static_cast<std::size_t>((b - box.b0) * g + (a - box.a0));
  }
  Vector2d grid_uv(int a, int b) const {
    return Vector2d(static_cast<double>(a) / nu, static_cast<double>(b) / nv);
  }
  std::array<int, 2> line_point(int line, int k) const {
    const int j = kept_step(w, thin->segments[static_cast<std::size_t>(line)], k);
    return thin->columns ? std::array{line, box.b0 + j} : std::array{box.a0 + j, line};
  }
};

// ---- Corners: one id per exact position, degenerate sides merge their two ends ----
void weld_corners(CountsMesher& m) {
  const PatchSurface& surface = m.surface;
  const int np = m.np;
  std::vector<Vector3d>& verts = m.out.mesh.vertices;
  std::unordered_map<PointKey, int, PointKeyHash> corner_ids;
  corner_ids.reserve(static_cast<std::size_t>(np) * 2);
  std::vector<int>& corner_id = m.corner_id;
  corner_id.assign(static_cast<std::size_t>(np) * 4, 0);
  std::vector<Vector3d> corner_pos;
  std::vector<char>& degenerate = m.degenerate;
  degenerate.assign(static_cast<std::size_t>(np) * 4, 0);
  for (int p = 0; p < np; ++p) {
    for (int c = 0; c < 4; ++c) {
      const Vector3d& x = corner_point(surface.patches[p].cp, c);
      auto [it, fresh] = corner_ids.try_emplace(key_of(x), static_cast<int>(corner_pos.size()));
      if (fresh) corner_pos.push_back(x);
      corner_id[static_cast<std::size_t>(p) * 4 + c] = it->second;
    }
  }
  // A class's vertex is at its smallest corner's position (unite_smaller).
  DisjointSet classes(corner_pos.size());
  for (int p = 0; p < np; ++p) {
    for (int s = 0; s < 4; ++s) {
      const bool d = side_is_degenerate(surface.patches[p], s);
      degenerate[static_cast<std::size_t>(p) * 4 + s] = d;
      if (!d) continue;
      classes.unite_smaller(corner_id[static_cast<std::size_t>(p) * 4 + kSideStart[s]],
                            corner_id[static_cast<std::size_t>(p) * 4 + kSideEnd[s]]);
    }
  }
  std::vector<int>& corner_vertex = m.corner_vertex;
  corner_vertex.assign(corner_pos.size(), -1);
  for (int i = 0; i < static_cast<int>(corner_pos.size()); ++i) {
    const int r = classes.find(i);
    if (corner_vertex[static_cast<std::size_t>(r)] < 0) {
      corner_vertex[static_cast<std::size_t>(r)] = static_cast<int>(verts.size());
      verts.push_back(corner_pos[static_cast<std::size_t>(r)]);
    }
    corner_vertex[static_cast<std::size_t>(i)] = corner_vertex[static_cast<std::size_t>(r)];
  }
}

// Where each side's inner points' vertices go; the buffers, sized for the largest count.
void lay_out_sides(CountsMesher& m) {
  const int np = m.np;
  const auto& counts = m.out.patch_grid;
  const auto& side_counts = m.out.side_segments;
  m.side_start.assign(static_cast<std::size_t>(np) * 4 + 1, 0);
  int max_count = 1;
  for (int p = 0; p < np; ++p) {
    for (int s = 0; s < 4; ++s) {
      const std::size_t i = static_cast<std::size_t>(p) * 4 + s;
      m.side_start[i + 1] = m.side_start[i] + static_cast<std::size_t>(side_counts[p][s] - 1);
      max_count = std::max(max_count, side_counts[p][s]);
    }
    max_count = std::max({max_count, counts[p][0], counts[p][1]});
  }
  m.side_vert.assign(m.side_start.back(), 0);
  m.acc.reserve(m.estimate);
  m.tables.resize(static_cast<std::size_t>(max_count) + 1);
  m.out.mesh.triangles.reserve(2 * m.estimate);
  m.out.triangle_patch.reserve(m.out.mesh.triangles.capacity());
  if (m.uvs) m.out.triangle_uvs.reserve(m.out.mesh.triangles.capacity());
}

PatchPass patch_pass(const CountsMesher& m, int p) {
  const ControlNet& cp = m.surface.patches[p].cp;
  const std::size_t pc = static_cast<std::size_t>(p) * 4;
  const double diag = control_net_diagonal(cp);
  const GridBox box = grid_box(m.out.patch_grid[p], m.out.side_segments[p], &m.degenerate[pc]);
  const PoleLines* thin =
      static_cast<std::size_t>(p) < m.lines.size() && !m.lines[p].segments.empty() ? &m.lines[p]
                                                                                   : nullptr;
  const int w = thin == nullptr ? 0 : thin->columns ? box.b1 - box.b0 : box.a1 - box.a0;
  return {p,
          cp,
          m.out.patch_grid[p][0],
          m.out.patch_grid[p][1],
          pc,
          kUndefinedNormalRelTol * diag * diag,
          box,
          box.a1 - box.a0 + 1,
          thin,
          w};
}

// Sides: collapsed, copied from the owner, or owned here.
void make_sides(CountsMesher& m, const PatchPass& pp) {
  const PatchSurface& surface = m.surface;
  const auto& side_counts = m.out.side_segments;
  const int p = pp.p;
  const std::size_t pc = pp.pc;
  for (int s = 0; s < 4; ++s) {
    const int n = side_counts[p][s];
    int* mine = m.side_vert.data() + m.side_start[pc + static_cast<std::size_t>(s)];
    if (m.degenerate[pc + static_cast<std::size_t>(s)]) {
      const int v = m.corner_vertex[static_cast<std::size_t>(
          m.corner_id[pc + static_cast<std::size_t>(kSideStart[s])])];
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
      const int* src = m.side_vert.data() + m.side_start[static_cast<std::size_t>(link.patch) * 4 +
                                                         static_cast<std::size_t>(link.side)];
      for (int k = 1; k < n; ++k) mine[k - 1] = src[(link.reversed ? n - k : k) - 1];
    } else {
      for (int k = 1; k < n; ++k) {
        const SideParam sp = side_param(m.tables, s, k, n);
        mine[k - 1] = m.new_vertex(Row(pp.cp, *sp.bv, *sp.dv).point(*sp.bu));
      }
    }
  }
}

// The vertex of point k of side s of the patch (its corners at k = 0 and the side's count).
int side_vertex(const CountsMesher& m, const PatchPass& pp, int s, int k) {
  const int n = m.out.side_segments[pp.p][s];
  if (k == 0 || k == n) {
    return m.corner_vertex[static_cast<std::size_t>(
        m.corner_id[pp.pc + static_cast<std::size_t>(k == 0 ? kSideStart[s] : kSideEnd[s])])];
  }
  return m.side_vert[m.side_start[pp.pc + static_cast<std::size_t>(s)] +
                     static_cast<std::size_t>(k) - 1];
}

// The grid box's points that are made, their vertices (idx) and their normals.
void make_grid(CountsMesher& m, const PatchPass& pp) {
  const ControlNet& cp = pp.cp;
  const int nu = pp.nu, nv = pp.nv;
  const int a0 = pp.box.a0, a1 = pp.box.a1, b0 = pp.box.b0, b1 = pp.box.b1;
  const PoleLines* thin = pp.thin;
  std::vector<int>& idx = m.idx;
  std::vector<char>& keep = m.keep;
  const BernsteinTable& tu = table_for(m.tables, nu);
  const BernsteinTable& tv = table_for(m.tables, nv);
  idx.resize(static_cast<std::size_t>(pp.g * (b1 - b0 + 1)));
  keep.assign(idx.size(), thin == nullptr);
  if (thin != nullptr) {
    for (int line = thin->columns ? a0 : b0, end = thin->columns ? a1 : b1; line <= end; ++line) {
      for (int k = 0; k <= thin->segments[static_cast<std::size_t>(line)]; ++k) {
        const std::array<int, 2> q = pp.line_point(line, k);
        keep[pp.at(q[0], q[1])] = 1;
      }
    }
  }
  for (int b = b0; b <= b1; ++b) {
    for (int a = a0; a <= a1; ++a) {
      int v;
      if (!keep[pp.at(a, b)]) {
        v = -1;  // left out: never made
      } else if (a == 0 || a == nu || b == 0 || b == nv) {
        // On an unstitched side, whose count is the grid's: that side's point.
        const int s = b == 0 ? 0 : b == nv ? 2 : a == 0 ? 3 : 1;
        v = side_vertex(m, pp, s, (s == 0 || s == 2) ? a : b);
      } else {
        v = -1;  // interior, made below in the same row-major order
      }
      idx[pp.at(a, b)] = v;
    }
  }
  for (int b = b0; b <= b1; ++b) {
    const Row row(cp, tv.b[b], tv.d[b]);
    for (int a = a0; a <= a1; ++a) {
      if (!keep[pp.at(a, b)]) continue;
      int& v = idx[pp.at(a, b)];
      if (v < 0) v = m.new_vertex(row.point(tu.b[a]));
      m.point_normals.emplace_back(v, row.normal(cp, tu.b[a], tu.d[a], static_cast<double>(a) / nu,
                                                 static_cast<double>(b) / nv, pp.min_cross));
    }
  }
}

// The patch's other points: stitched sides' inner points, corners outside the grid.
void other_point_normals(CountsMesher& m, const PatchPass& pp) {
  const ControlNet& cp = pp.cp;
  const int nu = pp.nu, nv = pp.nv;
  const int a0 = pp.box.a0, a1 = pp.box.a1, b0 = pp.box.b0, b1 = pp.box.b1;
  const double min_cross = pp.min_cross;
  for (int s = 0; s < 4; ++s) {
    if (!pp.box.stitched[s]) continue;
    const int n = m.out.side_segments[pp.p][s];
    for (int k = 1; k < n; ++k) {
      const SideParam sp = side_param(m.tables, s, k, n);
      m.point_normals.emplace_back(
          side_vertex(m, pp, s, k),
          Row(cp, *sp.bv, *sp.dv).normal(cp, *sp.bu, *sp.du, sp.uv.x(), sp.uv.y(), min_cross));
    }
  }
  for (int c = 0; c < 4; ++c) {
    const int a = (c & 1) ? nu : 0, b = c >= 2 ? nv : 0;
    if (a >= a0 && a <= a1 && b >= b0 && b <= b1) continue;
    const BernsteinTable& t1 = table_for(m.tables, 1);
    const int eu = c & 1, ev = c >= 2 ? 1 : 0;
    m.point_normals.emplace_back(
        m.corner_vertex[static_cast<std::size_t>(m.corner_id[pp.pc + static_cast<std::size_t>(c)])],
        Row(cp, t1.b[ev], t1.d[ev]).normal(cp, t1.b[eu], t1.d[eu], eu, ev, min_cross));
  }
}

// The grid's triangles: cells, or the thinned lines' zipped and fanned pairs.
void grid_triangles(CountsMesher& m, const PatchPass& pp) {
  const int a0 = pp.box.a0, a1 = pp.box.a1, b0 = pp.box.b0, b1 = pp.box.b1;
  const PoleLines* thin = pp.thin;
  const int w = pp.w;
  const std::vector<int>& idx = m.idx;
  auto cell = [&](int a, int b) {
    const int v00 = idx[pp.at(a, b)], v10 = idx[pp.at(a + 1, b)];
    const int v01 = idx[pp.at(a, b + 1)], v11 = idx[pp.at(a + 1, b + 1)];
    m.emit(pp.p, v00, v10, v11, pp.grid_uv(a, b), pp.grid_uv(a + 1, b), pp.grid_uv(a + 1, b + 1));
    m.emit(pp.p, v00, v11, v01, pp.grid_uv(a, b), pp.grid_uv(a + 1, b + 1), pp.grid_uv(a, b + 1));
  };
  if (thin == nullptr) {
    for (int b = b0; b < b1; ++b) {
      for (int a = a0; a < a1; ++a) cell(a, b);
    }
    return;
  }
  // Line pairs that keep every point are grid cells; the others are zipped or fanned
  // (line_pair). (p0, q, p1)
  // is counter-clockwise in (u, v) for rows (line + 1 above line); columns mirror it.
  const int lo = thin->columns ? a0 : b0, hi = thin->columns ? a1 : b1;
  for (int line = lo; line < hi; ++line) {
    const int m0 = thin->segments[static_cast<std::size_t>(line)];
    const int m1 = thin->segments[static_cast<std::size_t>(line) + 1];
    if (m0 == w && m1 == w) {
      for (int k = 0; k < w; ++k) {
        if (thin->columns) {
          cell(line, b0 + k);
        } else {
          cell(a0 + k, line);
        }
      }
      continue;
    }
    const bool pole0 = line == lo && m.degenerate[pp.pc + (thin->columns ? 3 : 0)];
    const bool pole1 = line + 1 == hi && m.degenerate[pp.pc + (thin->columns ? 1 : 2)];
    line_pair(w, m0, m1, pole0, pole1, [&](int x, int y, bool first) {
      const std::array<int, 2> p0 = pp.line_point(line, x), p1 = pp.line_point(line + 1, y);
      const std::array<int, 2> q =
          first ? pp.line_point(line, x + 1) : pp.line_point(line + 1, y + 1);
      const std::array<int, 2>& second = thin->columns ? p1 : q;
      const std::array<int, 2>& third = thin->columns ? q : p1;
      m.emit(pp.p, idx[pp.at(p0[0], p0[1])], idx[pp.at(second[0], second[1])],
             idx[pp.at(third[0], third[1])], pp.grid_uv(p0[0], p0[1]),
             pp.grid_uv(second[0], second[1]), pp.grid_uv(third[0], third[1]));
    });
  }
}

// Strips: the side's polyline (m segments) zipped to the grid's outer row or column
// along it, always advancing the chain whose next point comes first in the side's
// parameter (ties: the side). Each triangle then spans at most one grid cell in both
// directions, which is what the counts were chosen for. Seen from the strip, the grid
// lies to the left of the walking direction on sides 0 and 1, to the right on 2 and 3.
void strip_triangles(CountsMesher& mesher, const PatchPass& pp) {
  const int nu = pp.nu, nv = pp.nv;
  const int a0 = pp.box.a0, a1 = pp.box.a1, b0 = pp.box.b0, b1 = pp.box.b1;
  const std::vector<int>& idx = mesher.idx;
  for (int s = 0; s < 4; ++s) {
    if (!pp.box.stitched[s]) continue;
    const int m = mesher.out.side_segments[pp.p][s];
    const bool along_u = s == 0 || s == 2;
    const int c0 = along_u ? a0 : b0, c1 = along_u ? a1 : b1;  // grid chain, t = c / n
    const int n = along_u ? nu : nv;
    const int fixed = s == 0 ? b0 : s == 2 ? b1 : s == 1 ? a1 : a0;
    auto grid_at = [&](int c) { return along_u ? std::array{c, fixed} : std::array{fixed, c}; };
    const bool flip = s >= 2;
    auto tri = [&](int x, int y, int z, const Vector2d& ux, const Vector2d& uy,
                   const Vector2d& uz) {
      if (flip) {
        mesher.emit(pp.p, x, z, y, ux, uz, uy);
      } else {
        mesher.emit(pp.p, x, y, z, ux, uy, uz);
      }
    };
    zip_chains(
        m, c1 - c0,
        // Next side point (i + 1) / m against next grid point (c + 1) / n, in integers.
        [&](int i, int j) {
          return static_cast<long>(i + 1) * n <= static_cast<long>(c0 + j + 1) * m;
        },
        [&](int i, int j, bool side_first) {
          const std::array<int, 2> gc = grid_at(c0 + j);
          const int vc = idx[pp.at(gc[0], gc[1])];
          const Vector2d ui = side_param(mesher.tables, s, i, m).uv;
          if (side_first) {
            tri(side_vertex(mesher, pp, s, i), side_vertex(mesher, pp, s, i + 1), vc, ui,
                side_param(mesher.tables, s, i + 1, m).uv, pp.grid_uv(gc[0], gc[1]));
          } else {
            const std::array<int, 2> gn = grid_at(c0 + j + 1);
            tri(side_vertex(mesher, pp, s, i), idx[pp.at(gn[0], gn[1])], vc, ui,
                pp.grid_uv(gn[0], gn[1]), pp.grid_uv(gc[0], gc[1]));
          }
        });
  }
}

// ---- Normals: normalise; fall back to the triangles' normals where undefined ----
void finish_normals(CountsMesher& m) {
  const std::vector<Vector3d>& verts = m.out.mesh.vertices;
  std::vector<Vector3d>& acc = m.acc;
  acc.resize(verts.size(), Vector3d::Zero());
  std::vector<char> undefined(verts.size(), 0);
  bool any_undefined = false;
  for (std::size_t v = 0; v < verts.size(); ++v) {
    if (acc[v].squaredNorm() == 0.0) undefined[v] = any_undefined = true;
  }
  if (any_undefined) {
    for (const auto& t : m.out.mesh.triangles) {
      const Vector3d f = (verts[t[1]] - verts[t[0]]).cross(verts[t[2]] - verts[t[0]]);
      for (int k = 0; k < 3; ++k) {
        if (undefined[static_cast<std::size_t>(t[k])]) acc[static_cast<std::size_t>(t[k])] += f;
      }
    }
  }
  m.out.normals.resize(verts.size());
  for (std::size_t v = 0; v < verts.size(); ++v) {
    const double len = acc[v].norm();
    m.out.normals[v] = len > 0.0 && std::isfinite(len) ? Vector3d(acc[v] / len) : Vector3d::UnitZ();
  }
}

// The welded tessellation with grid[p] = {n_u, n_v} interior segments on patch p and
// sides[p][s] segments on its side s (each >= 1; a side shared by two patches has the
// same count on both; a degenerate side has the grid's count; a side whose count is not
// the grid's leaves room for a strip: the grid must keep at least one column/row then,
// n_u >= 2 when both sides 1 and 3 are stitched, n_v >= 2 for sides 0 and 2). lines[p], when
// there (`lines` may be empty), thins patch p's lines next to a collapsed side; it keeps
// every point of the grid box's outer lines.
Tessellation tessellate_counts(const PatchSurface& surface, std::vector<std::array<int, 2>> grid,
                               std::vector<std::array<int, 4>> sides,
                               const std::vector<PoleLines>& lines, bool uvs = true) {
  const int np = static_cast<int>(surface.patches.size());
  if (np == 0) return Tessellation{};
  CountsMesher m(surface, lines, uvs);
  m.np = np;
  m.out.patch_grid = std::move(grid);
  m.out.side_segments = std::move(sides);
  for (const auto& c : m.out.patch_grid) m.estimate += static_cast<std::size_t>(c[0]) * c[1];
  m.out.mesh.vertices.reserve(m.estimate);

  weld_corners(m);
  lay_out_sides(m);
  // ---- Per patch: sides, grid, strips; triangles and normals ----
  for (int p = 0; p < np; ++p) {
    const PatchPass pp = patch_pass(m, p);
    m.point_normals.clear();
    make_sides(m, pp);
    make_grid(m, pp);
    other_point_normals(m, pp);
    m.acc.resize(m.out.mesh.vertices.size(), Vector3d::Zero());
    for (const auto& [v, nrm] : m.point_normals) m.acc[static_cast<std::size_t>(v)] += nrm;
    grid_triangles(m, pp);
    strip_triangles(m, pp);
  }
  finish_normals(m);
  return std::move(m.out);
}

int capped_count(double n) {
  if (!(n < kMaxSideSegments)) return kMaxSideSegments;  // beyond the cap, or NaN
  return std::max(1, static_cast<int>(n));
}

// Segments {n_u, n_v} under the proved control-net bound (head of this file, "Bound").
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

// Safety factor on the sampled midpoint deviation (head of this file, "Sampling").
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

// Whether the surface over the (u, v) triangle uv[0..2] lies within `limit` of the mesh
// triangle x[0..2]: distances at the barycentric points (i, j, k) / kPoleLattice other than
// the corners (these are the surface). Triangles with a repeated corner are not made.
constexpr int kPoleLattice = 6;
// Safety factor on that sampled distance (head of this file, "Poles"). Smaller than
// kSampleSafety, which extrapolates from edge midpoints to whole triangles: here the
// triangle itself is sampled, its edge midpoints and centroid among the points, and to
// second order (S - L quadratic in the barycentric coordinates, its coefficients at most
// 4x the worst midpoint deviation) the maximum between lattice points exceeds the sampled
// one by under 5 %. The rest covers higher orders; the tests sample denser.
constexpr double kPoleSafety = 1.25;
bool triangle_within(const ControlNet& cp, const std::array<Vector2d, 3>& uv,
                     const std::array<const Vector3d*, 3>& x, double limit) {
  if (*x[0] == *x[1] || *x[1] == *x[2] || *x[2] == *x[0]) return true;
  for (int i = 0; i <= kPoleLattice; ++i) {
    for (int j = 0; i + j <= kPoleLattice; ++j) {
      const int k = kPoleLattice - i - j;
      if (i == kPoleLattice || j == kPoleLattice || k == kPoleLattice) continue;
      const Vector2d q = (i * uv[0] + j * uv[1] + k * uv[2]) / kPoleLattice;
      const Vector3d s = patch_point(cp, q.x(), q.y());
      if (!((s - closest_point_on_triangle(s, *x[0], *x[1], *x[2])).norm() <= limit)) return false;
    }
  }
  return true;
}

// The state pole_lines' steps share: patch cp's grid of {nu, nv} segments, the lines lo..hi
// across (w grid steps each, from s0 along them) and m[i - lo], the segments line i keeps.
struct PoleFit {
  const ControlNet& cp;
  bool columns;
  bool pole_lo, pole_hi;  // a pole at the first line, at the last
  int lo, hi, s0, w;
  int nu, nv;
  double limit;
  std::vector<Vector3d> x;  // the grid points, row-major
  std::vector<int> m;

  Vector3d& grid_at(int a, int b) { return x[static_cast<std::size_t>(b * (nu + 1) + a)]; }
  const Vector3d& grid_at(int a, int b) const {
    return x[static_cast<std::size_t>(b * (nu + 1) + a)];
  }
  // Point j (grid step from the line's start) of line i: grid (a, b), position, (u, v).
  std::array<int, 2> ab(int i, int j) const {
    return columns ? std::array{i, s0 + j} : std::array{s0 + j, i};
  }
  Vector2d uv(const std::array<int, 2>& g) const {
    return Vector2d(static_cast<double>(g[0]) / nu, static_cast<double>(g[1]) / nv);
  }
  int& count(int i) { return m[static_cast<std::size_t>(i - lo)]; }
  int count(int i) const { return m[static_cast<std::size_t>(i - lo)]; }
};

// The grid points, a collapsed side's all at its (one) corner point as in the mesh.
void pole_grid_points(PoleFit& f, const char* degenerate, std::vector<BernsteinTable>& tables) {
  const int nu = f.nu, nv = f.nv;
  const BernsteinTable& tu = table_for(tables, nu);
  const BernsteinTable& tv = table_for(tables, nv);
  f.x.resize(static_cast<std::size_t>(nu + 1) * (nv + 1));
  for (int b = 0; b <= nv; ++b) {
    const Row row(f.cp, tv.b[b], tv.d[b]);
    for (int a = 0; a <= nu; ++a) f.grid_at(a, b) = row.point(tu.b[a]);
  }
  for (int s = 0; s < 4; ++s) {
    if (!degenerate[s]) continue;
    const Vector3d& pole = corner_point(f.cp, kSideStart[s]);
    for (int k = 0; k <= ((s & 1) ? nv : nu); ++k) {
      const int a = s == 3 ? 0 : s == 1 ? nu : k, b = s == 0 ? 0 : s == 2 ? nv : k;
      f.grid_at(a, b) = pole;
    }
  }
}

// Inner line i's own need: the fewest segments whose chords are within the limit of the
// line's curve (at a quarter, half and three quarters of each chord's parameter span).
int own_need(const PoleFit& f, int i) {
  const int w = f.w;
  auto chords_pass = [&](int c) {
    for (int k = 0; k < c; ++k) {
      const int j0 = kept_step(w, c, k), j1 = kept_step(w, c, k + 1);
      const Vector3d &p = f.grid_at(f.ab(i, j0)[0], f.ab(i, j0)[1]),
                     &q = f.grid_at(f.ab(i, j1)[0], f.ab(i, j1)[1]);
      for (double t : {0.25, 0.5, 0.75}) {
        const Vector2d at = (1 - t) * f.uv(f.ab(i, j0)) + t * f.uv(f.ab(i, j1));
        const Vector3d s = patch_point(f.cp, at.x(), at.y());
        const Vector3d d = q - p;
        const double along = std::clamp((s - p).dot(d) / d.squaredNorm(), 0.0, 1.0);
        if (!((s - p - along * d).norm() <= f.limit)) return false;
      }
    }
    return true;
  };
  int c = 1;
  while (c < w && !chords_pass(c)) ++c;
  return c;
}

// Counts never fall towards a pole: the running maximum outwards from each pole (the
// smaller of the two between two poles). Only raises counts.
void make_monotone(PoleFit& f) {
  const int lo = f.lo, hi = f.hi, w = f.w;
  std::vector<int> from_lo(f.m.size(), w), from_hi(f.m.size(), w);
  for (int i = lo + 1, r = 1; f.pole_lo && i < hi; ++i)
    from_lo[static_cast<std::size_t>(i - lo)] = r = std::max(r, f.count(i));
  for (int i = hi - 1, r = 1; f.pole_hi && i > lo; --i)
    from_hi[static_cast<std::size_t>(i - lo)] = r = std::max(r, f.count(i));
  for (int i = lo + 1; i < hi; ++i) {
    f.count(i) = std::min(from_lo[static_cast<std::size_t>(i - lo)],
                          from_hi[static_cast<std::size_t>(i - lo)]);
  }
}

// Whether a triangle with its base (two corners) on line i, and one on line i + 1, fails,
// with the lines' counts m0, m1 (zipped or fanned as in the mesh, line_pair).
std::array<bool, 2> pair_fails(const PoleFit& f, int i, int m0, int m1) {
  const int w = f.w;
  std::array<bool, 2> fails = {false, false};
  line_pair(w, m0, m1, i == f.lo && f.pole_lo, i + 1 == f.hi && f.pole_hi,
            [&](int xk, int yk, bool first) {
              const std::array<int, 2> g0 = f.ab(i, kept_step(w, m0, xk)),
                                       g1 = f.ab(i + 1, kept_step(w, m1, yk));
              const std::array<int, 2> gq =
                  first ? f.ab(i, kept_step(w, m0, xk + 1)) : f.ab(i + 1, kept_step(w, m1, yk + 1));
              if (!triangle_within(f.cp, {f.uv(g0), f.uv(gq), f.uv(g1)},
                                   {&f.grid_at(g0[0], g0[1]), &f.grid_at(gq[0], gq[1]),
                                    &f.grid_at(g1[0], g1[1])},
                                   f.limit)) {
                fails[first ? 0 : 1] = true;
              }
            });
  return fails;
}

// Then every zipped pair of lines is checked, and where a triangle fails, the line holding
// its base (two corners) gains a quarter of its segments, at least one (the other line
// when the base line keeps all its points already: lines far from a pole mostly end up
// whole, and one at a time would recheck them w times); pairs that keep all points are
// grid cells, passed by the counts. Counts only rise, so this ends, at the latest with the
// plain grid.
void raise_failing(PoleFit& f) {
  const int lo = f.lo, hi = f.hi, w = f.w;
  std::vector<char> dirty(f.m.size(), 1);
  for (bool raised = true; raised;) {
    raised = false;
    const std::vector<int> before = f.m;
    for (int i = lo; i < hi; ++i) {
      const int m0 = f.count(i), m1 = f.count(i + 1);
      if ((m0 == w && m1 == w) ||
          !(dirty[static_cast<std::size_t>(i - lo)] || dirty[static_cast<std::size_t>(i + 1 - lo)]))
        continue;
      const std::array<bool, 2> fails = pair_fails(f, i, m0, m1);
      if (!fails[0] && !fails[1]) continue;
      bool raise0 = fails[0] && m0 < w, raise1 = fails[1] && m1 < w;
      if (!raise0 && !raise1) (m0 < w ? raise0 : raise1) = true;
      auto grow = [&](int c) { return std::min(w, c + std::max(1, c / 4)); };
      if (raise0) f.count(i) = grow(m0);
      if (raise1) f.count(i + 1) = grow(m1);
      raised = true;
    }
    if (!raised) break;
    make_monotone(f);
    for (std::size_t k = 0; k < f.m.size(); ++k) dirty[k] = f.m[k] != before[k];
  }
}

// Thinned lines next to the collapsed sides of patch `cp` (head of this file, "Poles"): the
// fewest points per line whose triangles stay within `limit` of the surface, never fewer
// farther from a pole. Empty when nothing can be left out.
PoleLines pole_lines(const ControlNet& cp, const std::array<int, 2>& n, const char* degenerate,
                     const GridBox& box, double limit, std::vector<BernsteinTable>& tables) {
  PoleLines out;
  out.columns = !degenerate[0] && !degenerate[2];
  // Across the lines: a pole at the first line, at the last, or both.
  const bool pole_lo = degenerate[out.columns ? 3 : 0], pole_hi = degenerate[out.columns ? 1 : 2];
  const int lo = out.columns ? box.a0 : box.b0, hi = out.columns ? box.a1 : box.b1;
  const int s0 = out.columns ? box.b0 : box.a0;
  const int w = (out.columns ? box.b1 : box.a1) - s0;
  if ((!pole_lo && !pole_hi) || w < 2 || hi - lo < 2) return {};

  const int nu = n[0], nv = n[1];
  PoleFit f{cp, out.columns, pole_lo, pole_hi, lo, hi, s0, w, nu, nv, limit, {}, {}};
  pole_grid_points(f, degenerate, tables);
  // m[i - lo]: segments kept on line i; the outer lines keep all (a pole, a side or a strip's
  // grid line).
  f.m.assign(static_cast<std::size_t>(hi - lo + 1), w);
  // Start: each inner line's own need.
  for (int i = lo + 1; i < hi; ++i) f.count(i) = own_need(f, i);
  make_monotone(f);
  raise_failing(f);
  const std::vector<int>& m = f.m;
  if (std::all_of(m.begin(), m.end(), [&](int c) { return c == w; })) return {};
  out.segments.assign(static_cast<std::size_t>((out.columns ? nu : nv) + 1), w);
  std::copy(m.begin(), m.end(), out.segments.begin() + lo);
  return out;
}

}  // namespace

std::array<Eigen::Vector2d, 3> triangle_uv(const Tessellation& tess, std::size_t t) {
  return tess.triangle_uvs[t];
}

Tessellation keep_patches(const Tessellation& tess, const std::vector<int>& patches) {
  std::vector<char> keep(tess.patch_grid.size(), 0);
  for (int p : patches) {
    if (p >= 0 && static_cast<std::size_t>(p) < keep.size()) keep[static_cast<std::size_t>(p)] = 1;
  }
  Tessellation out;
  out.patch_grid = tess.patch_grid;
  out.side_segments = tess.side_segments;
  std::vector<int> new_index(tess.mesh.vertices.size(), -1);
  for (std::size_t t = 0; t < tess.mesh.triangles.size(); ++t) {
    if (!keep[static_cast<std::size_t>(tess.triangle_patch[t])]) continue;
    for (int v : tess.mesh.triangles[t]) new_index[static_cast<std::size_t>(v)] = 0;
  }
  for (std::size_t v = 0; v < new_index.size(); ++v) {
    if (new_index[v] < 0) continue;
    new_index[v] = static_cast<int>(out.mesh.vertices.size());
    out.mesh.vertices.push_back(tess.mesh.vertices[v]);
    out.normals.push_back(tess.normals[v]);
  }
  for (std::size_t t = 0; t < tess.mesh.triangles.size(); ++t) {
    if (!keep[static_cast<std::size_t>(tess.triangle_patch[t])]) continue;
    std::array<int, 3> tri = tess.mesh.triangles[t];
    for (int& v : tri) v = new_index[static_cast<std::size_t>(v)];
    out.mesh.triangles.push_back(tri);
    out.triangle_patch.push_back(tess.triangle_patch[t]);
    if (!tess.triangle_uvs.empty()) out.triangle_uvs.push_back(tess.triangle_uvs[t]);
  }
  return out;
}

Tessellation tessellate_uniform(const PatchSurface& surface, int n) {
  n = std::max(n, 1);
  return tessellate_counts(surface, std::vector<std::array<int, 2>>(surface.patches.size(), {n, n}),
                           std::vector<std::array<int, 4>>(surface.patches.size(), {n, n, n, n}),
                           {});
}

std::size_t estimate_adaptive_triangles(const PatchSurface& surface, double chordal_tolerance_mm) {
  const std::size_t np = surface.patches.size();
  if (np == 0) return 0;
  const std::size_t stride = (np + kBudgetSamplePatches - 1) / kBudgetSamplePatches;
  std::vector<BernsteinTable> tables(2 * static_cast<std::size_t>(kMaxSideSegments) + 1);
  std::vector<Vector3d> scratch;
  double cells = 0;
  std::size_t sampled = 0;
  for (std::size_t p = 0; p < np; p += stride, ++sampled) {
    const ControlNet& cp = surface.patches[p].cp;
    const std::array<int, 2> n = sampled_segments(
        cp, chordal_tolerance_mm, bound_segments(cp, chordal_tolerance_mm), tables, scratch);
    cells += static_cast<double>(n[0]) * n[1];
  }
  return static_cast<std::size_t>(2.0 * cells * static_cast<double>(np) /
                                  static_cast<double>(sampled));
}

Status check_triangle_budget(const PatchSurface& surface, double chordal_tolerance_mm,
                             std::size_t max_triangles) {
  const std::size_t estimate = estimate_adaptive_triangles(surface, chordal_tolerance_mm);
  if (estimate <= max_triangles) return ok_status();
  // The counts per direction go as 1 / sqrt(tol), the triangles as 1 / tol; a tenth more
  // for the estimate's error, rounded up to two significant digits.
  const double fits = chordal_tolerance_mm * static_cast<double>(estimate) /
                      static_cast<double>(max_triangles) * 1.1;
  const double unit = std::pow(10.0, std::floor(std::log10(fits)) - 1);
  char text[256];
  std::snprintf(text, sizeof text,
                "chordal tolerance %g mm: the tessellation would have about %.3g M triangles, "
                "more than the %.3g M allowed; a tolerance of %g mm or more fits",
                chordal_tolerance_mm, static_cast<double>(estimate) * 1e-6,
                static_cast<double>(max_triangles) * 1e-6, std::ceil(fits / unit) * unit);
  return usage_error(text);
}

Tessellation tessellate_adaptive(const PatchSurface& surface, double chordal_tolerance_mm,
                                 bool uvs) {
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
  // Thinned lines next to collapsed sides, on the settled counts.
  std::vector<PoleLines> lines(static_cast<std::size_t>(np));
  for (int p = 0; p < np; ++p) {
    const char* deg = &degenerate[static_cast<std::size_t>(p) * 4];
    if (!deg[0] && !deg[1] && !deg[2] && !deg[3]) continue;
    lines[p] = pole_lines(surface.patches[p].cp, grid[p], deg, grid_box(grid[p], sides[p], deg),
                          chordal_tolerance_mm / kPoleSafety, tables);
  }
  return tessellate_counts(surface, std::move(grid), std::move(sides), lines, uvs);
}

}  // namespace bodyskin
