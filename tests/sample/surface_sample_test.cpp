// sample_surface and surface_edges on analytic shapes: the density follows area, not
// triangles; the points lie on their triangles and spread evenly over them; the same input
// gives the same points; the topology counts of closed, open, flipped and finned meshes.
#include "sample/surface_sample.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace bodyskin {
namespace {

using Tris = std::vector<std::array<int, 3>>;

struct Mesh {
  std::vector<Eigen::Vector3d> v;
  Tris t;
};

// The square [0, 100]^2 at z = 0: its left half two triangles, its right half a 20 x 40 grid
// of cells, two triangles each (triangles 800 times smaller).
Mesh uneven_square() {
  Mesh m;
  m.v = {{0, 0, 0}, {50, 0, 0}, {50, 100, 0}, {0, 100, 0}};
  m.t = {{0, 1, 2}, {0, 2, 3}};
  const int nx = 20, ny = 40, base = static_cast<int>(m.v.size());
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) m.v.emplace_back(50 + 50.0 * i / nx, 100.0 * j / ny, 0);
  const auto id = [&](int i, int j) { return base + j * (nx + 1) + i; };
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      m.t.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.t.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  return m;
}

// A UV sphere of radius r (rings x segments), outward: thin triangles near the poles,
// wide ones at the equator.
Mesh uv_sphere(double r, int rings, int segments) {
  Mesh m;
  m.v.emplace_back(0, 0, -r);
  for (int i = 1; i < rings; ++i) {
    const double phi = std::numbers::pi * i / rings - std::numbers::pi / 2;
    for (int j = 0; j < segments; ++j) {
      const double th = 2 * std::numbers::pi * j / segments;
      m.v.emplace_back(r * std::cos(phi) * std::cos(th), r * std::cos(phi) * std::sin(th),
                       r * std::sin(phi));
    }
  }
  m.v.emplace_back(0, 0, r);
  const int top = static_cast<int>(m.v.size()) - 1;
  const auto id = [&](int ring, int j) { return 1 + (ring - 1) * segments + (j % segments); };
  for (int j = 0; j < segments; ++j) m.t.push_back({0, id(1, j + 1), id(1, j)});
  for (int i = 1; i + 1 < rings; ++i) {
    for (int j = 0; j < segments; ++j) {
      m.t.push_back({id(i, j), id(i, j + 1), id(i + 1, j + 1)});
      m.t.push_back({id(i, j), id(i + 1, j + 1), id(i + 1, j)});
    }
  }
  for (int j = 0; j < segments; ++j) m.t.push_back({top, id(rings - 1, j), id(rings - 1, j + 1)});
  return m;
}

double mesh_area(const Mesh& m) {
  double a = 0;
  for (const auto& t : m.t) a += 0.5 * (m.v[t[1]] - m.v[t[0]]).cross(m.v[t[2]] - m.v[t[0]]).norm();
  return a;
}

TEST(SurfaceSample, DensityFollowsAreaNotTriangleCount) {
  const Mesh m = uneven_square();
  SurfaceSampleOptions o;
  o.spacing = 1.0;  // 10,000 points expected
  const SurfaceSample s = sample_surface(m.v, m.t, o);
  EXPECT_DOUBLE_EQ(s.area, 10000.0);
  EXPECT_EQ(s.spacing, 1.0);
  EXPECT_EQ(s.degenerate, 0u);
  // Each triangle's count is within one of its share: the total within the triangle count.
  EXPECT_NEAR(static_cast<double>(s.points.size()), 10000.0, static_cast<double>(m.t.size()));
  // Two triangles on the left, 1,600 on the right: the same number of points per mm2.
  std::size_t left = 0;
  for (const auto& p : s.points) left += p.x() < 50;
  EXPECT_NEAR(static_cast<double>(left), 5000.0, 2.0);
  // And evenly within them: 10 x 10 cells of 100 mm2 each hold 100 points, give or take
  // far less than independent uniform points would (Poisson: sigma 10).
  std::vector<int> cells(100, 0);
  for (const auto& p : s.points) {
    ASSERT_GE(p.x(), 0);
    ASSERT_LE(p.x(), 100);
    ASSERT_GE(p.y(), 0);
    ASSERT_LE(p.y(), 100);
    ASSERT_EQ(p.z(), 0);
    const int i = std::min(9, static_cast<int>(p.x() / 10)),
              j = std::min(9, static_cast<int>(p.y() / 10));
    ++cells[10 * j + i];
  }
  for (int c = 0; c < 100; ++c) EXPECT_NEAR(cells[c], 100, 30) << "cell " << c;
}

