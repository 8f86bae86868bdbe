// The grid stage's deformed cylinder on analytic shapes: exact sections come back,
// capsule coordinates round-trip, occlusion gaps are filled, rows follow the profile.
#include "grid/cylinder_field.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

namespace bodyskin {
namespace {

constexpr double kPi = std::numbers::pi;

// Points on an elliptic cylinder x = a cos t, y = b sin t (about `c`), one ring every
// `step` mm, `per_ring` points, with Gaussian noise along the normal.
std::vector<Eigen::Vector3d> elliptic_cylinder(double a, double b, double z0, double z1,
                                               double step, int per_ring, double noise,
                                               const Eigen::Vector2d& c, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, noise);
  std::vector<Eigen::Vector3d> pts;
  for (double z = z0 + step / 2; z < z1; z += step) {
    for (int i = 0; i < per_ring; ++i) {
      const double t = 2 * kPi * (i + 0.5) / per_ring;
      Eigen::Vector2d p(a * std::cos(t), b * std::sin(t));
      const Eigen::Vector2d nrm = Eigen::Vector2d(b * std::cos(t), a * std::sin(t)).normalized();
      p += (noise > 0 ? n(rng) : 0.0) * nrm;
      pts.push_back(Eigen::Vector3d(c.x() + p.x(), c.y() + p.y(), z));
    }
  }
  return pts;
}

// Distance of an xy point from the ellipse (x/a)^2 + (y/b)^2 = 1, by dense sampling.
double ellipse_distance(const Eigen::Vector2d& p, double a, double b) {
  double best = 1e300;
  for (int i = 0; i < 20000; ++i) {
    const double t = 2 * kPi * i / 20000;
    best = std::min(best, (p - Eigen::Vector2d(a * std::cos(t), b * std::sin(t))).norm());
  }
  return best;
}

FieldOptions noiseless() {
  FieldOptions o;
  o.smooth_passes = 0;
  return o;
}

TEST(CylinderField, RoundCylinderComesBack) {
  std::mt19937 rng(42);
  const auto pts = elliptic_cylinder(80, 80, 0, 400, 5, 200, 0.0, {30, -20}, rng);
  auto f = CylinderField::build(pts, 0, 400, {}, noiseless(), "test");
  ASSERT_TRUE(f.ok()) << f.error().message;
  for (double z : {20.0, 200.0, 380.0}) {
    EXPECT_NEAR((f->centre(z).head<2>() - Eigen::Vector2d(30, -20)).norm(), 0.0, 0.5);
    for (int i = 0; i < 32; ++i) {
      const Eigen::Vector3d p = f->eval(i / 32.0, z);
      // Sector medians of exact points, interpolated linearly between 64 sectors: the
      // chord of a 5.6 degree sector on r = 80 lies within 0.1 mm of the arc.
      EXPECT_NEAR((p.head<2>() - Eigen::Vector2d(30, -20)).norm(), 80.0, 0.1) << i;
      EXPECT_EQ(p.z(), z);
    }
  }
  EXPECT_NEAR(f->perimeter(200), 2 * kPi * 80, 0.01 * 2 * kPi * 80);
}

TEST(CylinderField, WideAndLongSectionsUseACore) {
  // Wide along e (shoulders) and long along f (feet): both single-valued, on the ellipse.
  for (const auto& [a, b] : {std::pair{200.0, 60.0}, std::pair{50.0, 130.0}}) {
    std::mt19937 rng(42);
    const auto pts = elliptic_cylinder(a, b, 0, 200, 5, 400, 0.0, {0, 0}, rng);
    auto f = CylinderField::build(pts, 0, 200, {}, noiseless(), "test");
    ASSERT_TRUE(f.ok());
    for (int i = 0; i < 64; ++i) {
      const double sigma = (i + 0.5) / 64;
      const Eigen::Vector3d p = f->eval(sigma, 100);
      EXPECT_LT(ellipse_distance(p.head<2>(), a, b), 1.0) << a << " " << b << " sigma " << sigma;
      // sigma_of inverts eval.
      const double back = f->sigma_of(p);
      EXPECT_NEAR(std::remainder(back - sigma, 1.0), 0.0, 1e-6) << a << " " << b;
    }
  }
}

// Largest distance from the ellipse (x/a)^2 + (y/b)^2 = 1 to the closed polygon
// through `poly`: how much of the outline a grid row with those columns cuts off.
double polygon_gap(const std::vector<Eigen::Vector2d>& poly, double a, double b) {
  double worst = 0;
  for (int i = 0; i < 4000; ++i) {
    const double t = 2 * kPi * i / 4000;
    const Eigen::Vector2d e(a * std::cos(t), b * std::sin(t));
    double best = 1e300;
    for (std::size_t k = 0; k < poly.size(); ++k) {
      const Eigen::Vector2d &u = poly[k], &v = poly[(k + 1) % poly.size()];
      const double s = std::clamp((e - u).dot(v - u) / (v - u).squaredNorm(), 0.0, 1.0);
      best = std::min(best, (e - (u + s * (v - u))).norm());
    }
    worst = std::max(worst, best);
  }
  return worst;
}

TEST(CylinderField, ColumnsFollowTheTurningOnlyOnElongatedSections) {
  std::mt19937 rng(42);
  // Round: even steps of sigma, whatever the share.
  auto round = CylinderField::build(elliptic_cylinder(80, 80, 0, 200, 5, 300, 0.0, {0, 0}, rng), 0,
                                    200, {}, noiseless(), "test");
  ASSERT_TRUE(round.ok());
  const std::vector<double> even = round->column_sigmas(100, 22, 0.3, 0.65);
  for (int j = 0; j < 22; ++j) EXPECT_DOUBLE_EQ(even[j], 0.3 + j / 22.0);
  // A foot-like section, 260 x 90 mm: with a share of the columns on the turning, the
  // round ends are cut less, and by about as much as the sides.
  auto foot = CylinderField::build(elliptic_cylinder(45, 130, 0, 200, 5, 400, 0.0, {0, 0}, rng), 0,
                                   200, {}, noiseless(), "test");
  ASSERT_TRUE(foot.ok());
  const auto row = [&](double share) {
    const std::vector<double> sig = foot->column_sigmas(100, 22, 0.1, share);
    EXPECT_DOUBLE_EQ(sig[0], 0.1);
    for (int j = 1; j < 22; ++j) EXPECT_GT(sig[j], sig[j - 1]) << share << " " << j;
    EXPECT_LT(sig[21], 1.1);
    std::vector<Eigen::Vector2d> poly;
    for (double s : sig) poly.push_back(foot->eval(s, 100).head<2>());
    return polygon_gap(poly, 45, 130);
  };
  const double gap_even = row(0.0), gap_turning = row(0.65);
  EXPECT_LT(gap_turning, 0.5 * gap_even) << gap_even << " -> " << gap_turning;
}

TEST(CylinderField, SigmaRunsCounterClockwiseSeenFromAbove) {
  std::mt19937 rng(42);
  const auto pts = elliptic_cylinder(100, 70, 0, 200, 5, 300, 0.0, {0, 0}, rng);
  auto f = CylinderField::build(pts, 0, 200, {}, noiseless(), "test");
  ASSERT_TRUE(f.ok());
  double turning = 0;
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d p = f->eval(i / 100.0, 100), q = f->eval((i + 1) / 100.0, 100);
    turning += p.x() * q.y() - p.y() * q.x();
  }
  EXPECT_GT(turning, 0);
}

