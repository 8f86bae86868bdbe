// measure/coverage.h: the share of each segment's quads that the points measured, and the
// largest region they did not (issue 13 item 4: a front-only capture must be told from a
// complete sparse one).
#include "measure/coverage.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace bodyskin {
namespace {

constexpr double kPi = std::numbers::pi;

// An open cylinder of `rows` x `cols` quads (radius 150 mm, 600 mm tall), all `segment`,
// counter-clockwise seen from outside.
QuadMesh cylinder(int rows, int cols, Segment segment) {
  QuadMesh m;
  for (int i = 0; i <= rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      const double a = 2 * kPi * j / cols;
      m.vertices.emplace_back(150 * std::cos(a), 150 * std::sin(a), 600.0 * i / rows);
    }
  }
  const auto at = [&](int i, int j) { return i * cols + (j % cols); };
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      m.quads.push_back({at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i + 1, j)});
      m.quad_segment.push_back(segment);
    }
  }
  return m;
}

// Points on the cylinder, `spacing` mm apart around and along, where `keep(angle)`.
template <class Keep>
std::vector<Eigen::Vector3d> points_on(double spacing, Keep keep) {
  std::vector<Eigen::Vector3d> p;
  const int around = static_cast<int>(2 * kPi * 150 / spacing);
  for (double z = 0.5 * spacing; z < 600; z += spacing) {
    for (int k = 0; k < around; ++k) {
      const double a = 2 * kPi * (k + 0.5) / around;
      if (keep(a)) p.emplace_back(151 * std::cos(a), 151 * std::sin(a), z);
    }
  }
  return p;
}

TEST(Coverage, EveryQuadMeasuredIsCompleteWithNoMissingRegion) {
  const QuadMesh m = cylinder(24, 36, Segment::kTorso);
  const Coverage c = measure_coverage(m, points_on(10, [](double) { return true; }));
  const SegmentCoverage& t = c.segments[index_of(Segment::kTorso)];
  EXPECT_NEAR(c.fraction, 1.0, 1e-12);
  EXPECT_NEAR(t.fraction, 1.0, 1e-12);
  EXPECT_EQ(t.missing_regions, 0);
  EXPECT_TRUE(c.patches_without_data.empty());
  EXPECT_TRUE(coverage_warnings(c).empty());
  // The area is the quads' (a 36-gon prism: 0.995 of the cylinder's).
  EXPECT_NEAR(t.area_mm2, 36 * 2 * 150 * std::sin(kPi / 36) * 600, 1e-6 * t.area_mm2);
}

TEST(Coverage, FrontOnlyCaptureMissesHalfTheOutlineOverTheWholeHeight) {
  const QuadMesh m = cylinder(24, 36, Segment::kTorso);
  // Points on the half y < 0 only (angles pi .. 2 pi): columns 18-35 of the 36 (10 degrees
  // each) have data, and so do columns 17 and 0 beside them, their edges on the points'
  // first and last angles; columns 1-16 (10-170 degrees) none.
  const Coverage c = measure_coverage(m, points_on(10, [](double a) { return a > kPi; }));
  const SegmentCoverage& t = c.segments[index_of(Segment::kTorso)];
  EXPECT_NEAR(t.fraction, 20.0 / 36, 1e-9);
  EXPECT_EQ(t.missing_regions, 1);
  EXPECT_NEAR(t.largest_missing.degrees, 160, 1e-6);
  EXPECT_NEAR(t.largest_missing.height_mm, 600, 1e-9);
  EXPECT_EQ(t.largest_missing.patches, 16 * 24);
  EXPECT_NEAR(t.largest_missing.area_mm2, 16.0 / 36 * t.area_mm2, 1e-6 * t.area_mm2);
  EXPECT_EQ(static_cast<std::size_t>(t.largest_missing.patches), c.patches_without_data.size());
  const auto w = coverage_warnings(c);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("the torso misses a region of"), std::string::npos) << w[0];
}

TEST(Coverage, SparseButCompleteScanLeavesOnlySmallGaps) {
  // Rays 27 mm apart around (the default scan at the body), 5 mm slices; patches of
  // 26 x 25 mm: now and then a column of quads falls between two rays.
  const QuadMesh m = cylinder(24, 36, Segment::kLeftLeg);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Eigen::Vector3d> pts;
  for (double z = 2.5; z < 600; z += 5) {
    for (double a = u(rng) * 0.18; a < 2 * kPi; a += 27.0 / 150) {
      if (u(rng) < 0.8) pts.emplace_back(151 * std::cos(a), 151 * std::sin(a), z);
    }
  }
  const Coverage c = measure_coverage(m, pts);
  const SegmentCoverage& leg = c.segments[index_of(Segment::kLeftLeg)];
  EXPECT_GT(leg.fraction, 0.97);
  EXPECT_LT(leg.largest_missing.degrees, 30.0);
  EXPECT_TRUE(coverage_warnings(c).empty());
}

TEST(Coverage, PointsFarFromTheSurfaceMeasureNothing) {
  const QuadMesh m = cylinder(6, 12, Segment::kHead);
  std::vector<Eigen::Vector3d> far = {{0, 0, 300}, {400, 0, 300}};  // the axis; outside
  const Coverage c = measure_coverage(m, far, {.max_distance_mm = 15});
  EXPECT_EQ(c.patches_without_data.size(), m.quads.size());
  EXPECT_EQ(c.segments[index_of(Segment::kHead)].fraction, 0.0);
  // Not the torso or a leg: reported, not warned about.
  EXPECT_NEAR(c.segments[index_of(Segment::kHead)].largest_missing.degrees, 360, 31);
  EXPECT_TRUE(coverage_warnings(c).empty());
}

}  // namespace
}  // namespace bodyskin