// On a sphere, bands of equal height have equal area (Archimedes): the UV sphere's thin
// polar triangles and wide equatorial ones must give every band the same share.
TEST(SurfaceSample, EqualAreaBandsOfASphereGetEqualShares) {
  const Mesh m = uv_sphere(100.0, 48, 96);
  SurfaceSampleOptions o;
  o.spacing = 2.0;
  const SurfaceSample s = sample_surface(m.v, m.t, o);
  EXPECT_NEAR(s.area, mesh_area(m), 1e-9 * s.area);
  EXPECT_NEAR(static_cast<double>(s.points.size()), s.area / 4, static_cast<double>(m.t.size()));
  std::vector<double> bands(10, 0);
  for (const auto& p : s.points) {
    ASSERT_LE(p.norm(), 100.0 + 1e-9);  // on the flat triangles, inside the sphere
    ASSERT_GT(p.norm(), 99.0);
    bands[std::clamp(static_cast<int>((p.z() + 100) / 20), 0, 9)] += 1;
  }
  for (int b = 0; b < 10; ++b) {
    EXPECT_NEAR(bands[b] / static_cast<double>(s.points.size()), 0.1, 0.004) << "band " << b;
  }
}

// Triangles in planes z = i, so that a point's z names its triangle.
TEST(SurfaceSample, EachTriangleGetsItsShareOnItself) {
  Mesh m;
  const double sizes[] = {0.3, 1.0, 2.5, 7.0, 40.0};  // legs of right triangles, mm
  for (int i = 0; i < 50; ++i) {
    const double a = sizes[i % 5] * (1 + 0.1 * i), b = sizes[(i + 2) % 5];
    const int k = static_cast<int>(m.v.size());
    m.v.emplace_back(0, 0, i);
    m.v.emplace_back(a, 0, i);
    m.v.emplace_back(0, b, i);
    m.t.push_back({k, k + 1, k + 2});
  }
  SurfaceSampleOptions o;
  o.spacing = 0.7;
  const SurfaceSample s = sample_surface(m.v, m.t, o);
  std::vector<std::size_t> count(m.t.size(), 0);
  for (const auto& p : s.points) {
    const auto i = static_cast<std::size_t>(p.z());
    ASSERT_EQ(p.z(), static_cast<double>(i));
    const Eigen::Vector3d& b1 = m.v[3 * i + 1];
    const Eigen::Vector3d& b2 = m.v[3 * i + 2];
    // Inside the right triangle (0,0), (a,0), (0,b).
    EXPECT_GE(p.x(), -1e-12);
    EXPECT_GE(p.y(), -1e-12);
    EXPECT_LE(p.x() / b1.x() + p.y() / b2.y(), 1 + 1e-12);
    ++count[i];
  }
  for (std::size_t i = 0; i < m.t.size(); ++i) {
    const double expected = 0.5 * m.v[3 * i + 1].x() * m.v[3 * i + 2].y() / (o.spacing * o.spacing);
    EXPECT_GE(static_cast<double>(count[i]), std::floor(expected)) << "triangle " << i;
    EXPECT_LE(static_cast<double>(count[i]), std::floor(expected) + 1) << "triangle " << i;
  }
}

