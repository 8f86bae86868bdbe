#include "tessellate/tessellate.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <numbers>

#include "measure/measure.h"
#include "measure/test_surfaces.h"
#include "sanitized.h"
// The chordal sampler is shared with the mesh export tests (the sample body).
#include "../exporters/mesh/chordal_sampler.h"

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

// A cube of 10 mm with the listed faces bulged outwards by 2 mm (inner control points).
PatchSurface bulged_cube(std::vector<int> faces) {
  return test::make_cube(10.0, Vector3d::Zero(), {}, [faces](int f, ControlNet& cp) {
    if (std::find(faces.begin(), faces.end(), f) == faces.end()) return;
    const Vector3d out = cp[1][1] - Vector3d(5, 5, 5);
    const Vector3d axis = out.cwiseAbs().maxCoeff() == std::abs(out.x()) ? Vector3d(out.x(), 0, 0)
                          : out.cwiseAbs().maxCoeff() == std::abs(out.y())
                              ? Vector3d(0, out.y(), 0)
                              : Vector3d(0, 0, out.z());
    for (int i = 1; i <= 2; ++i) {
      for (int j = 1; j <= 2; ++j) cp[i][j] += 2.0 * axis.normalized();
    }
  });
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

// ---------------------------------------------------------------- adaptive

TEST(TessellateAdaptive, UniformGridsAreTheEqualCountCase) {
  const PatchSurface s = closed_surfaces()[3].surface;  // polar sphere
  const Tessellation t = tessellate_uniform(s, 5);
  ASSERT_EQ(t.patch_grid.size(), s.patches.size());
  for (const auto& g : t.patch_grid) EXPECT_EQ(g, (std::array<int, 2>{5, 5}));
  EXPECT_EQ(t.triangle_uvs.size(), t.mesh.triangles.size());
}

// Every sampled point of the exact surface lies within the tolerance of its triangle, and
// the vertices are the surface at the (u, v) triangle_uv gives (else the samples would be
// taken elsewhere and prove nothing).
TEST(TessellateAdaptive, MeetsTheChordalTolerance) {
  for (const Named& s : closed_surfaces()) {
    for (double tol : test::coarsest_with_small_inputs({1.0, 0.1, 0.01})) {
      const Tessellation t = tessellate_adaptive(s.surface, tol);
      // Denser than the counts were chosen with (tessellate.h, "Sampling"): 45 points
      // more per triangle.
      const test::ChordalSample e = test::sample_chordal_error(s.surface, t, 8);
      EXPECT_LE(e.max_distance, tol) << s.name << " tol " << tol;
      EXPECT_LT(e.max_vertex_error, 1e-9) << s.name << " tol " << tol;
      std::printf("%-22s tol %5.2f: %7zu triangles, sampled error %.3g of the tolerance\n", s.name,
                  tol, t.mesh.triangles.size(), e.max_distance / tol);
    }
  }
  // The sampler sees real errors: one segment per side misses a curved surface by far.
  const PatchSurface torus = closed_surfaces()[2].surface;
  EXPECT_GT(test::sample_chordal_error(torus, tessellate_uniform(torus, 1)).max_distance, 1.0);
}

TEST(TessellateAdaptive, WatertightSurfacesGiveClosedManifoldMeshes) {
  for (const Named& s : closed_surfaces()) {
    for (double tol : test::coarsest_with_small_inputs({1.0, 0.05})) {
      const Tessellation t = tessellate_adaptive(s.surface, tol);
      const test::MeshTopology top = test::topology(t.mesh);
      EXPECT_EQ(top.boundary_edges, 0) << s.name << " tol " << tol;
      EXPECT_EQ(top.nonmanifold_edges, 0) << s.name << " tol " << tol;
      EXPECT_EQ(top.degenerate_triangles, 0) << s.name << " tol " << tol;
      EXPECT_EQ(top.unused_vertices, 0) << s.name << " tol " << tol;
      EXPECT_EQ(top.euler, s.euler) << s.name << " tol " << tol;
      EXPECT_EQ(t.normals.size(), t.mesh.vertices.size());
    }
  }
}

// Counts follow the curvature: flat faces need one segment whatever the tolerance, and
// a curved surface's counts grow as 1 / sqrt(tolerance).
TEST(TessellateAdaptive, CountsFollowTheCurvature) {
  const PatchSurface cube = test::make_cube(10.0, Vector3d(5, 6, 7));
  EXPECT_EQ(tessellate_adaptive(cube, 1e-6).mesh.triangles.size(), 12u);
  const PatchSurface torus = closed_surfaces()[2].surface;
  const double coarse = static_cast<double>(tessellate_adaptive(torus, 1.0).mesh.triangles.size());
  const double fine = static_cast<double>(tessellate_adaptive(torus, 0.01).mesh.triangles.size());
  EXPECT_GT(fine / coarse, 60.0);  // 100 but for the rounding up of small counts
  EXPECT_LT(fine / coarse, 110.0);
  // A cube with one bulged face (+z): only that face is refined; its four neighbours stay
  // one cell each, their sides on the bulged face taking its counts (strips).
  const PatchSurface bulged = bulged_cube({4});
  const Tessellation b = tessellate_adaptive(bulged, 0.01);
  for (int f = 0; f < 6; ++f) {
    const auto& g = b.patch_grid[static_cast<std::size_t>(f)];
    if (f == 4) {
      EXPECT_GT(g[0], 1);
      EXPECT_GT(g[1], 1);
    } else {
      EXPECT_EQ(g, (std::array<int, 2>{1, 1})) << "face " << f;
    }
  }
  EXPECT_EQ(test::topology(b.mesh).boundary_edges, 0);
  EXPECT_LE(test::sample_chordal_error(bulged, b).max_distance, 0.01);
  // A tolerance that is not positive gives the cap (one patch: the cap is 131,072 triangles).
  PatchSurface one;
  one.patches = {torus.patches[0]};
  EXPECT_EQ(tessellate_adaptive(one, 0.0).patch_grid[0],
            (std::array<int, 2>{kMaxSideSegments, kMaxSideSegments}));
}

// A side depends on its two patches only: a shared side has the larger of their counts
// along it, on both (welded), any other side its own patch's.
TEST(TessellateAdaptive, SideCountsAreTheLargerOfTheTwoPatches) {
  std::vector<Named> surfaces = closed_surfaces();
  surfaces.push_back({"bulged top", bulged_cube({4}), 2});
  surfaces.push_back({"bulged top and bottom", bulged_cube({4, 5}), 2});
  for (const Named& s : surfaces) {
    for (double tol : test::coarsest_with_small_inputs({1.0, 0.1, 0.01})) {
      const Tessellation t = tessellate_adaptive(s.surface, tol);
      ASSERT_EQ(t.side_segments.size(), s.surface.patches.size());
      int strips = 0;
      for (int p = 0; p < static_cast<int>(s.surface.patches.size()); ++p) {
        for (int side = 0; side < 4; ++side) {
          const int mine = t.patch_grid[static_cast<std::size_t>(p)][side & 1];
          const int m = t.side_segments[static_cast<std::size_t>(p)][side];
          if (check_link(s.surface, p, side) == LinkState::kShared) {
            const PatchSide& l = s.surface.adjacency[p][side];
            const int theirs = t.patch_grid[static_cast<std::size_t>(l.patch)][l.side & 1];
            EXPECT_EQ(m, std::max(mine, theirs)) << s.name << " patch " << p << " side " << side;
            EXPECT_EQ(m, t.side_segments[static_cast<std::size_t>(l.patch)][l.side]);
          } else {
            EXPECT_EQ(m, mine) << s.name << " patch " << p << " side " << side;
          }
          strips += m != mine;
        }
      }
      if (std::string(s.name) == "bulged top") {
        EXPECT_EQ(strips, 4) << tol;  // the four faces around the bulge, on one side each
      }
    }
  }
}

// Strips on one, two adjacent and two opposite sides of a patch (flat faces of bulged
// cubes; opposite strips force a grid line between them): closed, within tolerance, also
// under a denser sampling than the counts were chosen with.
TEST(TessellateAdaptive, StripsCloseUpAndMeetTheTolerance) {
  for (const std::vector<int>& faces : std::vector<std::vector<int>>{{4}, {4, 5}, {0, 2, 4}}) {
    const PatchSurface s = bulged_cube(faces);
    ASSERT_TRUE(measure_surface(s).watertight);
    for (double tol : test::coarsest_with_small_inputs({0.5, 0.05, 0.005})) {
      const Tessellation t = tessellate_adaptive(s, tol);
      const test::MeshTopology top = test::topology(t.mesh);
      EXPECT_EQ(top.boundary_edges, 0) << faces.size() << " tol " << tol;
      EXPECT_EQ(top.nonmanifold_edges, 0) << faces.size() << " tol " << tol;
      EXPECT_EQ(top.degenerate_triangles, 0) << faces.size() << " tol " << tol;
      EXPECT_EQ(top.unused_vertices, 0) << faces.size() << " tol " << tol;
      EXPECT_EQ(top.euler, 2) << faces.size() << " tol " << tol;
      const test::ChordalSample e = test::sample_chordal_error(s, t, 8);
      EXPECT_LE(e.max_distance, tol) << faces.size() << " tol " << tol;
      EXPECT_LT(e.max_vertex_error, 1e-9);
      const double v = mesh_volume(t.mesh), want = measure_surface(s).volume_mm3;
      EXPECT_LE(std::abs(v - want), tol * measure_surface(s).area_mm2);
    }
  }
}

// Area and volume approach the quadrature's as the tolerance falls; the volume error is
// bounded by tolerance x area (every surface point is within the tolerance of the mesh).
TEST(TessellateAdaptive, AreaAndVolumeConverge) {
  for (const Named& s : closed_surfaces()) {
    const SurfaceMeasures m = measure_surface(s.surface);
    double last_area = 1e300, last_volume = 1e300, last_tol = 0;
    for (double tol : test::coarsest_with_small_inputs({1.0, 0.1, 0.01})) {
      const Tessellation t = tessellate_adaptive(s.surface, tol);
      const double ea = std::abs(mesh_area(t.mesh) - m.area_mm2);
      const double ev = std::abs(mesh_volume(t.mesh) - m.volume_mm3);
      EXPECT_LE(ev, tol * m.area_mm2) << s.name << " tol " << tol;
      if (ea > 1e-9 * m.area_mm2) {
        EXPECT_LT(ea, last_area) << s.name << " tol " << tol;
      }
      if (ev > 1e-9 * std::abs(m.volume_mm3)) {
        EXPECT_LT(ev, last_volume) << s.name << " tol " << tol;
      }
      last_area = ea;
      last_volume = ev;
      last_tol = tol;
    }
    std::printf("%-22s tol %4.2f: area rel error %.2g, volume %.2g\n", s.name, last_tol,
                last_area / m.area_mm2, last_volume / std::abs(m.volume_mm3));
  }
}

// Next to a collapsed side the grid lines along it may keep fewer points (tessellate.h,
// "Thinned lines"): pole patches whose fan has fewer triangles than their grid has segments
// along the collapsed side, rows (polar sphere) and columns (turned sphere) alike. That these
// meshes stay closed and within the tolerance is tested above on the same surfaces;
// tessellate_uniform keeps every point (VertexAndTriangleCounts).
TEST(TessellateAdaptive, LinesNextToPolesAreThinned) {
  const std::vector<Named> all = closed_surfaces();
  for (const Named* s : {&all[3], &all[5]}) {  // polar sphere (rows), turned (rows, columns)
    for (double tol : test::coarsest_with_small_inputs({0.1, 0.01})) {
      const Tessellation t = tessellate_adaptive(s->surface, tol);
      int thinned = 0, poles = 0;
      for (int p = 0; p < static_cast<int>(s->surface.patches.size()); ++p) {
        const Patch& patch = s->surface.patches[static_cast<std::size_t>(p)];
        for (int side = 0; side < 4; ++side) {
          if (!side_is_degenerate(patch, side)) continue;
          const Vector3d pole = side_points(patch, side)[0];  // a copy: the array is a temporary
          int fan = 0;
          for (std::size_t i = 0; i < t.mesh.triangles.size(); ++i) {
            if (t.triangle_patch[i] != p) continue;
            for (int v : t.mesh.triangles[i]) fan += (t.mesh.vertices[v] - pole).norm() < 1e-9;
          }
          ++poles;
          thinned += fan < t.patch_grid[static_cast<std::size_t>(p)][side & 1];
        }
      }
      EXPECT_GT(poles, 0) << s->name;
      EXPECT_GT(thinned, 0) << s->name << " tol " << tol;
      std::printf("%-22s tol %5.2f: %d of %d pole fans thinned\n", s->name, tol, thinned, poles);
    }
  }
}

TEST(KeepPatches, APartIsTheWholesTrianglesWeldedTheSameWay) {
  const PatchSurface cube = test::make_cube(10.0, Vector3d::Zero());
  const Tessellation whole = tessellate_adaptive(cube, 0.01);
  EXPECT_EQ(keep_patches(whole, {0, 1, 2, 3, 4, 5}).mesh.triangles.size(),
            whole.mesh.triangles.size());
  // Two faces of the cube that share an edge: one open sheet of their triangles.
  const int nb = cube.adjacency[0][0].patch;
  ASSERT_GT(nb, 0);
  const Tessellation part = keep_patches(whole, {nb, 0, 99, -1});  // unknown indices ignored
  std::size_t expected = 0;
  for (int p : whole.triangle_patch) expected += (p == 0 || p == nb);
  ASSERT_EQ(part.mesh.triangles.size(), expected);
  ASSERT_EQ(part.triangle_patch.size(), expected);
  ASSERT_EQ(part.triangle_uvs.size(), expected);
  ASSERT_EQ(part.normals.size(), part.mesh.vertices.size());
  const test::MeshTopology top = test::topology(part.mesh);
  EXPECT_EQ(top.unused_vertices, 0);
  EXPECT_EQ(top.bad_indices, 0);
  EXPECT_EQ(top.nonmanifold_edges, 0);
  EXPECT_EQ(top.euler, 1);  // a disc: the two faces are welded along their edge
  EXPECT_GT(top.boundary_edges, 0);
  // The same triangles, point for point, in the same order.
  std::size_t k = 0;
  for (std::size_t t = 0; t < whole.mesh.triangles.size(); ++t) {
    if (whole.triangle_patch[t] != 0 && whole.triangle_patch[t] != nb) continue;
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(part.mesh.vertices[static_cast<std::size_t>(part.mesh.triangles[k][c])],
                whole.mesh.vertices[static_cast<std::size_t>(whole.mesh.triangles[t][c])]);
    }
    ++k;
  }
  EXPECT_NEAR(mesh_area(part.mesh), 200.0, 1e-9);
}

TEST(TessellateAdaptive, BrokenSurfaceGivesAnOpenMesh) {
  PatchSurface s = test::bspline_surface(test::torus_grid(8, 6, 100, 35, 0.12, 1), true).surface;
  s.patches[5].cp[0][1].x() += 0.01;  // one shared side mismatched (corners still shared)
  const Tessellation t = tessellate_adaptive(s, 0.1);
  // Neither side is welded: each keeps its own patch's count, every segment a boundary.
  const PatchSide& l = s.adjacency[5][0];
  const int n = t.side_segments[5][0],
            theirs = t.side_segments[static_cast<std::size_t>(l.patch)][l.side];
  EXPECT_GT(n, 1);
  EXPECT_EQ(n, t.patch_grid[5][0]);  // side 0 runs along u
  EXPECT_EQ(test::topology(t.mesh).boundary_edges, n + theirs);
}

}  // namespace
}  // namespace bodyskin
