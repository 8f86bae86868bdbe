#include "untangle/untangle.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "measure/measure.h"

namespace bodyskin {

namespace {

using Vec3 = Eigen::Vector3d;

// Taubin's factors (Taubin 1995, "A signal processing approach to fair surface design"):
// lambda > 0 smooths, mu < -lambda inflates back; the pass band ends at 1/lambda + 1/mu.
constexpr double kLambda = 0.5, kMu = -0.53;
// The patches checked after a round: those within this many patch rings of a moved vertex
// (a fold a smoothing leaves or makes is next to what moved).
constexpr int kCheckRings = 2;

// Per vertex: its neighbours by an edge (a pole quad's collapsed side is no edge), and the
// quads it is a corner of.
struct MeshLinks {
  std::vector<std::vector<int>> neighbours;
  std::vector<std::vector<int>> quads;
};

MeshLinks links(const QuadMesh& m) {
  MeshLinks l;
  l.neighbours = vertex_neighbours(m);
  l.quads.resize(m.vertices.size());
  for (std::size_t q = 0; q < m.quads.size(); ++q)
    for (const int v : m.quads[q]) l.quads[v].push_back(static_cast<int>(q));
  for (auto& v : l.quads) v.erase(std::unique(v.begin(), v.end()), v.end());  // ascending
  return l;
}

// `sel` (per vertex) grown by `rings` edge rings.
void grow(std::vector<char>& sel, const MeshLinks& l, int rings) {
  for (int r = 0; r < rings; ++r) {
    std::vector<char> grown = sel;
    for (std::size_t v = 0; v < sel.size(); ++v)
      if (sel[v])
        for (const int w : l.neighbours[v]) grown[w] = 1;
    sel.swap(grown);
  }
}

// The quads with a corner in `sel`.
std::vector<int> quads_of(const std::vector<char>& sel, const MeshLinks& l) {
  std::vector<int> out;
  for (std::size_t v = 0; v < sel.size(); ++v)
    if (sel[v]) out.insert(out.end(), l.quads[v].begin(), l.quads[v].end());
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

void taubin(QuadMesh& mesh, const std::vector<int>& moving, const MeshLinks& l, int passes,
            bool tangential) {
  std::vector<Vec3> next(moving.size());
  for (int pass = 0; pass < 2 * passes; ++pass) {
    const double f = pass % 2 == 0 ? kLambda : kMu;
    for (std::size_t i = 0; i < moving.size(); ++i) {
      const int v = moving[i];
      Vec3 mean = Vec3::Zero();
      for (const int w : l.neighbours[v]) mean += mesh.vertices[w];
      mean /= static_cast<double>(l.neighbours[v].size());
      Vec3 d = f * (mean - mesh.vertices[v]);
      if (tangential) {
        // The vertex's normal: the sum of its quads' corner normals (the edge to the next
        // corner x the edge to the previous one). A pole has none (its quads' corners next
        // to it are itself) and stays where it is in these rounds.
        Vec3 n = Vec3::Zero();
        for (const int q : l.quads[v]) {
          const auto& c = mesh.quads[q];
          for (int k = 0; k < 4; ++k) {
            if (c[k] != v) continue;
            const Vec3& p = mesh.vertices[v];
            n += (mesh.vertices[c[(k + 1) % 4]] - p).cross(mesh.vertices[c[(k + 3) % 4]] - p);
            break;
          }
        }
        if (n.norm() > 0) {
          n.normalize();
          d -= n * n.dot(d);
        } else {
          d.setZero();
        }
      }
      next[i] = mesh.vertices[v] + d;
    }
    for (std::size_t i = 0; i < moving.size(); ++i) mesh.vertices[moving[i]] = next[i];
  }
}

// The whole surface's crossings after the rounds, from `first` (those before them) and a
// check of what changed: the pairs of patches whose control nets are as they were are
// those of `first`; the pairs with a changed patch are found again among the patches whose
// control-net boxes meet a changed one's (a patch and its tessellation lie in the box of
// its control net), which is all of them, at a fraction of the whole check's time.
SurfaceCrossings recheck(const PatchSurface& surface, const std::vector<Patch>& before,
                         const SurfaceCrossings& first, int segments_per_side) {
  const std::size_t np = surface.patches.size();
  std::vector<char> changed(np, 0);
  std::vector<Eigen::AlignedBox3d> box(np);
  std::vector<int> moved;
  for (std::size_t p = 0; p < np; ++p) {
    for (const auto& row : surface.patches[p].cp)
      for (const Vec3& c : row) box[p].extend(c);
    if (surface.patches[p].cp != before[p].cp) changed[p] = 1, moved.push_back(static_cast<int>(p));
  }
  if (moved.empty()) return first;
  std::vector<int> candidates;
  for (std::size_t p = 0; p < np; ++p) {
    bool near = changed[p] != 0;
    for (std::size_t k = 0; k < moved.size() && !near; ++k) near = box[p].intersects(box[moved[k]]);
    if (near) candidates.push_back(static_cast<int>(p));
  }
  const SurfaceCrossings again = surface_crossings(surface, candidates, segments_per_side);
  SurfaceCrossings out;
  out.segments_per_side = segments_per_side;
  out.refused = first.refused;  // the topology is as it was
  for (const PatchPair& pp : first.pairs)
    if (!changed[pp.a] && !changed[pp.b]) out.pairs.push_back(pp);
  for (const PatchPair& pp : again.pairs)
    if (changed[pp.a] || changed[pp.b]) out.pairs.push_back(pp);
  summarize_pairs(out, surface);
  return out;
}

}  // namespace

Result<UntangleStats> untangle(QuadMesh& mesh, PatchResult& patches, SurfaceCrossings& crossings,
                               const UntangleOptions& o, int segments_per_side) {
  UntangleStats st;
  crossings = surface_crossings(patches.surface, segments_per_side);
  st.patches_before = static_cast<int>(crossings.patches.size());
  st.triangle_pairs_before = crossings.triangle_pairs;
  if (!o.enabled || crossings.patches.empty()) return st;
  const MeshLinks l = links(mesh);
  const std::vector<Vec3> original = mesh.vertices;
  const std::vector<Patch> initial = patches.surface.patches;
  std::vector<Vec3> best = mesh.vertices;  // the positions of the fewest crossings so far
  std::vector<int> crossing = crossings.patches;
  bool tangential = o.tangential_rounds > 0, current = true;
  int tangential_done = 0;
  std::size_t best_count = crossing.size();
  // The area budget (UntangleOptions::max_area_change), at 4 Gauss points a patch (the area
  // to 1e-5 here: the change is what counts).
  const auto area = [](const PatchSurface& s) { return measure_surface(s, {4, 1}).area_mm2; };
  const double area0 = area(patches.surface);
  for (int round = 0; round < o.max_rounds && !crossing.empty(); ++round) {
    std::vector<char> sel(mesh.vertices.size(), 0);
    for (const int p : crossing)
      for (const int v : mesh.quads[p]) sel[v] = 1;
    // The tangential rounds reach a ring further each; the free ones move the crossing
    // patches' corners alone (UntangleOptions::ring).
    grow(sel, l, tangential ? o.ring + round : 0);
    std::vector<int> moving;
    for (std::size_t v = 0; v < sel.size(); ++v)
      if (sel[v] && !l.neighbours[v].empty()) moving.push_back(static_cast<int>(v));
    taubin(mesh, moving, l, o.passes, tangential);
    auto rebuilt = build_patches(mesh);
    if (!rebuilt.ok()) {
      // The smoothed mesh is one the patch stage refuses (a tangent plane lost where
      // vertices met): the round is undone and the rounds end.
      mesh.vertices = best;
      current = false;
      break;
    }
    patches = std::move(*rebuilt);
    ++st.rounds;
    if (std::abs(area(patches.surface) / area0 - 1) > o.max_area_change) {
      // Over the budget: the round is undone and the rounds end.
      mesh.vertices = best;
      current = false;
      st.area_limited = true;
      break;
    }
    // The region checked holds every patch that crossed before the round.
    grow(sel, l, kCheckRings);
    const SurfaceCrossings local =
        surface_crossings(patches.surface, quads_of(sel, l), segments_per_side);
    if (local.patches.size() < best_count) {
      best = mesh.vertices;
      best_count = local.patches.size();
      current = true;
    } else {
      current = false;
    }
    crossing = local.patches;
    if (tangential && ++tangential_done >= o.tangential_rounds) tangential = false;
  }
  if (!current) {
    mesh.vertices = best;
    auto rebuilt = build_patches(mesh);
    BODYSKIN_TRY(rebuilt);
    patches = std::move(*rebuilt);
  }
  for (std::size_t v = 0; v < original.size(); ++v) {
    const double d = (mesh.vertices[v] - original[v]).norm();
    if (d == 0) continue;
    ++st.moved_vertices;
    st.max_move_mm = std::max(st.max_move_mm, d);
  }
  crossings = recheck(patches.surface, initial, crossings, segments_per_side);
  return st;
}

}  // namespace bodyskin