TEST(SurfaceSample, SameInputSamePointsAnotherSeedOtherPoints) {
  const Mesh m = uv_sphere(50.0, 12, 24);
  const SurfaceSample a = sample_surface(m.v, m.t, {});
  const SurfaceSample b = sample_surface(m.v, m.t, {});
  ASSERT_EQ(a.points.size(), b.points.size());
  for (std::size_t i = 0; i < a.points.size(); ++i) ASSERT_EQ(a.points[i], b.points[i]) << i;
  SurfaceSampleOptions other;
  other.seed = 2;
  const SurfaceSample c = sample_surface(m.v, m.t, other);
  std::size_t same = 0;
  for (std::size_t i = 0; i < std::min(a.points.size(), c.points.size()); ++i)
    same += a.points[i] == c.points[i];
  EXPECT_LT(same, a.points.size() / 100);
  EXPECT_NEAR(static_cast<double>(c.points.size()), static_cast<double>(a.points.size()),
              static_cast<double>(m.t.size()));
}

TEST(SurfaceSample, MaxPointsCoarsensTheSpacing) {
  const Mesh m = uneven_square();
  SurfaceSampleOptions o;
  o.spacing = 1.0;
  o.max_points = 1000;
  const SurfaceSample s = sample_surface(m.v, m.t, o);
  EXPECT_DOUBLE_EQ(s.spacing, std::sqrt(10.0));
  EXPECT_NEAR(static_cast<double>(s.points.size()), 1000.0, static_cast<double>(m.t.size()) / 2);
}

TEST(SurfaceSample, DegenerateTrianglesGetNoPoints) {
  const std::vector<Eigen::Vector3d> v = {{0, 0, 0}, {10, 0, 0}, {20, 0, 0}, {0, 10, 0}};
  const Tris t = {{0, 1, 2}, {0, 0, 3}, {0, 1, 3}};  // collinear, repeated corner, proper
  SurfaceSampleOptions o;
  o.spacing = 1.0;
  const SurfaceSample s = sample_surface(v, t, o);
  EXPECT_EQ(s.degenerate, 2u);
  EXPECT_DOUBLE_EQ(s.area, 50.0);
  EXPECT_NEAR(static_cast<double>(s.points.size()), 50.0, 1.0);
  for (const auto& p : s.points) EXPECT_LE(p.x() + p.y(), 10 + 1e-12);
  EXPECT_TRUE(sample_surface(v, Tris{{0, 1, 2}}, o).points.empty());
}

// ---- surface_edges ------------------------------------------------------------

Tris octahedron() {
  // Vertices +-x (0, 1), +-y (2, 3), +-z (4, 5); every face outward.
  return {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
}

TEST(SurfaceEdges, ClosedOpenFlippedAndFinnedMeshes) {
  const SurfaceEdges closed = surface_edges(octahedron());
  EXPECT_EQ(closed.edges, 12u);
  EXPECT_TRUE(closed.closed());

  Tris open = octahedron();
  open.pop_back();
  const SurfaceEdges o = surface_edges(open);
  EXPECT_EQ(o.open, 3u);
  EXPECT_EQ(o.non_manifold, 0u);
  EXPECT_FALSE(o.closed());

  Tris flipped = octahedron();
  std::swap(flipped[0][0], flipped[0][1]);
  const SurfaceEdges f = surface_edges(flipped);
  EXPECT_EQ(f.open, 0u);
  EXPECT_EQ(f.misoriented, 3u);
  EXPECT_FALSE(f.closed());

  Tris fin = octahedron();
  fin.push_back({0, 2, 6});  // a third triangle on edge 0-2
  const SurfaceEdges n = surface_edges(fin);
  EXPECT_EQ(n.non_manifold, 1u);
  EXPECT_EQ(n.misoriented, 1u);
  EXPECT_EQ(n.open, 2u);
  EXPECT_FALSE(n.closed());

  // Two closed sheets on the same edges (a pinch, everywhere): closed, not manifold.
  Tris twice = octahedron();
  for (const auto& t : octahedron()) twice.push_back(t);
  const SurfaceEdges p = surface_edges(twice);
  EXPECT_TRUE(p.closed());
  EXPECT_FALSE(p.manifold());
  EXPECT_EQ(p.non_manifold, 12u);
  EXPECT_TRUE(closed.manifold());

  EXPECT_FALSE(surface_edges(Tris{}).closed());
}

}  // namespace
}  // namespace bodyskin
