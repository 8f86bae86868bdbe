#include "patch/hermite_patches.h"

#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <string>

// How build_patches makes the surface (the contract is in hermite_patches.h).
//
// Each patch is the bicubic Hermite patch (Piegl & Tiller, NURBS Book, section 9.3;
// written as 4 x 4 Bezier control points) of its four corners' positions, tangents
// and twists. Every vertex owns its tangent along each of its edges and its twist in
// each of its faces, and the patches meeting there use the same values, so:
//  - adjacent patches share their boundary curves exactly (watertight);
//  - at a regular vertex (4 edges) the tangents of opposite edges are opposite
//    (Catmull-Rom differences, paper "4 x 4 neighbourhood"), which makes the
//    surface C1 across every edge between two such vertices;
//  - a pole (top of the head, arm tips, soles) is the collapsed row of the pole's
//    patches; its radial tangents R(theta) = A cos(theta) + B sin(theta) lie in one
//    tangent plane and its twists are R'(theta) * dtheta, so neighbouring triangular
//    patches are C1 across their shared radial curves and the tangent plane at the
//    pole is span(A, B) (paper appendix, extended to G1);
//  - at an extraordinary vertex V of n edges (the joins at the armpits and the
//    crotch) a single bicubic patch per quad cannot in general meet G1 (Peters; Fan
//    & Peters 2008). Here V's spokes are made straight lines in V's tangent plane:
//    the far ends s_k = V + 2 T_k with T_k = A cos(2 pi k / n) + B sin(2 pi k / n)
//    (the tangents at V, fitted to the data), the tangent at s_k along the spoke is
//    1.5 (s_k - V) and V's twists are zero. Then along spoke k the two patches'
//    cross-boundary derivatives satisfy D_left + D_right = c (1 - t)^2 E(t), with
//    c = 2 cos(2 pi / n) and E the spoke's derivative: exactly G1. The price is that
//    the first ring around V follows the tangent plane, not the data.
//  - a cusp edge (crotch, section 5.2) is shared but not smoothed across: each side
//    of it has its own one-sided tangents.

namespace bodyskin {

namespace {

using Vec3 = Eigen::Vector3d;

// One vertex's view of its neighbourhood: edge j leads to neighbour[j]; face slot j
// (between edges j and j+1, counter-clockwise seen from outside) is quad face[j],
// whose corner opposite the vertex is diagonal[j].
struct Ring {
  std::vector<int> neighbour, face, diagonal;
  int valence() const { return static_cast<int>(neighbour.size()); }
  int index_of(int v) const {
    for (int j = 0; j < valence(); ++j) {
      if (neighbour[j] == v) return j;
    }
    return -1;
  }
  int slot_of_face(int q) const {
    for (int j = 0; j < valence(); ++j) {
      if (face[j] == q) return j;
    }
    return -1;
  }
};

enum class Kind { kRegular, kCrease, kExtraordinary, kPole };

struct Pole {
  std::vector<int> ring;  // counter-clockwise seen from outside
  Vec3 a, b, normal;      // R(theta) = a cos(theta) + b sin(theta)
  double dtheta = 0;
  Vec3 radial(int i) const {
    const double t = dtheta * i;
    return a * std::cos(t) + b * std::sin(t);
  }
  Vec3 radial_derivative(int i) const {  // dR/dtheta
    const double t = dtheta * i;
    return -a * std::sin(t) + b * std::cos(t);
  }
};

std::pair<int, int> edge_key(int a, int b) { return a < b ? std::pair{a, b} : std::pair{b, a}; }

Error internal(const std::string& what) { return {ExitCode::kInternal, "patch: " + what}; }

// Tangent-plane fit of an extraordinary vertex or pole: w_k are the in-plane offsets
// of the spokes at parameters theta_k = k * 2 pi / n; returns A, B of
// A cos(theta) + B sin(theta) ~ scale * w_k (least squares, exact for an ellipse).
void fit_ellipse(const std::vector<Vec3>& w, double scale, Vec3* a, Vec3* b) {
  const int n = static_cast<int>(w.size());
  *a = Vec3::Zero();
  *b = Vec3::Zero();
  for (int k = 0; k < n; ++k) {
    const double t = 2.0 * std::numbers::pi * k / n;
    *a += w[k] * std::cos(t);
    *b += w[k] * std::sin(t);
  }
  *a *= 2.0 * scale / n;
  *b *= 2.0 * scale / n;
}

Vec3 project_to_plane(const Vec3& v, const Vec3& n) { return v - n * n.dot(v); }

// A quad seen from one of its corners: the next corner counter-clockwise (`out`), the
// previous one (`in`) and the opposite one (`diag`).
struct Corner {
  int out, in, diag, quad;
};

// The corner each side of a quad starts its walk at, and the one it ends at.
constexpr int kSideFrom[4] = {0, 1, 3, 0};
constexpr int kSideTo[4] = {1, 2, 2, 3};

// What the steps of build_patches share. Each step fills its part from what the steps
// before it left; the spoke ends move in `pos` (place_spokes), so every step after that
// one sees the moved positions.
struct PatchBuild {
  explicit PatchBuild(const QuadMesh& m)
      : mesh(m),
        nv(static_cast<int>(m.vertices.size())),
        nq(static_cast<int>(m.quads.size())),
        pos(m.vertices),
        kind(nv, Kind::kRegular),
        ring(nv),
        crease_edge(nv, -1),
        pole_of(nv, -1),
        tangent(nv),
        moved_by(nv, -1),
        twist(nv) {}