TEST(CylinderField, OcclusionGapIsFilledSmoothly) {
  std::mt19937 rng(42);
  auto pts = elliptic_cylinder(80, 80, 0, 300, 5, 200, 0.0, {0, 0}, rng);
  std::vector<Eigen::Vector3d> seen;
  for (const auto& p : pts) {
    if (std::atan2(p.y(), p.x()) > 0.3 && std::atan2(p.y(), p.x()) < 1.1)
      continue;  // a 46 degree gap
    seen.push_back(p);
  }
  auto f = CylinderField::build(seen, 0, 300, {}, noiseless(), "test");
  ASSERT_TRUE(f.ok());
  EXPECT_LT(f->filled_fraction(), 0.9);
  // Linear interpolation of the radius across the gap: on a circle, exact.
  const Eigen::Vector3d p = f->eval(0.7 / (2 * kPi), 150);
  EXPECT_NEAR(p.head<2>().norm(), 80.0, 0.2);
}

TEST(CylinderField, OutliersOfADenseScanSetNeitherFrameNorRadius) {
  // A dense scan keeps a share of its outliers (the cleaner removes ~97 %): here one in
  // 200 points, 5-40 mm off the skin at any angle, also in a 46 degree occlusion gap.
  // A 0.1 mm-slice scan of the sample body measured +6 % area and legs 3 % apart when
  // a slice's extents and a sector's radius took them in.
  std::mt19937 rng(7);
  auto pts = elliptic_cylinder(80, 80, 0, 300, 0.5, 400, 0.0, {0, 0}, rng);
  std::erase_if(pts, [](const Eigen::Vector3d& p) {
    const double t = std::atan2(p.y(), p.x());
    return t > 0.3 && t < 1.1;
  });
  std::uniform_real_distribution<double> angle(-kPi, kPi), off(5, 40), z(0, 300);
  const std::size_t outliers = pts.size() / 200;
  for (std::size_t i = 0; i < outliers; ++i) {
    const double t = angle(rng), r = 80 + off(rng);
    pts.push_back(Eigen::Vector3d(r * std::cos(t), r * std::sin(t), z(rng)));
  }
  auto f = CylinderField::build(pts, 0, 300, {}, noiseless(), "test");
  ASSERT_TRUE(f.ok()) << f.error().message;
  for (double zz : {52.5, 150.0, 247.5}) {
    EXPECT_NEAR(f->centre(zz).head<2>().norm(), 0.0, 0.5) << zz;
    for (int i = 0; i < 64; ++i) {
      const Eigen::Vector3d p = f->eval(i / 64.0, zz);
      EXPECT_NEAR(p.head<2>().norm(), 80.0, 0.5) << "z " << zz << " sigma " << i / 64.0;
    }
  }
}

