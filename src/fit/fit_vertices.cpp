#include "fit/fit_vertices.h"

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

// How fit_vertices works (the contract is in fit_vertices.h).
//
// The grid puts each vertex on its segment's cylinder field: sector medians, interpolated
// and mean-filtered per field. That leaves the scanner's noise as lumps a patch wide, and
// at the joins, where two fields meet, a step (the lip at armpit height, the band at the
// crotch). Here every vertex v gets, from the body points near it, the height delta_v of
// the surface above it along its normal n_v: a weighted least-squares quadric
// s = a + b x + c y + d x^2 + e x y + f y^2 over the points within `reach` of v across the
// normal and `window` along it (its constant term a: the quadric takes the curvature, so a
// curved section is not flattened as a plane fit would be), points more than three robust
// deviations off dropped and the fit repeated. Its weight w_v in [0, 1] grows with the
// points' weight (none: 0). Then the displacements D of all vertices at once solve
//
//     min  sum_v w_v |D_v - delta_v n_v|^2  +  fairness * sum_v |(L D)_v|^2
//
// with L the mesh's uniform Laplacian: (W + fairness L^T L) D = W delta n, a sparse
// symmetric positive definite system (Eigen's SimplicialLDLT). The fairness acts on the
// displacement, not the positions, so it does not shrink the body; where there are no
// points (an occlusion, a bridged gap) the displacement is the smooth continuation of its
// neighbours'. `passes` repeats it with the normals of the moved mesh.

// The defaults, measured on the neutral body, seed 1 (tools/evaluate_bodies --fit-reach R
// --fit-fairness W; torso distance mean / p95 mm, normal p50 deg, area %):
//   no fit 0.77 / 2.06 / 3.4 / -1.0;   R 25 W 3: 0.69 / 1.91 / 3.2 / -1.6;
//   R 35 W 3: 0.61 / 1.55 / 2.8 / -1.7;   R 45 W 3: 0.61 / 1.49 / 2.5 / -1.8;
//   R 60 W 3: 0.65 / 1.69 / 2.4 / -2.1;   R 45 W 1: 0.58 / 1.44 / 2.1 / -1.9.
// Fairness 0.1 or 0.3 gave lumpier surfaces (torso 0.94-1.17 mm, all four bodies, with a reach
// of one median edge), 10 blurred them (0.77-0.91).
// The area falls as the scanner's noise is averaged out: a lumpy surface has more area.
// A vertex's reach capped at k times its mean edge length was tried for the raised arms (and
// removed): at k = 1.8 it kept the scanner's raised-arm scans within 1.5 % of area (-1.27 %
// where a fixed 45 mm gave -1.60 %) but pushed the T-pose mesh inputs of tools/evaluate_corpus
// to +2.3 % (47 of 60 within 1.5 %; 2.5: 52; a fixed reach: 57; no fit: 56). reconstruct.cpp
// does not fit bodies with their arms held out instead.

namespace bodyskin {

namespace {

using Vec3 = Eigen::Vector3d;

// Points whose quadric weight sums to this or more give a vertex the full weight 1.
constexpr double kFullWeight = 12.0;
// Fewer points than this (within reach and window) leave a vertex unfitted.
constexpr int kMinPoints = 10;
// The points' weighted centroid, across the normal, at most this share of the reach from the
// vertex.
constexpr double kMaxCentroidShift = 0.35;
// At most this many points are used: every k-th of a denser cloud (a mesh input's ~250k
// surface samples, a dense scan's millions). A vertex then still has ~100-1,000 points in
// reach, where the estimate no longer improves, and the stage's cost stays that of a
// body scanner's ~20-100k points.
constexpr std::size_t kMaxPoints = 100'000;
// Residuals beyond this many robust deviations (1.4826 MAD) are dropped before the refit.
constexpr double kOutlierDeviations = 3.0;

// The points in cubes of side `cell`, found by cell.
class PointCells {
 public:
  PointCells(const std::vector<Vec3>& points, double cell) : points_(points), cell_(cell) {
    std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      keyed[i] = {key(coord(points[i])), static_cast<std::uint32_t>(i)};
    }
    std::sort(keyed.begin(), keyed.end());
    order_.resize(keyed.size());
    for (std::size_t i = 0; i < keyed.size(); ++i) {
      order_[i] = keyed[i].second;
      if (i == 0 || keyed[i].first != keyed[i - 1].first) ranges_[keyed[i].first].first = i;
      ranges_[keyed[i].first].second = i + 1;
    }
  }
  // Calls f(point) for every point in the cells that the cube of half-side r around c meets.
  template <class F>
  void around(const Vec3& c, double r, F&& f) const {
    const Eigen::Vector3i lo = coord(c - Vec3::Constant(r)), hi = coord(c + Vec3::Constant(r));
    for (int x = lo.x(); x <= hi.x(); ++x) {
      for (int y = lo.y(); y <= hi.y(); ++y) {
        for (int z = lo.z(); z <= hi.z(); ++z) {
          const auto it = ranges_.find(key({x, y, z}));
          if (it == ranges_.end()) continue;
          for (std::size_t k = it->second.first; k < it->second.second; ++k) f(points_[order_[k]]);
        }
      }
    }
  }

