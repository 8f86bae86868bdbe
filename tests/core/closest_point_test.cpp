// closest_points against every triangle tried: the grid and its pruning must find the same
// nearest triangle, for queries on, near, inside and far outside a mesh.
#include "core/closest_point.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace bodyskin {
namespace {

// A UV sphere of radius r about `at`, with `rings` x `sectors` quads split in two (an
// elongated, uneven mesh like a body's: long triangles near the poles).
TriMesh uv_sphere(const Eigen::Vector3d& at, double r, int rings, int sectors) {
  TriMesh m;
  for (int i = 0; i <= rings; ++i) {
    const double th = std::numbers::pi * i / rings;
    for (int j = 0; j < sectors; ++j) {
      const double ph = 2 * std::numbers::pi * j / sectors;
      m.vertices.push_back(at + r * Eigen::Vector3d(std::sin(th) * std::cos(ph),
                                                    std::sin(th) * std::sin(ph), 2 * std::cos(th)));
    }
  }
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < sectors; ++j) {
      const int a = i * sectors + j, b = i * sectors + (j + 1) % sectors;
      m.triangles.push_back({a, a + sectors, b});
      m.triangles.push_back({b, a + sectors, b + sectors});
    }
  return m;
}

ClosestPoint brute_force(const TriMesh& m, const Eigen::Vector3d& p) {
  ClosestPoint best{1e300, -1, p};
  for (int t = 0; t < static_cast<int>(m.triangles.size()); ++t) {
    const auto& v = m.triangles[t];
    const Eigen::Vector3d q =
        closest_point_on_triangle(p, m.vertices[v[0]], m.vertices[v[1]], m.vertices[v[2]]);
    if ((q - p).norm() < best.distance) best = {(q - p).norm(), t, q};
  }
  return best;
}

TEST(ClosestPoints, SameDistancesAsEveryTriangleTried) {
  const TriMesh m = uv_sphere({300, -200, 900}, 100, 24, 40);
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> radius(0, 3);
  std::vector<Eigen::Vector3d> q;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3d d = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
    // From the centre to three radii out, and a few far beyond the mesh's box.
    const double r = i % 100 == 0 ? 5000 : 100 * radius(rng);
    q.push_back(Eigen::Vector3d(300, -200, 900) + r * Eigen::Vector3d(d.x(), d.y(), 2 * d.z()));
  }
  const auto all = closest_points(m, q);
  const double bound = 15;
  const auto near = closest_points(m, q, bound);
  int within = 0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    const ClosestPoint b = brute_force(m, q[i]);
    ASSERT_GE(all[i].triangle, 0) << i;
    EXPECT_NEAR(all[i].distance, b.distance, 1e-9) << i;
    EXPECT_NEAR((all[i].point - q[i]).norm(), all[i].distance, 1e-9) << i;
    if (b.distance <= bound) {
      ++within;
      EXPECT_NEAR(near[i].distance, b.distance, 1e-9) << i;
    } else if (near[i].triangle >= 0) {
      EXPECT_GE(near[i].distance, b.distance - 1e-9) << i;
    }
  }
  EXPECT_GT(within, 200);  // the bound was met by enough queries to matter
}

TEST(ClosestPoints, OneTriangleAndAQueryFarAway) {
  TriMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.triangles = {{0, 1, 2}};
  const auto r = closest_points(m, {{1e4, 1e4, 5}, {0.2, 0.2, 3}});
  ASSERT_EQ(r[0].triangle, 0);
  EXPECT_NEAR(r[0].distance, (Eigen::Vector3d(1e4, 1e4, 5) - Eigen::Vector3d(0.5, 0.5, 0)).norm(),
              1e-6);
  EXPECT_NEAR(r[1].distance, 3, 1e-12);
  EXPECT_EQ(closest_points(m, {{1e4, 0, 0}}, 10)[0].triangle, -1);
}

}  // namespace
}  // namespace bodyskin
