#include "core/axes.h"

#include <gtest/gtest.h>

#include <random>

namespace bodyskin {
namespace {

// A stand-in body: points filling a box `height` tall along `up_axis`, 0.4 of
// that wide and 0.15 deep, in some unit.
std::vector<Eigen::Vector3d> box_body(double height, int up_axis, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3d> pts(20000);
  for (auto& p : pts) {
    Eigen::Vector3d q(u(rng) * 0.4 * height, u(rng) * 0.15 * height, u(rng) * height);
    p = up_axis == 2 ? q : Eigen::Vector3d(q.x(), q.z(), q.y());
  }
  return pts;
}

TEST(Axes, DetectsMetresYUp) {
  std::mt19937 rng(42);
  auto pts = box_body(1.7, 1, rng);
  auto d = decide_axes(pts, Units::kAuto, UpAxis::kAuto);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->units, Units::kMetres);
  EXPECT_EQ(d->up, UpAxis::kY);
  EXPECT_TRUE(d->units_detected);
  EXPECT_TRUE(d->up_detected);
}

TEST(Axes, DetectsEachUnitFromHeight) {
  std::mt19937 rng(42);
  const std::pair<double, Units> cases[] = {
      {1700, Units::kMillimetres}, {170, Units::kCentimetres}, {1.7, Units::kMetres},
      {1000, Units::kMillimetres}, {2.0, Units::kMetres},      {60, Units::kCentimetres}};
  for (const auto& [h, u] : cases) {
    auto pts = box_body(h, 2, rng);
    auto d = decide_axes(pts, Units::kAuto, UpAxis::kAuto);
    ASSERT_TRUE(d.ok()) << h;
    EXPECT_EQ(d->units, u) << h;
    EXPECT_EQ(d->up, UpAxis::kZ) << h;
  }
}

// A 2.5 m body scanned with booth headroom (the simulator leaves 100 mm) is 2.6 m
// tall: still detected in each unit, and told apart from the neighbouring units.
TEST(Axes, ScanOfATallBodyWithHeadroomIsDetected) {
  std::mt19937 rng(42);
  const std::pair<double, Units> cases[] = {
      {2600, Units::kMillimetres}, {260, Units::kCentimetres}, {2.6, Units::kMetres},
      {2950, Units::kMillimetres}, {295, Units::kCentimetres}, {2.95, Units::kMetres},
      {510, Units::kMillimetres},  {51, Units::kCentimetres},  {0.51, Units::kMetres}};
  for (const auto& [h, u] : cases) {
    // box_body's extent is a little under h (quantiles): scale it to h (near, not at,
    // the ends of the range).
    auto pts = box_body(h, 2, rng);
    const double e = robust_extent(pts, 2);
    for (auto& p : pts) p *= h / e;
    auto d = decide_axes(pts, Units::kAuto, UpAxis::kZ);
    ASSERT_TRUE(d.ok()) << h;
    EXPECT_EQ(d->units, u) << h;
  }
}

TEST(Axes, ExtentRangesOfTheUnitsDoNotOverlap) {
  // Each extent in mm fits at most one unit: mm, cm and m are 10x apart.
  static_assert(kMaxScanExtentMm < 10.0 * kMinScanExtentMm);
  EXPECT_GE(kMaxScanExtentMm, kMaxBodyHeightMm + 100.0);  // the simulator's headroom
  EXPECT_EQ(kMinScanExtentMm, kMinBodyHeightMm);
  std::mt19937 rng(42);
  for (double h : {3.2, 32.0, 320.0, 3200.0, 0.45, 4.5, 45.0, 450.0}) {
    auto pts = box_body(h, 2, rng);
    const double e = robust_extent(pts, 2);
    for (auto& p : pts) p *= h / e;
    EXPECT_FALSE(decide_axes(pts, Units::kAuto, UpAxis::kZ).ok()) << h;
  }
}

TEST(Axes, RobustToAFewStrayPoints) {
  std::mt19937 rng(42);
  auto pts = box_body(1.7, 2, rng);
  pts[0] = Eigen::Vector3d(0, 0, 50.0);  // one outlier 50 m up must not make it "cm"
  auto d = decide_axes(pts, Units::kAuto, UpAxis::kAuto);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->units, Units::kMetres);
}

TEST(Axes, GivenChoicesAreKept) {
  std::mt19937 rng(42);
  auto pts = box_body(1.7, 2, rng);
  auto d = decide_axes(pts, Units::kCentimetres, UpAxis::kY);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->units, Units::kCentimetres);
  EXPECT_EQ(d->up, UpAxis::kY);
  EXPECT_FALSE(d->units_detected);
  EXPECT_FALSE(d->up_detected);
}

TEST(Axes, NoUnitFitsIsAnError) {
  std::mt19937 rng(42);
  auto pts = box_body(10.0, 2, rng);  // 10 m, 10 cm or 10 mm tall: no standing body
  auto d = decide_axes(pts, Units::kAuto, UpAxis::kZ);
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().code, ExitCode::kInput);
  EXPECT_NE(d.error().message.find("cannot tell the units"), std::string::npos);
  EXPECT_NE(d.error().message.find("--units"), std::string::npos);
}

TEST(Axes, EmptyIsAnError) {
  std::vector<Eigen::Vector3d> none;
  auto d = decide_axes(none, Units::kAuto, UpAxis::kAuto);
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().code, ExitCode::kInput);
}

TEST(Axes, YUpBecomesZUpByAProperRotation) {
  std::vector<Eigen::Vector3d> pts = {{1, 2, 3}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  AxesDecision d;
  d.units = Units::kMetres;
  d.up = UpAxis::kY;
  apply_axes(pts, d);
  EXPECT_EQ(pts[0], Eigen::Vector3d(1000, -3000, 2000));
  // Handedness: x' cross y' == z' for the images of the unit axes.
  const Eigen::Vector3d x = pts[2], y = pts[3], z = pts[4];
  EXPECT_NEAR((x.cross(y) - z * 1000.0).norm(), 0.0, 1e-9);
  EXPECT_EQ(pts[3], Eigen::Vector3d(0, 0, 1000));  // old up (y) is new up (z)
}

TEST(Axes, ParseAndPrint) {
  EXPECT_EQ(parse_units("cm"), Units::kCentimetres);
  EXPECT_EQ(parse_units("inch"), std::nullopt);
  EXPECT_EQ(parse_up_axis("Y"), UpAxis::kY);
  EXPECT_STREQ(to_string(Units::kMetres), "m");
  EXPECT_STREQ(to_string(UpAxis::kZ), "z");
  EXPECT_EQ(millimetres_per_unit(Units::kCentimetres), 10.0);
}

}  // namespace
}  // namespace bodyskin