 private:
  Eigen::Vector3i coord(const Vec3& p) const {
    return (p / cell_).array().floor().cast<int>().matrix();
  }
  static std::uint64_t key(const Eigen::Vector3i& c) {
    const auto u = [](int v) { return static_cast<std::uint64_t>(v + (1 << 20)) & 0x1fffff; };
    return u(c.x()) | (u(c.y()) << 21) | (u(c.z()) << 42);
  }
  const std::vector<Vec3>& points_;
  double cell_;
  std::vector<std::uint32_t> order_;
  std::unordered_map<std::uint64_t, std::pair<std::size_t, std::size_t>> ranges_;
};

// Area-weighted vertex normals of the quads (a pole quad {p, p, a, b} is its triangle).
std::vector<Vec3> vertex_normals(const QuadMesh& m) {
  std::vector<Vec3> n(m.vertices.size(), Vec3::Zero());
  for (const auto& q : m.quads) {
    const Vec3 f = (m.vertices[q[2]] - m.vertices[q[0]]).cross(m.vertices[q[3]] - m.vertices[q[1]]);
    for (int k = 0; k < 4; ++k) {
      if (k > 0 && q[k] == q[k - 1]) continue;
      n[q[k]] += f;
    }
  }
  for (Vec3& v : n) {
    const double len = v.norm();
    v = len > 0 ? Vec3(v / len) : Vec3::UnitZ();
  }
  return n;
}

struct Local {
  Vec3 d;  // offset of the point from the vertex
  double w = 0;
};

// The height of the surface above the vertex along n (the quadric's constant term) and the
// points' total weight; nullopt-like weight 0 when too few points.
std::pair<double, double> surface_height(const std::vector<Local>& pts, const Vec3& n, double reach,
                                         double window) {
  // A frame across n.
  const Vec3 t1 = (std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(n).normalized();
  const Vec3 t2 = n.cross(t1);
  std::vector<char> use(pts.size(), 1);
  double a = 0, weight = 0;
  for (int round = 0; round < 2; ++round) {
    Eigen::Matrix<double, 6, 6> ata = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> atb = Eigen::Matrix<double, 6, 1>::Zero();
    int count = 0;
    weight = 0;
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (!use[i]) continue;
      const double x = pts[i].d.dot(t1) / reach, y = pts[i].d.dot(t2) / reach;
      Eigen::Matrix<double, 6, 1> row;
      row << 1, x, y, x * x, x * y, y * y;
      ata += pts[i].w * row * row.transpose();
      atb += pts[i].w * row * pts[i].d.dot(n);
      weight += pts[i].w;
      centroid += pts[i].w * Eigen::Vector2d(x, y);
      ++count;
    }
    // The points must lie around the vertex, not to one side of it: the constant term is
    // then an interpolation, not an extrapolation.
    if (count < kMinPoints || (centroid / weight).norm() > kMaxCentroidShift) return {0, 0};
    const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> solve(ata);
    if (solve.info() != Eigen::Success) return {0, 0};
    const Eigen::Matrix<double, 6, 1> c = solve.solve(atb);
    if (!c.allFinite() || std::abs(c[0]) > window) return {0, 0};
    a = c[0];
    if (round == 1) break;
    std::vector<double> res(pts.size());
    std::vector<double> abs_res;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const double x = pts[i].d.dot(t1) / reach, y = pts[i].d.dot(t2) / reach;
      res[i] = pts[i].d.dot(n) -
               (c[0] + c[1] * x + c[2] * y + c[3] * x * x + c[4] * x * y + c[5] * y * y);
      abs_res.push_back(std::abs(res[i]));
    }
    std::nth_element(abs_res.begin(), abs_res.begin() + abs_res.size() / 2, abs_res.end());
    const double limit = kOutlierDeviations * 1.4826 * abs_res[abs_res.size() / 2];
    if (!(limit > 0)) break;
    for (std::size_t i = 0; i < pts.size(); ++i) use[i] = std::abs(res[i]) <= limit;
  }
  return {a, weight};
}

}  // namespace

