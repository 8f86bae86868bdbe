// The grid stage over a whole body: the six tubes cut where the join meets them, each
// field inside its data, and the errors of a body the stage cannot grid.
#include "grid/body_fields.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "synthetic_body.h"

namespace bodyskin {
namespace {

using test::synthetic_body;

TEST(BodyFields, EachTubeReachesOneSlicePastItsJoin) {
  const auto b = synthetic_body();
  const GridOptions o;
  const auto f = build_fields(b.body, b.seg, o);
  ASSERT_TRUE(f.ok()) << f.error().message;
  const double half = o.field.slice_mm;
  EXPECT_EQ(f->z_crotch, test::kSynthCrotch);
  EXPECT_EQ(f->z_armpit, test::kSynthArmpit);
  EXPECT_EQ(f->z_top, test::kSynthTop);
  EXPECT_FALSE(f->arms_held_out);
  for (Segment s : {Segment::kLeftLeg, Segment::kRightLeg})
    EXPECT_DOUBLE_EQ(f->of(s).z1(), test::kSynthCrotch + half) << to_string(s);
  EXPECT_DOUBLE_EQ(f->of(Segment::kTorso).z0(), test::kSynthCrotch - half);
  EXPECT_DOUBLE_EQ(f->of(Segment::kTorso).z1(), test::kSynthArmpit + half);
  for (Segment s : {Segment::kLeftArm, Segment::kRightArm})
    EXPECT_DOUBLE_EQ(f->of(s).z1(), test::kSynthArmpit + half) << to_string(s);
  EXPECT_DOUBLE_EQ(f->of(Segment::kHead).z0(), test::kSynthArmpit - half);
  EXPECT_DOUBLE_EQ(f->of(Segment::kHead).z1(), test::kSynthTop);
  // Arms down, each arm's tube runs along -Z and meets the body at the armpits' height.
  EXPECT_EQ(f->left_arm.segment, Segment::kLeftArm);
  EXPECT_EQ(f->right_arm.segment, Segment::kRightArm);
  EXPECT_EQ(f->left_arm.top, test::kSynthArmpit);
  EXPECT_EQ(f->right_arm.top, test::kSynthArmpit);
}

TEST(BodyFields, TheFieldsAreTheTubesSections) {
  const auto b = synthetic_body();
  const auto f = build_fields(b.body, b.seg);
  ASSERT_TRUE(f.ok()) << f.error().message;
  const double leg = 2 * std::numbers::pi * test::kSynthLegRadius;
  EXPECT_NEAR(f->of(Segment::kLeftLeg).perimeter(400), leg, 0.02 * leg);
  EXPECT_NEAR(f->of(Segment::kRightLeg).perimeter(400), leg, 0.02 * leg);
  const double a = test::kSynthTorsoA, c = test::kSynthTorsoB;
  const double torso = std::numbers::pi * (3 * (a + c) - std::sqrt((3 * a + c) * (a + 3 * c)));
  EXPECT_NEAR(f->of(Segment::kTorso).perimeter(1050), torso, 0.02 * torso);
  const double arm = 2 * std::numbers::pi * 40;
  EXPECT_NEAR(f->of(Segment::kLeftArm).perimeter(1000), arm, 0.03 * arm);
  EXPECT_NEAR(f->of(Segment::kHead).perimeter(1600), 2 * std::numbers::pi * 80,
              0.02 * 2 * std::numbers::pi * 80);
  // The left arm's tube is on the subject's left (+X here).
  EXPECT_GT(f->of(Segment::kLeftArm).centre(1000).x(), 200);
  EXPECT_LT(f->of(Segment::kRightArm).centre(1000).x(), -200);
}

// Points the segmentation left on the wrong side of a join's plane go to the tube the join
// gives them: the torso's points labelled head below the armpits and leg above the crotch
// are the torso's (without them its lowest and highest slices would have no data).
TEST(BodyFields, PointsAcrossAJoinsPlaneGoToTheTubeOnTheirSide) {
  auto b = synthetic_body();
  const auto whole = build_fields(b.body, b.seg);
  ASSERT_TRUE(whole.ok()) << whole.error().message;
  for (std::size_t i = 0; i < b.body.size(); ++i) {
    if (b.seg.label[i] != Segment::kTorso) continue;
    const double z = b.body.positions[i].z();
    if (z < test::kSynthCrotch + 50)
      b.seg.label[i] = b.body.positions[i].x() > 0 ? Segment::kLeftLeg : Segment::kRightLeg;
    if (z > test::kSynthArmpit - 50) b.seg.label[i] = Segment::kHead;
  }
  const auto moved = build_fields(b.body, b.seg);
  ASSERT_TRUE(moved.ok()) << moved.error().message;
  EXPECT_EQ(moved->of(Segment::kTorso).filled_fraction(),
            whole->of(Segment::kTorso).filled_fraction());
  EXPECT_NEAR(moved->of(Segment::kTorso).perimeter(test::kSynthCrotch + 20),
              whole->of(Segment::kTorso).perimeter(test::kSynthCrotch + 20), 1e-9);
  EXPECT_DOUBLE_EQ(moved->of(Segment::kLeftLeg).z1(), whole->of(Segment::kLeftLeg).z1());
}

TEST(BodyFields, LandmarksOutOfOrderAreAGridError) {
  auto b = synthetic_body();
  b.seg.landmarks.crotch.z() = 1400;  // above the armpits
  const auto f = build_fields(b.body, b.seg);
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.error().code, ExitCode::kReconstruct);
  EXPECT_EQ(f.error().message.rfind("grid: the crotch, armpits and top of the head", 0), 0u)
      << f.error().message;
}

TEST(BodyFields, ATubeWithoutPointsIsAnErrorNamingIt) {
  auto b = synthetic_body();
  PointCloud kept;
  std::vector<Segment> labels;
  for (std::size_t i = 0; i < b.body.size(); ++i) {
    if (b.seg.label[i] == Segment::kLeftArm) continue;
    kept.positions.push_back(b.body.positions[i]);
    labels.push_back(b.seg.label[i]);
  }
  b.body = kept;
  b.seg.label = labels;
  const auto f = build_fields(b.body, b.seg);
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.error().code, ExitCode::kReconstruct);
  EXPECT_NE(f.error().message.find("left_arm"), std::string::npos) << f.error().message;
}

}  // namespace
}  // namespace bodyskin
