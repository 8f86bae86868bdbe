#include "tessellate/tessellate.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <numbers>

#include "measure/measure.h"
#include "test_surfaces.h"

namespace bodyskin {
namespace {

using Eigen::Vector3d;
using test::rel;

struct Named {
  const char* name;
  PatchSurface surface;
  int euler;  // of the closed surface: 2 for sphere-like, 0 for the torus
};

std::vector<Named> closed_surfaces() {
  std::vector<Named> v;
  v.push_back({"cube", test::make_cube(10.0, Vector3d(5, 6, 7)), 2});
  {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> j(-0.5, 0.5);
    v.push_back({"warped cube",
                 test::make_cube(
                     10.0, Vector3d::Zero(), [](double x) { return x + 0.02 * x * (10 - x); },
                     [&](int, ControlNet& cp) {
                       for (int a = 1; a <= 2; ++a) cp[a][a] += Vector3d(j(rng), j(rng), j(rng));
                     }),
                 2});
  }
  v.push_back(
      {"torus", test::bspline_surface(test::torus_grid(8, 6, 100, 35, 0.12, 1), true).surface, 0});
  v.push_back(
      {"polar sphere",
       test::bspline_surface(test::sphere_grid(8, 4, 120, Vector3d(0, 0, 900), 0.1, 2), false)
           .surface,
       2});
  v.push_back({"poles within rounding",
               test::bspline_surface(test::sphere_grid(7, 3, 50, Vector3d::Zero(), 0.1, 4), false,
                                     [](test::Grid& g) {
                                       for (std::size_t c = 0; c < g.front().size(); ++c) {
                                         g.front()[c].x() += 1e-13 * static_cast<double>(c % 4);
                                       }
                                     })
                   .surface,
               2});
  {
    PatchSurface r = v[3].surface;  // the polar sphere, patch domains turned at random
    std::mt19937 rng(5);
    for (auto& p : r.patches) {
      for (int k = static_cast<int>(rng() % 4); k > 0; --k) test::rotate_domain(p);
    }
    test::link_by_points(r);
    v.push_back({"turned sphere", r, 2});
  }
  {
    PatchSurface in = v[2].surface;  // the torus, inward
    for (auto& p : in.patches) test::flip_u(p);
    test::link_by_points(in);
    v.push_back({"inward torus", in, 0});
  }
  return v;
}

TEST(Tessellate, WatertightSurfacesGiveClosedManifoldMeshes) {
  for (const Named& s : closed_surfaces()) {
    ASSERT_TRUE(measure_surface(s.surface).watertight) << s.name;
    for (int n : {1, 2, 3, 8, 17}) {
      const Tessellation t = tessellate_uniform(s.surface, n);
      const test::MeshTopology top = test::topology(t.mesh);
      EXPECT_EQ(top.boundary_edges, 0) << s.name << " n " << n;
      EXPECT_EQ(top.nonmanifold_edges, 0) << s.name << " n " << n;
      EXPECT_EQ(top.degenerate_triangles, 0) << s.name << " n " << n;
      EXPECT_EQ(top.bad_indices, 0) << s.name << " n " << n;
      EXPECT_EQ(top.unused_vertices, 0) << s.name << " n " << n;
      EXPECT_EQ(top.euler, s.euler) << s.name << " n " << n;
      EXPECT_EQ(t.normals.size(), t.mesh.vertices.size());
      EXPECT_EQ(t.triangle_patch.size(), t.mesh.triangles.size());
    }
  }
}

TEST(Tessellate, VertexAndTriangleCounts) {
  const PatchSurface cube = test::make_cube(1.0, Vector3d::Zero());
  for (int n : {1, 4}) {
    const Tessellation t = tessellate_uniform(cube, n);
    EXPECT_EQ(t.mesh.vertices.size(), static_cast<std::size_t>(6 * n * n + 2));
    EXPECT_EQ(t.mesh.triangles.size(), static_cast<std::size_t>(12 * n * n));
  }
  // Polar sphere, 8 x 4 patches: each pole patch loses n triangles at its collapsed row.
  const auto sp =
      test::bspline_surface(test::sphere_grid(8, 4, 100, Vector3d::Zero(), 0.1, 2), false);
  const int n = 6;
  const Tessellation t = tessellate_uniform(sp.surface, n);
  std::vector<int> per_patch(sp.surface.patches.size(), 0);
  for (int p : t.triangle_patch) {
    ASSERT_GE(p, 0);
    ASSERT_LT(p, static_cast<int>(per_patch.size()));
    ++per_patch[static_cast<std::size_t>(p)];
  }
  for (int b = 0; b < sp.spans_v; ++b) {
    for (int a = 0; a < sp.spans_u; ++a) {
      const bool pole = b == 0 || b == sp.spans_v - 1;
      EXPECT_EQ(per_patch[static_cast<std::size_t>(b * sp.spans_u + a)],
                2 * n * n - (pole ? n : 0));
    }
  }
  // Two pole vertices, no duplicates: V = 8n (4n + 1) grid points, the two pole rows one each.
  EXPECT_EQ(t.mesh.vertices.size(), static_cast<std::size_t>(32 * n * n - 8 * n + 2));
  EXPECT_TRUE(tessellate_uniform(PatchSurface{}, 4).mesh.vertices.empty());
  EXPECT_EQ(tessellate_uniform(cube, 0).mesh.triangles.size(), 12u);  // n < 1 taken as 1
}

TEST(Tessellate, TrianglesAndNormalsFaceOutwards) {
  for (const Named& s : closed_surfaces()) {
    const bool inward = std::string(s.name) == "inward torus";
    const Tessellation t = tessellate_uniform(s.surface, 16);
    const double v = mesh_volume(t.mesh);
    EXPECT_EQ(v > 0, !inward) << s.name;
    EXPECT_LT(rel(v, measure_surface(s.surface).volume_mm3), 5e-3) << s.name;
    int disagree = 0;
    double worst_unit = 0.0;
    for (const auto& tri : t.mesh.triangles) {
      const auto& x = t.mesh.vertices;
      const Vector3d f = (x[tri[1]] - x[tri[0]]).cross(x[tri[2]] - x[tri[0]]);
      for (int k = 0; k < 3; ++k) disagree += f.dot(t.normals[tri[k]]) <= 0.0;
    }
    for (const Vector3d& nrm : t.normals)
      worst_unit = std::max(worst_unit, std::abs(nrm.norm() - 1.0));
    EXPECT_EQ(disagree, 0) << s.name;
    EXPECT_LT(worst_unit, 1e-14) << s.name;
  }
}

// Normals come from the exact surface: inside a patch they are Su x Sv normalised; at the
// poles (collapsed rows, built with a horizontal tangent plane) the limit, +-Z.
TEST(Tessellate, NormalsAreTheExactSurfaceNormals) {
  const auto sp =
      test::bspline_surface(test::sphere_grid(8, 4, 100, Vector3d(1, 2, 3), 0.1, 2), false);
  const int n = 5;
  const Tessellation t = tessellate_uniform(sp.surface, n);
  double pole_deg = 0.0;
  int poles = 0;
  for (std::size_t v = 0; v < t.mesh.vertices.size(); ++v) {
    const Vector3d d = t.mesh.vertices[v] - Vector3d(1, 2, 3);
    if (std::abs(d.x()) < 1e-9 && std::abs(d.y()) < 1e-9) {
      ++poles;
      const Vector3d want = d.z() > 0 ? Vector3d(Vector3d::UnitZ()) : Vector3d(-Vector3d::UnitZ());
      pole_deg =
          std::max(pole_deg, std::atan2(t.normals[v].cross(want).norm(), t.normals[v].dot(want)) *
                                 180 / std::numbers::pi);
    }
  }
  EXPECT_EQ(poles, 2);
  EXPECT_LT(pole_deg, 1e-2);
  std::printf("pole normal error: %.3g deg\n", pole_deg);
  // Interior grid points of patch 9: compare with Su x Sv directly.
  const ControlNet& cp = sp.surface.patches[9].cp;
  for (std::size_t tr = 0; tr < t.mesh.triangles.size(); ++tr) {
    if (t.triangle_patch[tr] != 9) continue;
    for (int k = 0; k < 3; ++k) {
      const int v = t.mesh.triangles[tr][k];
      // Find (u, v) of the vertex on the grid by brute force.
      for (int b = 1; b < n; ++b) {
        for (int a = 1; a < n; ++a) {
          Vector3d s, su, sv;
          patch_derivatives(cp, static_cast<double>(a) / n, static_cast<double>(b) / n, &s, &su,
                            &sv);
          if ((s - t.mesh.vertices[v]).norm() < 1e-9) {
            EXPECT_LT((su.cross(sv).normalized() - t.normals[v]).norm(), 1e-12);
          }
        }
      }
    }
  }
}

// Tessellated area and volume converge to the quadrature's as O(1/n^2).
TEST(Tessellate, ConvergesQuadratically) {
  const PatchSurface surfaces[] = {
      test::bspline_surface(test::torus_grid(8, 6, 100, 35, 0.12, 1), true).surface,
      test::bspline_surface(test::sphere_grid(8, 4, 120, Vector3d(0, 0, 900), 0.1, 2), false)
          .surface};
  for (const PatchSurface& s : surfaces) {
    const SurfaceMeasures m = measure_surface(s);
    const Tessellation t8 = tessellate_uniform(s, 8), t16 = tessellate_uniform(s, 16),
                       t64 = tessellate_uniform(s, 64);
    const double ea8 = std::abs(mesh_area(t8.mesh) - m.area_mm2),
                 ea16 = std::abs(mesh_area(t16.mesh) - m.area_mm2);
    const double ev8 = std::abs(mesh_volume(t8.mesh) - m.volume_mm3),
                 ev16 = std::abs(mesh_volume(t16.mesh) - m.volume_mm3);
    std::printf(
        "area error ratio n=8/n=16: %.3f, volume: %.3f; n=64 rel errors: area %.2g, volume %.2g\n",
        ea8 / ea16, ev8 / ev16, rel(mesh_area(t64.mesh), m.area_mm2),
        rel(mesh_volume(t64.mesh), m.volume_mm3));
    EXPECT_GT(ea8 / ea16, 3.6);
    EXPECT_LT(ea8 / ea16, 4.4);
    EXPECT_GT(ev8 / ev16, 3.6);
    EXPECT_LT(ev8 / ev16, 4.4);
    EXPECT_LT(mesh_area(t8.mesh), m.area_mm2);  // inscribed triangles: from below
  }
}

// A surface that is not watertight is not stitched silently.
TEST(Tessellate, BrokenSurfaceGivesAnOpenMesh) {
  PatchSurface s = test::bspline_surface(test::torus_grid(8, 6, 100, 35, 0.12, 1), true).surface;
  s.patches[5].cp[0][1].x() += 0.01;  // one shared side mismatched (corners still shared)
  const int n = 6;
  const test::MeshTopology top = test::topology(tessellate_uniform(s, n).mesh);
  EXPECT_EQ(top.boundary_edges, 2 * n);
  EXPECT_EQ(top.nonmanifold_edges, 0);

  PatchSurface open = test::bspline_surface(test::torus_grid(8, 6, 100, 35, 0.12, 1), true).surface;
  const PatchSide l = open.adjacency[3][2];
  open.adjacency[3][2] = {};
  open.adjacency[l.patch][l.side] = {};
  EXPECT_EQ(test::topology(tessellate_uniform(open, n).mesh).boundary_edges, 2 * n);
}

}  // namespace
}  // namespace bodyskin