FitStats fit_vertices(QuadMesh& mesh, const std::vector<Vec3>& points, const FitOptions& o) {
  FitStats stats;
  const int n = static_cast<int>(mesh.vertices.size());
  stats.vertices = n;
  if (!o.enabled || n == 0 || points.empty()) return stats;
  const std::vector<std::vector<int>> nb = vertex_neighbours(mesh);
  double reach = o.reach_mm;
  if (!(reach > 0)) {
    std::vector<double> len;
    for (int v = 0; v < n; ++v) {
      for (int u : nb[v]) {
        if (u > v) len.push_back((mesh.vertices[u] - mesh.vertices[v]).norm());
      }
    }
    if (len.empty()) return stats;
    std::nth_element(len.begin(), len.begin() + len.size() / 2, len.end());
    reach = len[len.size() / 2];
  }
  std::vector<Vec3> thinned;
  const std::size_t stride = (points.size() + kMaxPoints - 1) / kMaxPoints;
  if (stride > 1) {
    thinned.reserve(points.size() / stride + 1);
    for (std::size_t i = 0; i < points.size(); i += stride) thinned.push_back(points[i]);
  }
  const PointCells cells(stride > 1 ? thinned : points, reach);
  const double sigma = 0.5 * reach;

  // L: rows v, L_vv = 1, L_vu = -1 / deg(v).
  std::vector<Eigen::Triplet<double>> lt;
  for (int v = 0; v < n; ++v) {
    if (nb[v].empty()) continue;
    lt.emplace_back(v, v, 1.0);
    for (int u : nb[v]) lt.emplace_back(v, u, -1.0 / static_cast<double>(nb[v].size()));
  }
  Eigen::SparseMatrix<double> L(n, n);
  L.setFromTriplets(lt.begin(), lt.end());
  const Eigen::SparseMatrix<double> LtL = Eigen::SparseMatrix<double>(L.transpose() * L);

  const std::vector<Vec3> start = mesh.vertices;
  for (int pass = 0; pass < o.passes; ++pass) {
    const std::vector<Vec3> normals = vertex_normals(mesh);
    Eigen::VectorXd w = Eigen::VectorXd::Zero(n);
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n, 3);
    int fitted = 0;
    std::vector<Local> local;
    for (int v = 0; v < n; ++v) {
      const Vec3& p0 = mesh.vertices[v];
      const Vec3& nv = normals[v];
      const double r = reach;
      local.clear();
      cells.around(p0, std::hypot(r, o.window_mm), [&](const Vec3& p) {
        const Vec3 d = p - p0;
        const double s = d.dot(nv);
        if (std::abs(s) > o.window_mm) return;
        const double across2 = (d - s * nv).squaredNorm();
        if (across2 > r * r) return;
        local.push_back({d, std::exp(-across2 / (2 * sigma * sigma))});
      });
      const auto [height, weight] = surface_height(local, nv, r, o.window_mm);
      if (weight <= 0) continue;
      w[v] = std::min(1.0, weight / kFullWeight);
      rhs.row(v) = w[v] * height * nv.transpose();
      ++fitted;
    }
    stats.fitted = fitted;
    if (fitted == 0) break;
    Eigen::SparseMatrix<double> A = o.fairness * LtL;
    // Vertices in no quad (the join replaces a few by their seam partners) stay put.
    for (int v = 0; v < n; ++v) A.coeffRef(v, v) += nb[v].empty() ? 1.0 : w[v];
    const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(A);
    if (solver.info() != Eigen::Success) break;
    const Eigen::MatrixXd D = solver.solve(rhs);
    if (!D.allFinite()) break;
    for (int v = 0; v < n; ++v) mesh.vertices[v] += D.row(v).transpose();
  }
  double sum = 0;
  for (int v = 0; v < n; ++v) {
    const double d = (mesh.vertices[v] - start[v]).norm();
    sum += d;
    stats.max_move_mm = std::max(stats.max_move_mm, d);
  }
  stats.mean_move_mm = sum / n;
  return stats;
}

}  // namespace bodyskin