TEST(CylinderField, NoiseIsMeasuredAndSetsTheSmoothing) {
  for (double noise : {0.5, 3.0}) {
    std::mt19937 rng(42);
    const auto pts = elliptic_cylinder(80, 80, 0, 300, 5, 300, noise, {0, 0}, rng);
    FieldOptions o;  // smoothing from the noise
    auto f = CylinderField::build(pts, 0, 300, {}, o, "test");
    ASSERT_TRUE(f.ok());
    // The sector spread is the noise, to within the sampling error of ~5 points per
    // sector over 60 slices (plus the circle's curvature across a sector: < 0.1 mm).
    EXPECT_NEAR(f->noise_mm(), noise, 0.25 * noise + 0.1) << noise;
    EXPECT_EQ(f->smooth_passes(), noise < 1.5 ? 0 : 1) << noise;
  }
}

TEST(CylinderField, RowsCrowdWhereTheOutlineChangesFast) {
  // Radius 100 up to z = 100, then 40 above: rows are needed at the step.
  std::mt19937 rng(42);
  auto lower = elliptic_cylinder(100, 100, 0, 100, 5, 200, 0.0, {0, 0}, rng);
  const auto upper = elliptic_cylinder(40, 40, 100, 300, 5, 200, 0.0, {0, 0}, rng);
  lower.insert(lower.end(), upper.begin(), upper.end());
  auto f = CylinderField::build(lower, 0, 300, {}, noiseless(), "test");
  ASSERT_TRUE(f.ok());
  const std::vector<double> rows = f->row_heights(0, 300, 25, 3);
  ASSERT_GE(rows.size(), 4u);
  EXPECT_EQ(rows.front(), 0);
  EXPECT_EQ(rows.back(), 300);
  int near_step = 0;
  for (double z : rows) near_step += std::abs(z - 100) < 6;
  // The 60 mm change of radius over one slice is two more patch lengths of profile.
  EXPECT_GE(near_step, 2);
  // A plain cylinder gets evenly spaced rows.
  std::mt19937 rng2(42);
  auto g = CylinderField::build(elliptic_cylinder(80, 80, 0, 300, 5, 200, 0.0, {0, 0}, rng2), 0,
                                300, {}, noiseless(), "test");
  ASSERT_TRUE(g.ok());
  const std::vector<double> even = g->row_heights(0, 300, 25, 3);
  EXPECT_EQ(even.size(), 13u);
  for (std::size_t i = 1; i < even.size(); ++i) EXPECT_NEAR(even[i] - even[i - 1], 25.0, 1.0);
}

TEST(CylinderField, TooFewSlicesIsAnError) {
  std::vector<Eigen::Vector3d> pts = {{0, 0, 1}, {1, 0, 1}, {0, 1, 1}};
  auto f = CylinderField::build(pts, 0, 100, {}, {}, "left_arm");
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.error().code, ExitCode::kReconstruct);
  EXPECT_NE(f.error().message.find("left_arm"), std::string::npos);
}

}  // namespace
}  // namespace bodyskin
