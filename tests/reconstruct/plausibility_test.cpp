// The plausibility checks (reconstruct/plausibility.h) on figures: the cases of issue 11
// that came out wrong with exit 0 give warnings, the ground-truth bodies none. (That the
// reconstructed bodies give none either is checked on every reconstruction of
// reconstruct_test.cpp, expect_sound.)
#include "reconstruct/plausibility.h"

#include <gtest/gtest.h>

#include <string>

namespace bodyskin {
namespace {

PlausibilityFigures figures(double height_mm, double area_m2, double volume_m3) {
  PlausibilityFigures f;
  f.height_mm = height_mm;
  f.area_mm2 = area_m2 * 1e6;
  f.volume_mm3 = volume_m3 * 1e9;
  return f;
}

bool says(const std::vector<std::string>& w, const std::string& needle) {
  for (const std::string& s : w) {
    if (s.find(needle) != std::string::npos) return true;
  }
  return false;
}

TEST(Plausibility, TheGroundTruthBodiesPass) {
  // tests/data/bodies/README.md: height, area, volume.
  EXPECT_TRUE(plausibility_warnings(figures(1666, 1.6138, 0.05490)).empty());
  EXPECT_TRUE(plausibility_warnings(figures(1659, 1.6125, 0.05491)).empty());
  EXPECT_TRUE(plausibility_warnings(figures(1590, 1.4647, 0.04797)).empty());
  EXPECT_TRUE(plausibility_warnings(figures(1730, 1.7949, 0.06332)).empty());
  // A newborn (0.5 m, 3.5 kg: Mosteller's 0.22 m2).
  EXPECT_TRUE(plausibility_warnings(figures(500, 0.22, 0.0035)).empty());
  // The neutral body scaled to 1.0 and 2.5 m (area x s^2, volume x s^3). (Scaled to 0.5 m
  // it is thinner than any newborn, 0.15 m2, and is flagged: the envelope follows human
  // proportions, which change with size.)
  for (double h : {1000.0, 2500.0}) {
    const double s = h / 1659;
    EXPECT_TRUE(plausibility_warnings(figures(h, 1.6125 * s * s, 0.05491 * s * s * s)).empty())
        << h;
  }
}

TEST(Plausibility, BoothWallsInTheSurfaceAreCaught) {
  // Issue 11, case 9: a 2.3 m body cut at 2.1 m with the booth's walls merged into it.
  const auto w = plausibility_warnings(figures(2100, 13.78, 0.513));
  EXPECT_TRUE(says(w, "area 13.780 m2 is outside")) << testing::PrintToString(w);
  EXPECT_TRUE(says(w, "volume 0.5130 m3 is outside")) << testing::PrintToString(w);
  // Not watertight: the volume (0) is not checked, the area still is.
  const auto open = plausibility_warnings(figures(2100, 13.78, 0));
  EXPECT_EQ(open.size(), 1u) << testing::PrintToString(open);
}

TEST(Plausibility, HeightsOutsideHalfToTwoAndAHalfMetres) {
  EXPECT_TRUE(says(plausibility_warnings(figures(2600, 3.3, 0.15)), "height 2.60 m is outside"));
  EXPECT_TRUE(says(plausibility_warnings(figures(400, 0.15, 0.003)), "height 0.40 m is outside"));
  // Millimetres read as metres: 1.7 mm tall.
  EXPECT_TRUE(says(plausibility_warnings(figures(1.7, 1.6e-6, 5.5e-11)), "height 0.00 m"));
}

TEST(Plausibility, LimbsThatDifferTooMuch) {
  PlausibilityFigures f = figures(1659, 1.6125, 0.05491);
  f.segment_area_mm2[index_of(Segment::kLeftLeg)] = 0.390e6;  // issue 11, case 8
  f.segment_area_mm2[index_of(Segment::kRightLeg)] = 0.318e6;
  f.segment_area_mm2[index_of(Segment::kLeftArm)] = 0.100e6;
  f.segment_area_mm2[index_of(Segment::kRightArm)] = 0.104e6;
  const auto w = plausibility_warnings(f);
  ASSERT_EQ(w.size(), 1u) << testing::PrintToString(w);
  EXPECT_TRUE(says(w, "the legs differ: left 0.390 m2, right 0.318 m2 (x1.23")) << w[0];
  f.segment_area_mm2[index_of(Segment::kRightArm)] = 0.130e6;
  EXPECT_TRUE(says(plausibility_warnings(f), "the arms differ"));
}

}  // namespace
}  // namespace bodyskin
