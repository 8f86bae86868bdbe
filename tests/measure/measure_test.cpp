#include "measure/measure.h"

#include <gtest/gtest.h>
#include <time.h>

#include <cstdio>
#include <map>

#include "tessellate/tessellate.h"
#include "test_surfaces.h"

namespace bodyskin {
namespace {

using Eigen::Vector3d;
using test::rel;

// Tolerances.
constexpr double kExact = 1e-12;       // exact up to rounding (sums of ~1e3 terms)
constexpr double kTessellated = 1e-4;  // n = 64 tessellation vs quadrature: O(1/n^2) error,
                                       // measured ~1e-5 on these surfaces (see Tessellate tests)
constexpr double kSmoothDeg = 1e-6;    // G1 angle of a C2 surface: rounding only

// Surfaces used throughout (seeded).
test::BSplineSurface torus(unsigned seed = 1) {
  return test::bspline_surface(test::torus_grid(8, 6, 100.0, 35.0, 0.12, seed), true);
}
test::BSplineSurface sphere(unsigned seed = 2, const std::function<void(test::Grid&)>& edit = {}) {
  return test::bspline_surface(test::sphere_grid(8, 4, 120.0, Vector3d(10, -20, 900), 0.1, seed),
                               false, edit);
}

// ---------------------------------------------------------------- Gauss-Legendre

TEST(GaussLegendre, ExactUpToDegreeTwoNMinusOne) {
  for (int n = 1; n <= 32; ++n) {
    const GaussRule r = gauss_legendre(n);
    ASSERT_EQ(static_cast<int>(r.nodes.size()), n);
    double wsum = 0.0;
    for (int i = 0; i < n; ++i) {
      EXPECT_GT(r.nodes[i], 0.0);
      EXPECT_LT(r.nodes[i], 1.0);
      if (i > 0) {
        EXPECT_GT(r.nodes[i], r.nodes[i - 1]);
      }
      EXPECT_NEAR(r.nodes[i] + r.nodes[n - 1 - i], 1.0, 1e-15);  // symmetric
      EXPECT_GT(r.weights[i], 0.0);
      wsum += r.weights[i];
    }
    EXPECT_NEAR(wsum, 1.0, 1e-14) << "n = " << n;
    for (int k = 0; k <= 2 * n - 1; ++k) {
      double q = 0.0;
      for (int i = 0; i < n; ++i) q += r.weights[i] * std::pow(r.nodes[i], k);
      EXPECT_NEAR(q, 1.0 / (k + 1), 1e-14) << "n = " << n << ", degree " << k;
    }
    if (n <= 8) {  // and not beyond: x^(2n) is not integrated exactly
      double q = 0.0;
      for (int i = 0; i < n; ++i) q += r.weights[i] * std::pow(r.nodes[i], 2 * n);
      EXPECT_GT(std::abs(q - 1.0 / (2 * n + 1)), 1e-12) << "n = " << n;
    }
  }
}

TEST(GaussLegendre, KnownTwoAndThreePointRules) {
  const GaussRule r2 = gauss_legendre(2);
  EXPECT_NEAR(r2.nodes[0], 0.5 - 0.5 / std::sqrt(3.0), 1e-16);
  EXPECT_NEAR(r2.weights[0], 0.5, 2e-16);
  const GaussRule r3 = gauss_legendre(3);
  EXPECT_NEAR(r3.nodes[0], 0.5 - 0.5 * std::sqrt(0.6), 1e-16);
  EXPECT_DOUBLE_EQ(r3.nodes[1], 0.5);
  EXPECT_NEAR(r3.weights[1], 4.0 / 9.0, 2e-16);
  EXPECT_EQ(gauss_legendre(0).nodes.size(), 1u);  // clamped
  EXPECT_EQ(gauss_legendre(99).nodes.size(), 32u);
}

// ---------------------------------------------------------------- test surfaces

// Direct B-spline evaluation (Cox-de Boor) of a cubic with knot vector U.
double basis(const std::vector<double>& U, int i, int p, double t) {
  if (p == 0) {
    // Right-closed at the very end so that t = U.back() is in the last span.
    const bool last = U[i + 1] == U.back() && t == U.back() && U[i] < U[i + 1];
    return (U[i] <= t && t < U[i + 1]) || last ? 1.0 : 0.0;
  }
  double r = 0.0;
  if (U[i + p] > U[i]) r += (t - U[i]) / (U[i + p] - U[i]) * basis(U, i, p - 1, t);
  if (U[i + p + 1] > U[i + 1])
    r += (U[i + p + 1] - t) / (U[i + p + 1] - U[i + 1]) * basis(U, i + 1, p - 1, t);
  return r;
}

TEST(TestSurfaces, BezierPatchesReproduceTheBSpline) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (bool periodic_v : {true, false}) {
    const test::Grid ctrl = periodic_v ? test::torus_grid(5, 4, 100, 30, 0.2, 3)
                                       : test::sphere_grid(5, 4, 100, Vector3d::Zero(), 0.2, 4);
    const auto bs = test::bspline_surface(ctrl, periodic_v);
    const int rows = static_cast<int>(ctrl.size()), cols = static_cast<int>(ctrl[0].size());
    // Knots: u periodic uniform, unrolled; v periodic uniform or clamped.
    std::vector<double> Uu, Uv;
    for (int k = -3; k <= cols + 3; ++k) Uu.push_back(k);
    if (periodic_v) {
      for (int k = -3; k <= rows + 3; ++k) Uv.push_back(k);
    } else {
      const int m = rows - 3;
      for (int k = 0; k < 4; ++k) Uv.push_back(0);
      for (int k = 1; k < m; ++k) Uv.push_back(k);
      for (int k = 0; k < 4; ++k) Uv.push_back(m);
    }
    for (int trial = 0; trial < 200; ++trial) {
      const int a = static_cast<int>(unit(rng) * bs.spans_u) % bs.spans_u;
      const int b = static_cast<int>(unit(rng) * bs.spans_v) % bs.spans_v;
      const double u = unit(rng), v = unit(rng);
      const Vector3d got = patch_point(bs.surface.patches[b * bs.spans_u + a].cp, u, v);
      // Span a in u is [a, a+1] with unrolled control index c -> column (c - 1) mod cols
      // when the knot vector starts at -3 (basis i covers [i-3, i+1]).
      Vector3d want = Vector3d::Zero();
      const double tu = a + u, tv = b + v;
      const int nbu = static_cast<int>(Uu.size()) - 4, nbv = static_cast<int>(Uv.size()) - 4;
      for (int i = 0; i < nbv; ++i) {
        const double bvv = basis(Uv, i, 3, tv);
        if (bvv == 0.0) continue;
        const int row = periodic_v ? ((i - 1) % rows + rows) % rows : i;
        for (int j = 0; j < nbu; ++j) {
          const double buu = basis(Uu, j, 3, tu);
          if (buu == 0.0) continue;
          want += bvv * buu * ctrl[row][((j - 1) % cols + cols) % cols];
        }
      }
      ASSERT_LT((got - want).norm(), 1e-10)
          << "periodic_v " << periodic_v << " patch " << a << "," << b;
    }
  }
}

TEST(TestSurfaces, LinkByPointsReproducesTheStructuralAdjacency) {
  const auto t = torus();
  PatchSurface s = t.surface;
  test::link_by_points(s);
  for (std::size_t p = 0; p < s.patches.size(); ++p) {
    for (int e = 0; e < 4; ++e) {
      EXPECT_EQ(s.adjacency[p][e].patch, t.surface.adjacency[p][e].patch);
      EXPECT_EQ(s.adjacency[p][e].side, t.surface.adjacency[p][e].side);
      EXPECT_EQ(s.adjacency[p][e].reversed, false);
    }
  }
}

// ---------------------------------------------------------------- (a) cube

TEST(MeasureCube, AreaVolumeExactAndWatertight) {
  const double s = 37.25;
  const PatchSurface cube = test::make_cube(s, Vector3d(1000, -500, 200));
  const SurfaceMeasures m = measure_surface(cube);
  EXPECT_LT(rel(m.area_mm2, 6 * s * s), kExact);
  EXPECT_LT(rel(m.volume_mm3, s * s * s), kExact);
  EXPECT_TRUE(m.watertight);
  EXPECT_EQ(m.shared_edges, 12);
  EXPECT_EQ(m.cusp_edges, 0);
  EXPECT_EQ(m.degenerate_sides, 0);
  EXPECT_EQ(m.open_sides, 0);
  EXPECT_EQ(m.mismatched_edges, 0);
  EXPECT_EQ(m.asymmetric_sides, 0);
  EXPECT_NEAR(m.g1_max_deg, 90.0, 1e-9);  // unflagged creases
  EXPECT_LT(rel(m.segment_area_mm2[index_of(Segment::kTorso)], 6 * s * s), kExact);
}

// The same cube with face domains turned by 90, 180, 270 degrees: links between every
// pair of side indices, some reversed.
TEST(MeasureCube, TurnedFaceDomainsGiveReversedLinksAndTheSameFigures) {
  const double s = 3.5;
  PatchSurface cube = test::make_cube(s, Vector3d(1, 2, 3));
  const int turns[6] = {1, 2, 3, 0, 1, 2};
  for (int f = 0; f < 6; ++f) {
    for (int k = 0; k < turns[f]; ++k) test::rotate_domain(cube.patches[f]);
  }
  test::link_by_points(cube);
  int reversed = 0;
  for (const auto& a : cube.adjacency) {
    for (const auto& l : a) reversed += l.reversed;
  }
  EXPECT_GT(reversed, 0);
  const SurfaceMeasures m = measure_surface(cube);
  EXPECT_LT(rel(m.area_mm2, 6 * s * s), kExact);
  EXPECT_LT(rel(m.volume_mm3, s * s * s), kExact);
  EXPECT_TRUE(m.watertight);
  EXPECT_EQ(m.shared_edges, 12);
  EXPECT_NEAR(m.g1_max_deg, 90.0, 1e-9);
}

TEST(MeasureCube, CuspFlaggedCreasesAreExcludedFromG1) {
  PatchSurface cube = test::make_cube(2.0, Vector3d::Zero());
  test::flag_cusps(cube, [](int, int) { return true; });
  const SurfaceMeasures m = measure_surface(cube);
  EXPECT_EQ(m.cusp_edges, 12);
  EXPECT_EQ(m.shared_edges, 12);
  EXPECT_EQ(m.g1_max_deg, 0.0);
  EXPECT_TRUE(m.watertight);
  EXPECT_LT(rel(m.volume_mm3, 8.0), kExact);
}

// Faces re-parametrised non-linearly in their own planes (monotone warp of every
// coordinate, then the interior control points moved in-plane) and the whole moved
// rigidly: still exactly 6 s^2 and s^3, |Su x Sv| being the (polynomial) Jacobian.
TEST(MeasureCube, WarpedParametrisationKeepsExactAreaAndVolume) {
  const double s = 50.0;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> jitter(-0.06 * s, 0.06 * s);
  auto warp = [s](double x) { return x + 0.3 * x * (s - x) / s; };
  auto interior = [&](int, ControlNet& cp) {
    const Vector3d eu = cp[0][3] - cp[0][0], ev = cp[3][0] - cp[0][0];
    for (int i = 1; i <= 2; ++i) {
      for (int j = 1; j <= 2; ++j) cp[i][j] += jitter(rng) / s * eu + jitter(rng) / s * ev;
    }
  };
  const PatchSurface cube = test::make_cube(s, Vector3d::Zero(), warp, interior);
  const PatchSurface moved = test::transformed(cube, test::random_motion(rng, 1500.0));
  for (const PatchSurface* c : {&cube, &moved}) {
    const SurfaceMeasures m = measure_surface(*c);
    EXPECT_LT(rel(m.area_mm2, 6 * s * s), kExact);
    EXPECT_LT(rel(m.volume_mm3, s * s * s), kExact);
    EXPECT_TRUE(m.watertight);
  }
  // The warp really is non-linear: with 1 Gauss point the area is off.
  EXPECT_GT(rel(measure_surface(cube, {.gauss_points = 1}).area_mm2, 6 * s * s), 1e-6);
}

// Top face bulged (or dented) by h at its four interior control points: the volume is
// s^3 + s^2 (4 h) / 16 exactly (each Bernstein product integrates to 1/16). Along a top
// edge the top face tilts by atan(9 h / (4 s) * 4 u (1 - u)), so with a dent and every
// other crease flagged cusp, g1 = 90 + atan(9 |h| / (4 s)) degrees, at mid-edge.
PatchSurface bulged_cube(double s, double h) {
  return test::make_cube(s, Vector3d(-3, 4, 5), {}, [h](int face, ControlNet& cp) {
    if (face != 4) return;  // +z
    for (int i = 1; i <= 2; ++i) {
      for (int j = 1; j <= 2; ++j) cp[i][j].z() += h;
    }
  });
}

TEST(MeasureCube, BulgedTopHasTheAnalyticVolume) {
  const double s = 20.0;
  for (double h : {6.0, -4.0}) {
    const SurfaceMeasures m = measure_surface(bulged_cube(s, h));
    EXPECT_LT(rel(m.volume_mm3, s * s * s + s * s * 4 * h / 16), kExact) << "h " << h;
    EXPECT_TRUE(m.watertight);
    const Tessellation t = tessellate_uniform(bulged_cube(s, h), 64);
    EXPECT_LT(rel(m.area_mm2, mesh_area(t.mesh)), kTessellated);
    EXPECT_GT(m.area_mm2, 6 * s * s);  // a bump or dent adds area
  }
}

TEST(MeasureCube, G1AngleAlongADentedTopEdge) {
  const double s = 20.0, h = -4.0;
  PatchSurface c = bulged_cube(s, h);
  test::flag_cusps(c, [](int p, int q) { return p != 4 && q != 4; });
  const SurfaceMeasures m = measure_surface(c);
  EXPECT_EQ(m.cusp_edges, 8);
  const double want = 90.0 + std::atan(9.0 * std::abs(h) / (4.0 * s)) * 180.0 / std::numbers::pi;
  EXPECT_NEAR(m.g1_max_deg, want, 1e-9);
  EXPECT_TRUE(m.g1_max_patch == 4 || c.adjacency[m.g1_max_patch][m.g1_max_side].patch == 4);
  // Only the edge ends sampled: there the top face is flat, 90 degrees.
  EXPECT_NEAR(measure_surface(c, {.g1_samples = 2}).g1_max_deg, 90.0, 1e-9);
}

// g1_samples 1, or less: the midpoint of each edge only, where the dent is deepest.
TEST(MeasureCube, OneG1SampleIsTheEdgeMidpoint) {
  const double s = 20.0, h = -4.0;
  PatchSurface c = bulged_cube(s, h);
  test::flag_cusps(c, [](int p, int q) { return p != 4 && q != 4; });
  const double want = 90.0 + std::atan(9.0 * std::abs(h) / (4.0 * s)) * 180.0 / std::numbers::pi;
  for (int samples : {1, 0, -3}) {
    const SurfaceMeasures m = measure_surface(c, {.g1_samples = samples});
    EXPECT_NEAR(m.g1_max_deg, want, 1e-9) << samples;
    EXPECT_EQ(m.g1_skipped_samples, 0) << samples;
  }
}

// ---------------------------------------------------------------- (b) smooth torus

TEST(MeasureTorus, SmoothClosedSurface) {
  const auto t = torus();
  const SurfaceMeasures m = measure_surface(t.surface);
  EXPECT_TRUE(m.watertight);
  EXPECT_EQ(m.shared_edges, 2 * 8 * 6);
  EXPECT_EQ(m.degenerate_sides, 0);
  EXPECT_EQ(m.cusp_edges, 0);
  EXPECT_LT(m.g1_max_deg, kSmoothDeg);
  EXPECT_EQ(m.g1_skipped_samples, 0);
  EXPECT_GT(m.volume_mm3, 0.0);
  const Tessellation tess = tessellate_uniform(t.surface, 64);
  EXPECT_LT(rel(m.area_mm2, mesh_area(tess.mesh)), kTessellated);
  EXPECT_LT(rel(m.volume_mm3, mesh_volume(tess.mesh)), kTessellated);
  std::printf("torus: area %.6f mm2, volume %.6f mm3, g1 %.3g deg\n", m.area_mm2, m.volume_mm3,
              m.g1_max_deg);
}

// ---------------------------------------------------------------- (c) polar sphere

TEST(MeasureSphere, CollapsedRowsAtThePoles) {
  const auto sp = sphere();
  const SurfaceMeasures m = measure_surface(sp.surface);
  EXPECT_EQ(m.degenerate_sides, 2 * 8);
  EXPECT_EQ(m.open_sides, 0);
  EXPECT_EQ(m.mismatched_edges, 0);
  EXPECT_EQ(m.asymmetric_sides, 0);
  EXPECT_EQ(m.shared_edges, 8 * 4 + 8 * 3);
  EXPECT_TRUE(m.watertight);
  EXPECT_LT(m.g1_max_deg, kSmoothDeg);  // the edges into the poles were sampled just off them
  EXPECT_EQ(m.g1_skipped_samples, 0);
  EXPECT_EQ(m.poles, 2);
  EXPECT_LT(m.pole_max_deg, kSmoothDeg);  // built with a tangent plane at each pole
  const Tessellation tess = tessellate_uniform(sp.surface, 64);
  EXPECT_LT(rel(m.volume_mm3, mesh_volume(tess.mesh)), kTessellated);
  EXPECT_LT(rel(m.area_mm2, mesh_area(tess.mesh)), kTessellated);
  std::printf(
      "polar sphere: area %.6f mm2, volume %.6f mm3, g1 %.3g deg (patch %d side %d), "
      "pole %.3g deg\n",
      m.area_mm2, m.volume_mm3, m.g1_max_deg, m.g1_max_patch, m.g1_max_side, m.pole_max_deg);
}

// A pole without a tangent plane (the ring of control points next to the south pole
// lifted: a cone tip) is smooth across every edge, so only pole_max_deg shows it.
TEST(MeasureSphere, ConicalPoleShowsInPoleFigureOnly) {
  const auto sp = sphere(2, [](test::Grid& g) {
    for (auto& q : g[1]) q.z() += 30.0;
  });
  const SurfaceMeasures m = measure_surface(sp.surface);
  EXPECT_TRUE(m.watertight);
  EXPECT_LT(m.g1_max_deg, kSmoothDeg);
  EXPECT_EQ(m.poles, 2);
  EXPECT_GT(m.pole_max_deg, 20.0);
  std::printf("conical pole: pole_max_deg %.2f\n", m.pole_max_deg);
  EXPECT_EQ(measure_surface(test::make_cube(1.0, Vector3d::Zero())).poles, 0);
}

// Poles whose collapsed rows are equal only to within rounding (each pole control point
// off by ~1e-13 mm, different per point): still degenerate, still watertight.
TEST(MeasureSphere, PolesCollapsedWithinRounding) {
  const auto sp = sphere(2, [](test::Grid& g) {
    for (std::size_t c = 0; c < g.front().size(); ++c) {
      g.front()[c].x() += 1e-13 * static_cast<double>(c % 5);
      g.back()[c].y() -= 1e-13 * static_cast<double>(c % 3);
    }
  });
  const SurfaceMeasures m = measure_surface(sp.surface);
  EXPECT_EQ(m.degenerate_sides, 16);
  EXPECT_TRUE(m.watertight);
  EXPECT_LT(m.g1_max_deg, 1e-3);
  EXPECT_EQ(m.g1_skipped_samples, 0);
  EXPECT_EQ(m.poles, 2);
  EXPECT_LT(m.pole_max_deg, 1e-3);
}

// ---------------------------------------------------------------- quadrature order

// S . (Su x Sv) = det[S, Su, Sv] looks degree 8 in u, but its u^8 coefficient is
// det[a3, 3 a3, a3'] = 0 (a3: the u^3 coefficient of S), so it is degree 7 in u, and
// likewise in v: four Gauss points are exact, three are not.
TEST(MeasureQuadrature, VolumeExactFromFourPoints) {
  for (const PatchSurface& s : {sphere().surface, torus().surface}) {
    const double v32 = measure_surface(s, {.gauss_points = 32}).volume_mm3;
    for (int n : {4, 5, 8, 16}) {
      EXPECT_LT(rel(measure_surface(s, {.gauss_points = n}).volume_mm3, v32), 1e-13) << n;
    }
    EXPECT_GT(rel(measure_surface(s, {.gauss_points = 3}).volume_mm3, v32), 1e-9);
  }
}

TEST(MeasureQuadrature, AreaQuadratureConverges) {
  for (const PatchSurface& s : {sphere().surface, torus().surface}) {
    const double a32 = measure_surface(s, {.gauss_points = 32}).area_mm2;
    double prev = 1.0;
    for (int n : {2, 4, 8}) {
      const double e = rel(measure_surface(s, {.gauss_points = n}).area_mm2, a32);
      EXPECT_LT(e, prev) << n;
      prev = e;
      std::printf("area error, %d Gauss points: %.3g\n", n, e);
    }
    EXPECT_LT(prev, 1e-8);  // the default 8 (coarse, strongly curved patches here)
  }
}

// ---------------------------------------------------------------- (d) broken surfaces

TEST(MeasureBroken, MovedSideControlPointIsOneMismatchedEdge) {
  PatchSurface s = torus().surface;
  s.patches[5].cp[0][1].x() += 0.01;
  const SurfaceMeasures m = measure_surface(s);
  EXPECT_EQ(m.mismatched_edges, 1);
  EXPECT_EQ(m.open_sides, 0);
  EXPECT_FALSE(m.watertight);
  EXPECT_EQ(m.shared_edges, 96);
}

TEST(MeasureBroken, MovedCornerControlPointIsTwoMismatchedEdges) {
  PatchSurface s = torus().surface;
  s.patches[9].cp[3][3].z() -= 1e-9;
  const SurfaceMeasures m = measure_surface(s);
  EXPECT_EQ(m.mismatched_edges, 2);
  EXPECT_FALSE(m.watertight);
}

TEST(MeasureBroken, RemovedLinkIsTwoOpenSides) {
  PatchSurface s = torus().surface;
  const PatchSide l = s.adjacency[3][2];
  s.adjacency[3][2] = {};
  s.adjacency[l.patch][l.side] = {};
  const SurfaceMeasures m = measure_surface(s);
  EXPECT_EQ(m.open_sides, 2);
  EXPECT_EQ(m.asymmetric_sides, 0);
  EXPECT_EQ(m.shared_edges, 95);
  EXPECT_FALSE(m.watertight);
}

TEST(MeasureBroken, OneWayLinkIsAsymmetric) {
  PatchSurface s = torus().surface;
  s.adjacency[3][2] = {};  // the neighbour still points back at (3, 2)
  const SurfaceMeasures m = measure_surface(s);
  EXPECT_EQ(m.open_sides, 1);
  EXPECT_EQ(m.asymmetric_sides, 1);
  EXPECT_FALSE(m.watertight);
}

TEST(MeasureBroken, AsymmetricFlagsAndIndicesAreDetected) {
  const PatchSurface good = torus().surface;
  struct Case {
    const char* what;
    std::function<void(PatchSurface&)> edit;
    int asymmetric;
  };
  const std::vector<Case> cases = {
      {"reversed on one side only", [](PatchSurface& s) { s.adjacency[4][1].reversed = true; }, 2},
      {"cusp on one side only", [](PatchSurface& s) { s.adjacency[4][1].cusp = true; }, 2},
      {"wrong neighbour side", [](PatchSurface& s) { s.adjacency[4][1].side = 2; }, 1},
      {"neighbour out of range", [](PatchSurface& s) { s.adjacency[4][1].patch = 999; }, 1},
      {"side out of range", [](PatchSurface& s) { s.adjacency[4][1].side = 7; }, 1},
      {"link to itself",
       [](PatchSurface& s) {
         s.adjacency[4][1] = {4, 1, false, false};
       },
       1},
  };
  for (const Case& c : cases) {
    PatchSurface s = good;
    c.edit(s);
    const SurfaceMeasures m = measure_surface(s);
    // The victim's old neighbour now points at a side that does not point back.
    EXPECT_GE(m.asymmetric_sides, c.asymmetric) << c.what;
    EXPECT_FALSE(m.watertight) << c.what;
    EXPECT_EQ(check_link(s, 4, 1), LinkState::kAsymmetric) << c.what;
  }
  // Both directions flagged the same: symmetric again; cusp is fine, reversed now
  // contradicts the point order.
  PatchSurface s = good;
  const PatchSide l = s.adjacency[4][1];
  s.adjacency[4][1].cusp = s.adjacency[l.patch][l.side].cusp = true;
  EXPECT_TRUE(measure_surface(s).watertight);
  EXPECT_EQ(measure_surface(s).cusp_edges, 1);
  s.adjacency[4][1].reversed = s.adjacency[l.patch][l.side].reversed = true;
  EXPECT_EQ(measure_surface(s).mismatched_edges, 1);
  EXPECT_FALSE(measure_surface(s).watertight);
}

TEST(MeasureBroken, MissingAdjacencyMeansOpenSides) {
  PatchSurface s = test::make_cube(1.0, Vector3d::Zero());
  s.adjacency.pop_back();  // the last patch has no adjacency entry at all
  const SurfaceMeasures m = measure_surface(s);
  EXPECT_EQ(m.open_sides, 4);
  EXPECT_EQ(m.asymmetric_sides, 4);  // its four neighbours point at it
  EXPECT_FALSE(m.watertight);
}

TEST(MeasureEmpty, NoPatchesIsNotWatertight) {
  const SurfaceMeasures m = measure_surface(PatchSurface{});
  EXPECT_EQ(m.area_mm2, 0.0);
  EXPECT_EQ(m.volume_mm3, 0.0);
  EXPECT_FALSE(m.watertight);
}

// ---------------------------------------------------------------- invariance, orientation

TEST(MeasureInvariance, RigidMotionKeepsAreaAndVolume) {
  std::mt19937 rng(2024);
  for (const PatchSurface& s : {torus().surface, sphere().surface}) {
    const SurfaceMeasures m0 = measure_surface(s);
    for (int k = 0; k < 5; ++k) {
      const SurfaceMeasures m =
          measure_surface(test::transformed(s, test::random_motion(rng, 2000.0)));
      EXPECT_LT(rel(m.area_mm2, m0.area_mm2), 1e-11);
      EXPECT_LT(rel(m.volume_mm3, m0.volume_mm3), 1e-11);
      EXPECT_TRUE(m.watertight);
      EXPECT_LT(m.g1_max_deg, kSmoothDeg);
    }
  }
}

// A small box far from the origin (faces exactly on x, y, z = o and o + s, both
// representable, so the geometry is exact): terms of S . n about the origin would be
// ~1e5 times the result and cancel; about the bounding-box centre they do not.
TEST(MeasureInvariance, FarFromTheOriginKeepsFullPrecision) {
  const double s = 2.5, o = 3e5;
  const SurfaceMeasures m = measure_surface(test::make_cube(s, Vector3d(o, -o, o)));
  EXPECT_LT(rel(m.volume_mm3, s * s * s), 1e-13);
  EXPECT_LT(rel(m.area_mm2, 6 * s * s), 1e-13);
  EXPECT_TRUE(m.watertight);
}

TEST(MeasureOrientation, InwardSurfaceHasNegativeVolume) {
  for (const PatchSurface& s : {torus().surface, sphere().surface}) {
    const SurfaceMeasures out = measure_surface(s);
    PatchSurface in = s;
    for (auto& p : in.patches) test::flip_u(p);
    test::link_by_points(in);
    const SurfaceMeasures m = measure_surface(in);
    EXPECT_LT(rel(m.volume_mm3, -out.volume_mm3), kExact);
    EXPECT_LT(rel(m.area_mm2, out.area_mm2), kExact);
    EXPECT_TRUE(m.watertight);
    EXPECT_LT(m.g1_max_deg, kSmoothDeg);  // consistently inward is still smooth
  }
}

TEST(MeasureOrientation, OneFlippedPatchShowsInG1) {
  PatchSurface s = torus().surface;
  test::flip_u(s.patches[7]);
  test::link_by_points(s);
  const SurfaceMeasures m = measure_surface(s);
  EXPECT_TRUE(m.watertight);  // still closed, but its normals point the other way
  EXPECT_NEAR(m.g1_max_deg, 180.0, 1e-6);
}

// Patch domains turned by random multiples of 90 degrees: neighbours now meet with
// every side pairing and reversed links; the figures must not change.
TEST(MeasureReparametrised, TurnedPatchDomainsGiveTheSameFigures) {
  for (const PatchSurface& s : {torus().surface, sphere().surface}) {
    const SurfaceMeasures m0 = measure_surface(s);
    std::mt19937 rng(99);
    PatchSurface r = s;
    for (auto& p : r.patches) {
      for (int k = static_cast<int>(rng() % 4); k > 0; --k) test::rotate_domain(p);
    }
    test::link_by_points(r);
    int reversed = 0;
    for (const auto& a : r.adjacency) {
      for (const auto& l : a) reversed += l.reversed;
    }
    EXPECT_GT(reversed, 0);
    const SurfaceMeasures m = measure_surface(r);
    EXPECT_LT(rel(m.area_mm2, m0.area_mm2), kExact);
    EXPECT_LT(rel(m.volume_mm3, m0.volume_mm3), kExact);
    EXPECT_TRUE(m.watertight);
    EXPECT_EQ(m.shared_edges, m0.shared_edges);
    EXPECT_EQ(m.degenerate_sides, m0.degenerate_sides);
    EXPECT_LT(m.g1_max_deg, kSmoothDeg);
  }
}

// ---------------------------------------------------------------- segments

TEST(MeasureSegments, PerSegmentAreasMatchTheirPatches) {
  PatchSurface s = sphere().surface;
  for (std::size_t p = 0; p < s.patches.size(); ++p) {
    s.patches[p].segment = kAllSegments[p % kSegmentCount];
  }
  const SurfaceMeasures m = measure_surface(s);
  double sum = 0.0;
  for (Segment g : kAllSegments) {
    PatchSurface part;
    for (const Patch& p : s.patches) {
      if (p.segment == g) part.patches.push_back(p);
    }
    const double want = measure_surface(part).area_mm2;  // area needs no closure
    EXPECT_GT(want, 0.0);
    EXPECT_LT(rel(m.segment_area_mm2[index_of(g)], want), kExact) << to_string(g);
    sum += m.segment_area_mm2[index_of(g)];
  }
  EXPECT_LT(rel(sum, m.area_mm2), kExact);
}

// The lower and upper halves of the lumpy sphere as two segments: their volumes add up to
// the whole, and each equals an independent figure, the fine tessellation of its patches
// closed by a fan of triangles from the same apex (the mean of the corners of the join
// sides, the definition in measure.h) to the tessellated join curve.
TEST(MeasureSegments, SegmentVolumesCloseAtTheJoinsAndAddUp) {
  PatchSurface s = sphere().surface;
  const Vector3d centre(10, -20, 900);
  for (Patch& p : s.patches) {
    Vector3d mean = Vector3d::Zero();
    for (const auto& row : p.cp) {
      for (const auto& q : row) mean += q / 16.0;
    }
    p.segment = mean.z() < centre.z() ? Segment::kLeftLeg : Segment::kTorso;
  }
  const SurfaceMeasures m = measure_surface(s);
  ASSERT_TRUE(m.watertight);
  const double lower = m.segment_volume_mm3[index_of(Segment::kLeftLeg)];
  const double upper = m.segment_volume_mm3[index_of(Segment::kTorso)];
  EXPECT_GT(lower, 0.3 * m.volume_mm3);
  EXPECT_GT(upper, 0.3 * m.volume_mm3);
  EXPECT_LT(rel(lower + upper, m.volume_mm3), kExact);
  for (Segment g : kAllSegments) {
    if (g != Segment::kLeftLeg && g != Segment::kTorso) {
      EXPECT_EQ(m.segment_volume_mm3[index_of(g)], 0.0);
    }
  }

  Vector3d apex = Vector3d::Zero();
  int corners = 0;
  for (std::size_t p = 0; p < s.patches.size(); ++p) {
    for (int side = 0; side < 4; ++side) {
      const int q = s.adjacency[p][side].patch;
      if (q < 0 || s.patches[q].segment == s.patches[p].segment) continue;
      const auto pts = side_points(s.patches[p], side);
      apex += pts[0] + pts[3];
      corners += 2;
    }
  }
  apex /= corners;
  for (Segment g : {Segment::kLeftLeg, Segment::kTorso}) {
    // The part keeps its inner links; its join sides become open.
    PatchSurface part;
    std::vector<int> index(s.patches.size(), -1);
    for (std::size_t p = 0; p < s.patches.size(); ++p) {
      if (s.patches[p].segment != g) continue;
      index[p] = static_cast<int>(part.patches.size());
      part.patches.push_back(s.patches[p]);
    }
    for (std::size_t p = 0; p < s.patches.size(); ++p) {
      if (index[p] < 0) continue;
      auto sides = s.adjacency[p];
      for (PatchSide& l : sides) {
        if (l.patch >= 0 && index[l.patch] < 0) l = PatchSide{};
        if (l.patch >= 0) l.patch = index[l.patch];
      }
      part.adjacency.push_back(sides);
    }
    const Tessellation t = tessellate_uniform(part, 64);
    // Close every boundary edge (used by one triangle) with a triangle to the apex,
    // walked against the part's own triangle.
    std::map<std::pair<int, int>, int> edges;
    for (const auto& tri : t.mesh.triangles) {
      for (int e = 0; e < 3; ++e) ++edges[{tri[e], tri[(e + 1) % 3]}];
    }
    double six_vol = 0.0;
    const auto tet = [&](const Vector3d& a, const Vector3d& b, const Vector3d& c) {
      six_vol += (a - apex).dot((b - apex).cross(c - apex));
    };
    for (const auto& tri : t.mesh.triangles) {
      tet(t.mesh.vertices[tri[0]], t.mesh.vertices[tri[1]], t.mesh.vertices[tri[2]]);
    }
    int boundary = 0;
    for (const auto& [e, n] : edges) {
      if (edges.count({e.second, e.first}) == 0) ++boundary;  // tets with the apex vanish
    }
    EXPECT_GT(boundary, 0) << to_string(g);
    EXPECT_LT(rel(m.segment_volume_mm3[index_of(g)], six_vol / 6.0), kTessellated) << to_string(g);
  }
}

// Speed is measured by bench/bench_reconstruct (the measure stage per scan), not here.

}  // namespace
}  // namespace bodyskin
