#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "fit/fit_vertices.h"

namespace bodyskin {
namespace {

using Vec3 = Eigen::Vector3d;

// A latitude-longitude quad mesh of a sphere of radius r about the origin: `rows` rings
// between two poles (pole quads {p, p, a, b}), `cols` columns; each vertex's radius is
// r + bump(vertex).
QuadMesh sphere_mesh(double r, int rows, int cols, const std::function<double(const Vec3&)>& bump) {
  QuadMesh m;
  const auto at = [&](double theta, double phi) {
    const Vec3 d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
    return Vec3((r + bump(d)) * d);
  };
  m.vertices.push_back(at(0, 0));  // north pole, 0
  for (int i = 1; i <= rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      m.vertices.push_back(at(std::numbers::pi * i / (rows + 1), 2 * std::numbers::pi * j / cols));
    }
  }
  m.vertices.push_back(at(std::numbers::pi, 0));  // south pole
  const int south = static_cast<int>(m.vertices.size()) - 1;
  const auto v = [&](int i, int j) { return 1 + (i - 1) * cols + (j % cols); };
  for (int j = 0; j < cols; ++j) m.quads.push_back({0, 0, v(1, j), v(1, j + 1)});
  for (int i = 1; i < rows; ++i) {
    for (int j = 0; j < cols; ++j)
      m.quads.push_back({v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1)});
  }
  for (int j = 0; j < cols; ++j) m.quads.push_back({south, south, v(rows, j + 1), v(rows, j)});
  m.quad_segment.assign(m.quads.size(), Segment::kTorso);
  return m;
}

// Points on the sphere of radius r, about `n` of them evenly (a Fibonacci lattice), with
// Gaussian radial noise; those for which `skip` holds are left out.
std::vector<Vec3> sphere_points(double r, int n, double noise, unsigned seed,
                                const std::function<bool(const Vec3&)>& skip) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, noise);
  std::vector<Vec3> pts;
  const double golden = std::numbers::pi * (3 - std::sqrt(5.0));
  for (int k = 0; k < n; ++k) {
    const double z = 1 - 2 * (k + 0.5) / n, s = std::sqrt(1 - z * z);
    const Vec3 d(s * std::cos(golden * k), s * std::sin(golden * k), z);
    if (skip(d)) continue;
    pts.push_back((r + g(rng)) * d);
  }
  return pts;
}

double radius_rms_error(const QuadMesh& m, double r) {
  double sum = 0;
  for (const Vec3& p : m.vertices) sum += (p.norm() - r) * (p.norm() - r);
  return std::sqrt(sum / static_cast<double>(m.vertices.size()));
}

double mean_radius(const QuadMesh& m) {
  double sum = 0;
  for (const Vec3& p : m.vertices) sum += p.norm();
  return sum / static_cast<double>(m.vertices.size());
}

// Vertices with up to 2 mm of random radial error (1.16 mm rms) on a 150 mm sphere whose
// points say where the surface is, as sparse and noisy as the body scanner's (0.015 a mm^2,
// 1 mm): with the default fairness and a reach of one edge the error falls to 0.50 mm rms
// (fairness 0.1: 0.40, 3: 0.70, 10: 0.91; on the bodies fairness 1 keeps the shape best, see
// FitOptions), and the mean radius stays (no shrinking: the fairness acts on the
// displacements, and the quadric takes the curvature that a plane fit would flatten).
TEST(FitVertices, LumpyVerticesOnASphereComeOntoItsPoints) {
  const double r = 150;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-2, 2);
  QuadMesh m = sphere_mesh(r, 18, 36, [&](const Vec3&) { return u(rng); });
  const double before = radius_rms_error(m, r);
  const std::vector<Vec3> pts =
      sphere_points(r, static_cast<int>(0.015 * 4 * std::numbers::pi * r * r), 1.0, 2,
                    [](const Vec3&) { return false; });
  const FitStats s = fit_vertices(m, pts);
  const double after = radius_rms_error(m, r);
  std::cout << "[ fit      ] radius rms error " << before << " -> " << after << " mm, mean radius "
            << mean_radius(m) << " mm, " << s.fitted << " of " << s.vertices << " fitted\n";
  EXPECT_GT(before, 1.0);
  EXPECT_LT(after, 0.7 * before);
  EXPECT_NEAR(mean_radius(m), r, 0.1);
  EXPECT_EQ(s.fitted, s.vertices);
}

// A cap of the sphere with no points (an occlusion): its vertices have no data, and the
// fairness carries the displacement of the ring around them inwards smoothly. Here the
// whole mesh sits 3 mm outside the points; the cap's vertices follow the rest.
TEST(FitVertices, WhereThereAreNoPointsTheDisplacementContinuesSmoothly) {
  const double r = 150;
  QuadMesh m = sphere_mesh(r, 18, 36, [](const Vec3&) { return 3.0; });
  const auto in_cap = [](const Vec3& d) { return d.z() > 0.8; };
  const std::vector<Vec3> pts = sphere_points(r, 20000, 0.5, 3, in_cap);
  const FitStats s = fit_vertices(m, pts);
  EXPECT_LT(s.fitted, s.vertices);
  double worst_cap = 0, worst_rest = 0;
  for (const Vec3& p : m.vertices) {
    const double e = std::abs(p.norm() - r);
    (in_cap(p.normalized()) ? worst_cap : worst_rest) =
        std::max(in_cap(p.normalized()) ? worst_cap : worst_rest, e);
  }
  std::cout << "[ fit      ] 3 mm out, a cap without points: worst error " << worst_rest
            << " mm outside the cap, " << worst_cap << " mm in it\n";
  EXPECT_LT(worst_rest, 0.6);
  EXPECT_LT(worst_cap, 1.5);  // was 3: the cap came most of the way with its ring
}

// Points of another surface 10 mm outside (the other thigh, an arm beside the torso) are
// beyond the window and do not pull the vertices; a vertex used by no quad stays put.
TEST(FitVertices, ASurfaceBeyondTheWindowAndUnusedVerticesAreLeftAlone) {
  const double r = 150;
  QuadMesh m = sphere_mesh(r, 12, 24, [](const Vec3&) { return 0.0; });
  const Vec3 unused(1000, 0, 0);
  m.vertices.push_back(unused);
  std::vector<Vec3> pts = sphere_points(r, 12000, 0.0, 4, [](const Vec3&) { return false; });
  const std::vector<Vec3> outer =
      sphere_points(r + 10, 12000, 0.0, 5, [](const Vec3&) { return false; });
  pts.insert(pts.end(), outer.begin(), outer.end());
  fit_vertices(m, pts);
  EXPECT_EQ(m.vertices.back(), unused);
  m.vertices.pop_back();
  EXPECT_LT(radius_rms_error(m, r), 0.1);
}

TEST(FitVertices, DisabledOrWithoutPointsNothingMoves) {
  QuadMesh m = sphere_mesh(100, 8, 16, [](const Vec3& d) { return d.x(); });
  const std::vector<Vec3> before = m.vertices;
  FitOptions off;
  off.enabled = false;
  fit_vertices(m, sphere_points(100, 5000, 0, 6, [](const Vec3&) { return false; }), off);
  EXPECT_EQ(m.vertices, before);
  const FitStats s = fit_vertices(m, {});
  EXPECT_EQ(m.vertices, before);
  EXPECT_EQ(s.fitted, 0);
}

}  // namespace
}  // namespace bodyskin