  bool is_cusp(int a, int b) const { return cusp.count(edge_key(a, b)) > 0; }

  const QuadMesh& mesh;
  int nv, nq;
  std::vector<Vec3> pos;
  std::vector<Kind> kind;
  std::vector<Ring> ring;
  std::vector<int> crease_edge;                 // the edge index j with cusp edges j and j+2
  std::map<int, std::map<int, int>> pole_next;  // pole -> (ring vertex -> next ring vertex)
  std::vector<Pole> poles;
  std::vector<int> pole_of;
  std::map<std::pair<int, int>, std::vector<std::pair<int, int>>> edge_sides;  // -> (quad, side)
  std::set<std::pair<int, int>> cusp;
  std::vector<std::vector<Vec3>> tangent;  // per vertex, per edge j
  std::vector<int> moved_by;               // the extraordinary vertex that moved a spoke end
  std::vector<std::vector<Vec3>> twist;    // per vertex, per face slot
  PatchResult out;
};

// Checks the indices, marks the poles (their quads are {P, P, a, b}) and collects every
// other corner's view of its quad.
Status read_quads(PatchBuild& b, std::vector<std::vector<Corner>>& corners) {
  const int nv = b.nv;
  for (int q = 0; q < b.nq; ++q) {
    const auto& c = b.mesh.quads[q];
    for (int k = 0; k < 4; ++k) {
      if (c[k] < 0 || c[k] >= nv) return internal("quad " + std::to_string(q) + " has a bad index");
    }
    const bool pole_quad = c[0] == c[1];
    if (pole_quad) {
      if (c[2] == c[0] || c[3] == c[0] || c[2] == c[3]) {
        return internal("pole quad " + std::to_string(q) + " is degenerate");
      }
      b.kind[c[0]] = Kind::kPole;
      b.pole_next[c[0]][c[2]] = c[3];
    } else {
      for (int k = 0; k < 4; ++k) {
        for (int l = k + 1; l < 4; ++l) {
          if (c[k] == c[l]) return internal("quad " + std::to_string(q) + " repeats a vertex");
        }
      }
    }
    for (int k = pole_quad ? 2 : 0; k < 4; ++k) {
      corners[c[k]].push_back({c[(k + 1) % 4], c[(k + 3) % 4], c[(k + 2) % 4], q});
    }
  }
  return ok_status();
}

// Orders each vertex's corners into its ring (a closed fan); valence other than 4 makes
// it extraordinary.
Status order_rings(PatchBuild& b, const std::vector<std::vector<Corner>>& corners) {
  for (int v = 0; v < b.nv; ++v) {
    if (b.kind[v] == Kind::kPole) {
      if (!corners[v].empty())
        return internal("pole " + std::to_string(v) + " is also a quad corner");
      continue;
    }
    const auto& cs = corners[v];
    if (cs.empty()) continue;  // unused vertex
    Ring& r = b.ring[v];
    std::vector<bool> used(cs.size(), false);
    std::size_t cur = 0;
    for (std::size_t step = 0; step < cs.size(); ++step) {
      used[cur] = true;
      r.neighbour.push_back(cs[cur].out);
      r.face.push_back(cs[cur].quad);
      r.diagonal.push_back(cs[cur].diag);
      const int want = cs[cur].in;
      std::size_t next = cs.size();
      for (std::size_t i = 0; i < cs.size(); ++i) {
        if (cs[i].out == want && (!used[i] || (i == 0 && step + 1 == cs.size()))) {
          next = i;
          break;
        }
      }
      if (step + 1 < cs.size()) {
        if (next == cs.size() || used[next]) {
          return internal("vertex " + std::to_string(v) +
                          " is not a closed fan (non-manifold mesh)");
        }
        cur = next;
      } else if (next != 0) {
        return internal("vertex " + std::to_string(v) + " is not a closed fan (non-manifold mesh)");
      }
    }
    if (r.valence() != 4) b.kind[v] = Kind::kExtraordinary;
  }
  return ok_status();
}

// Edges: every non-degenerate edge in exactly two quads; the cusp edges among them.
Status collect_edges(PatchBuild& b) {
  for (int q = 0; q < b.nq; ++q) {
    const auto& c = b.mesh.quads[q];
    for (int s = 0; s < 4; ++s) {
      const int x = c[kSideFrom[s]], y = c[kSideTo[s]];
      if (x == y) continue;
      b.edge_sides[edge_key(x, y)].push_back({q, s});
    }
  }
  for (const auto& [e, sides] : b.edge_sides) {
    if (sides.size() != 2) {
      return internal("edge " + std::to_string(e.first) + "-" + std::to_string(e.second) +
                      " is in " + std::to_string(sides.size()) + " quads, not 2");
    }
  }
  for (const auto& [x, y] : b.mesh.cusp_edges) {
    if (!b.edge_sides.count(edge_key(x, y))) return internal("a cusp edge is not a mesh edge");
    b.cusp.insert(edge_key(x, y));
  }
  return ok_status();
}

// Crease vertices: two opposite cusp edges at a regular vertex.
Status mark_creases(PatchBuild& b) {
  for (int v = 0; v < b.nv; ++v) {
    if (b.kind[v] == Kind::kPole || b.ring[v].valence() == 0) continue;
    const Ring& r = b.ring[v];
    std::vector<int> cj;
    for (int j = 0; j < r.valence(); ++j) {
      if (b.is_cusp(v, r.neighbour[j])) cj.push_back(j);
    }
    if (cj.empty()) continue;
    if (b.kind[v] == Kind::kExtraordinary) continue;  // handled with its spokes
    if (cj.size() != 2 || cj[1] - cj[0] != 2) {
      return internal("vertex " + std::to_string(v) + " has cusp edges that do not cross it");
    }
    b.kind[v] = Kind::kCrease;
    b.crease_edge[v] = cj[0];
  }
  return ok_status();
}

// Poles: order the ring, fit the tangent plane.
Status fit_poles(PatchBuild& b) {
  const std::vector<Vec3>& pos = b.pos;
  for (auto& [p, next] : b.pole_next) {
    Pole pole;
    int start = next.begin()->first, cur = start;
    do {
      pole.ring.push_back(cur);
      auto it = next.find(cur);
      if (it == next.end() || pole.ring.size() > next.size()) {
        return internal("pole " + std::to_string(p) + " does not close into one fan");
      }
      cur = it->second;
    } while (cur != start);
    if (pole.ring.size() != next.size() || pole.ring.size() < 3) {
      return internal("pole " + std::to_string(p) + " does not close into one fan");
    }
    const int n = static_cast<int>(pole.ring.size());
    Vec3 normal = Vec3::Zero();
    for (int i = 0; i < n; ++i) {
      normal += (pos[pole.ring[i]] - pos[p]).cross(pos[pole.ring[(i + 1) % n]] - pos[p]);
    }
    if (normal.norm() == 0) return internal("pole " + std::to_string(p) + " has no tangent plane");
    pole.normal = normal.normalized();
    std::vector<Vec3> w(n);
    for (int i = 0; i < n; ++i) w[i] = project_to_plane(pos[pole.ring[i]] - pos[p], pole.normal);
    // Catmull-Rom through the pole: the radial tangent is half the chord between
    // opposite ring points, i.e. about the in-plane offset of one ring point.
    fit_ellipse(w, 1.0, &pole.a, &pole.b);
    pole.dtheta = 2.0 * std::numbers::pi / n;
    b.pole_of[p] = static_cast<int>(b.poles.size());
    b.poles.push_back(std::move(pole));
  }
  return ok_status();
}

// Extraordinary vertices: straight spokes in the tangent plane (see header).
Status place_spokes(PatchBuild& b) {
  std::vector<Vec3>& pos = b.pos;
  for (int v = 0; v < b.nv; ++v) {
    if (b.kind[v] != Kind::kExtraordinary) continue;
    const Ring& r = b.ring[v];
    const int n = r.valence();
    Vec3 normal = Vec3::Zero();
    for (int k = 0; k < n; ++k) {
      normal += (pos[r.neighbour[k]] - pos[v]).cross(pos[r.neighbour[(k + 1) % n]] - pos[v]);
    }
    if (normal.norm() == 0)
      return internal("vertex " + std::to_string(v) + " has no tangent plane");
    normal.normalize();
    std::vector<Vec3> w(n);
    for (int k = 0; k < n; ++k) w[k] = project_to_plane(pos[r.neighbour[k]] - pos[v], normal);
    Vec3 axis_a, axis_b;
    fit_ellipse(w, 0.5, &axis_a, &axis_b);
    auto& tangent = b.tangent[v];
    tangent.resize(n);
    for (int k = 0; k < n; ++k) {
      const double t = 2.0 * std::numbers::pi * k / n;
      tangent[k] = axis_a * std::cos(t) + axis_b * std::sin(t);
      const int s = r.neighbour[k];
      if (b.is_cusp(v, s)) continue;
      if (b.kind[s] != Kind::kRegular) {
        return internal("vertex " + std::to_string(s) + " next to extraordinary vertex " +
                        std::to_string(v) + " is not regular (they must be three edges apart)");
      }
      if (b.moved_by[s] >= 0) {
        return internal("vertex " + std::to_string(s) + " is next to two extraordinary vertices");
      }
      b.moved_by[s] = v;
      const Vec3 target = pos[v] + 2.0 * tangent[k];
      PatchStats& stats = b.out.stats;
      stats.max_spoke_move_mm = std::max(stats.max_spoke_move_mm, (target - pos[s]).norm());
      ++stats.moved_spoke_ends;
      pos[s] = target;
    }
  }
  return ok_status();
}

// Tangents of regular and crease vertices (after the spoke ends have moved).
void regular_tangents(PatchBuild& b) {
  const std::vector<Vec3>& pos = b.pos;
  for (int v = 0; v < b.nv; ++v) {
    if (b.kind[v] != Kind::kRegular && b.kind[v] != Kind::kCrease) continue;
    const Ring& r = b.ring[v];
    if (r.valence() == 0) continue;
    auto& t = b.tangent[v];
    t.resize(4);
    for (int j = 0; j < 4; ++j) t[j] = 0.5 * (pos[r.neighbour[j]] - pos[r.neighbour[(j + 2) % 4]]);
    if (b.kind[v] == Kind::kCrease) {
      const int j = b.crease_edge[v];
      t[(j + 1) % 4] = pos[r.neighbour[(j + 1) % 4]] - pos[v];  // one-sided across the cusp
      t[(j + 3) % 4] = pos[r.neighbour[(j + 3) % 4]] - pos[v];
    }
    const int moved_by = b.moved_by[v];
    if (moved_by >= 0) {
      const int j = r.index_of(moved_by);
      t[j] = 1.5 * (pos[moved_by] - pos[v]);
      t[(j + 2) % 4] = -t[j];
    }
  }
}

// Twists per vertex and face slot, in the slot's canonical orientation
// (u toward neighbour[j], v toward neighbour[j+1]).
void twists(PatchBuild& b) {
  const std::vector<Vec3>& pos = b.pos;
  for (int v = 0; v < b.nv; ++v) {
    const Ring& r = b.ring[v];
    const int n = r.valence();
    if (n == 0 || b.kind[v] == Kind::kPole) continue;
    auto& twist = b.twist[v];
    twist.assign(n, Vec3::Zero());
    if (b.kind[v] == Kind::kExtraordinary) continue;  // zero twists (see header)
    const auto d = [&](int j) { return pos[r.diagonal[(j % 4 + 4) % 4]]; };
    if (b.kind[v] == Kind::kRegular) {
      for (int j = 0; j < 4; ++j) twist[j] = 0.25 * (d(j) - d(j + 3) - d(j + 1) + d(j + 2));
    } else {
      const int j = b.crease_edge[v];
      const Vec3& tj = b.tangent[v][j];
      const Vec3 x = 0.5 * (d(j) - d(j + 1)) - tj;      // along edge j+1
      const Vec3 y = 0.5 * (d(j + 3) - d(j + 2)) - tj;  // along edge j+3
      twist[j] = x;
      twist[(j + 1) % 4] = -x;
      twist[(j + 2) % 4] = -y;
      twist[(j + 3) % 4] = y;
    }
  }
}

// Patches: each corner's four control points from its vertex's position, tangents and
// twist.
Status assemble_patches(PatchBuild& b) {
  const QuadMesh& mesh = b.mesh;
  b.out.surface.patches.resize(b.nq);
  b.out.surface.adjacency.assign(b.nq, {});
  // Per corner k: +u and +v as (corner index of the neighbour, sign).
  static constexpr int kUTo[4] = {1, 0, 3, 2}, kUSign[4] = {1, -1, -1, 1};
  static constexpr int kVTo[4] = {3, 2, 1, 0}, kVSign[4] = {1, 1, -1, -1};
  static constexpr int kRow[4] = {0, 0, 3, 3}, kCol[4] = {0, 3, 3, 0};
  for (int q = 0; q < b.nq; ++q) {
    const auto& c = mesh.quads[q];
    Patch& patch = b.out.surface.patches[q];
    patch.segment = mesh.quad_segment[q];
    const bool pole_quad = c[0] == c[1];
    for (int k = 0; k < 4; ++k) {
      const int w = c[k];
      Vec3 su, sv, suv;
      if (pole_quad && k < 2) {
        const Pole& pole = b.poles[b.pole_of[w]];
        const int n = static_cast<int>(pole.ring.size());
        // Corner 0 looks at corner 3 = ring[i+1], corner 1 at corner 2 = ring[i].
        int i = -1;
        for (int m = 0; m < n; ++m) {
          if (pole.ring[m] == c[2]) i = m;
        }
        const int at = k == 0 ? (i + 1) % n : i;
        su = Vec3::Zero();
        sv = pole.radial(at);
        suv = -pole.dtheta * pole.radial_derivative(at);
      } else {
        const Ring& r = b.ring[w];
        const int ju = r.index_of(c[kUTo[k]]), jv = r.index_of(c[kVTo[k]]);
        const int slot = r.slot_of_face(q);
        if (ju < 0 || jv < 0 || slot < 0)
          return internal("quad " + std::to_string(q) + " corner lookup");
        su = kUSign[k] * b.tangent[w][ju];
        sv = kVSign[k] * b.tangent[w][jv];
        suv = static_cast<double>(kUSign[k] * kVSign[k]) * b.twist[w][slot];
      }
      const int i0 = kRow[k], j0 = kCol[k];
      const int di = kVSign[k], dj = kUSign[k];  // step into the patch from the corner
      const double fi = di, fj = dj;
      const Vec3& p = b.pos[w];
      patch.cp[i0][j0] = p;
      patch.cp[i0][j0 + dj] = p + fj * su / 3.0;
      patch.cp[i0 + di][j0] = p + fi * sv / 3.0;
      patch.cp[i0 + di][j0 + dj] = p + (fj * su + fi * sv) / 3.0 + (fi * fj) * suv / 9.0;
    }
  }
  return ok_status();
}

// Adjacency, cusp flags; shared boundary rows copied from one side to the other so
// they are identical to the bit.
void link_patches(PatchBuild& b) {
  const QuadMesh& mesh = b.mesh;
  PatchSurface& surface = b.out.surface;
  for (const auto& [e, sides] : b.edge_sides) {
    const auto [qa, sa] = sides[0];
    const auto [qb, sb] = sides[1];
    const bool reversed = mesh.quads[qa][kSideFrom[sa]] != mesh.quads[qb][kSideFrom[sb]];
    const bool c = b.cusp.count(e) > 0;
    surface.adjacency[qa][sa] = {qb, static_cast<std::int8_t>(sb), reversed, c};
    surface.adjacency[qb][sb] = {qa, static_cast<std::int8_t>(sa), reversed, c};
    const auto src = side_points(surface.patches[qa], sa);
    Patch& pb = surface.patches[qb];
    for (int k = 0; k < 4; ++k) {
      const Vec3& x = src[reversed ? 3 - k : k];
      switch (sb) {
        case 0:
          pb.cp[0][k] = x;
          break;
        case 1:
          pb.cp[k][3] = x;
          break;
        case 2:
          pb.cp[3][k] = x;
          break;
        default:
          pb.cp[k][0] = x;
          break;
      }
    }
  }
}

void count_vertices(PatchBuild& b) {
  PatchStats& stats = b.out.stats;
  for (int v = 0; v < b.nv; ++v) {
    switch (b.kind[v]) {
      case Kind::kRegular:
        stats.regular_vertices += b.ring[v].valence() > 0;
        break;
      case Kind::kCrease:
        ++stats.crease_vertices;
        break;
      case Kind::kExtraordinary:
        ++stats.extraordinary_vertices;
        break;
      case Kind::kPole:
        ++stats.poles;
        break;
    }
  }
}

}  // namespace

// The steps in order; each one's errors come before the next one's.
Result<PatchResult> build_patches(const QuadMesh& mesh) {
  const int nq = static_cast<int>(mesh.quads.size());
  if (nq == 0) return internal("the quad mesh is empty");
  if (static_cast<int>(mesh.quad_segment.size()) != nq) return internal("quad_segment size");

  PatchBuild b(mesh);
  std::vector<std::vector<Corner>> corners(b.nv);
  BODYSKIN_RETURN_IF_ERROR(read_quads(b, corners));
  BODYSKIN_RETURN_IF_ERROR(order_rings(b, corners));
  BODYSKIN_RETURN_IF_ERROR(collect_edges(b));
  BODYSKIN_RETURN_IF_ERROR(mark_creases(b));
  BODYSKIN_RETURN_IF_ERROR(fit_poles(b));
  BODYSKIN_RETURN_IF_ERROR(place_spokes(b));
  regular_tangents(b);
  twists(b);
  BODYSKIN_RETURN_IF_ERROR(assemble_patches(b));
  link_patches(b);
  count_vertices(b);
  b.out.vertices = std::move(b.pos);
  return std::move(b.out);
}

}  // namespace bodyskin
