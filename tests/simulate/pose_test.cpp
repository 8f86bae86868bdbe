// Legs brought together (simulate/pose.h): the bundled bodies stand with their thighs
// 30-35 mm apart; the posed mesh must reach the gap asked for, stay closed, and keep its
// crotch where the gap tops out.
#include "simulate/pose.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "sample/surface_sample.h"
#include "standing_body.h"

namespace bodyskin {
namespace {

TEST(PoseLegs, TheBundledBodyToATwelveMillimetreThighGap) {
  TriMesh mesh = test::standing_body("mh_body_neutral.obj");
  ASSERT_FALSE(mesh.vertices.empty());
  const auto before = measure_legs(mesh);
  ASSERT_TRUE(before.ok()) << before.error().message;
  RecordProperty("gap_before_mm", std::to_string(before->gap_mm));
  RecordProperty("crotch_before_mm", std::to_string(before->crotch_z_mm));
  // The MakeHuman A-pose: legs well apart, the crotch near 47 % of the 1659 mm.
  EXPECT_GT(before->gap_mm, 30.0);
  EXPECT_NEAR(before->crotch_z_mm / 1659.0, 0.47, 0.03);
  const double area0 = mesh_area(mesh), volume0 = mesh_volume(mesh);

  const auto posed = pose_legs(mesh, 12.0);
  ASSERT_TRUE(posed.ok()) << posed.error().message;
  EXPECT_NEAR(posed->gap_mm, 12.0, 0.5);
  // Measured again from the posed mesh, not from the shift that was solved for.
  const auto again = measure_legs(mesh);
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_NEAR(again->gap_mm, posed->gap_mm, 1e-9);
  // The thighs now meet a little lower than before (where the 12 mm gap closes), not at
  // the knees: within the 60 mm the shift fades over.
  EXPECT_LE(again->crotch_z_mm, before->crotch_z_mm + 1);
  EXPECT_GT(again->crotch_z_mm, before->crotch_z_mm - 60);
  EXPECT_GT(again->gap_z_mm, 0.2 * 1659);  // the narrowest place is above the ankles
  RecordProperty("crotch_after_mm", std::to_string(again->crotch_z_mm));
  RecordProperty("gap_z_mm", std::to_string(again->gap_z_mm));
  // The same triangles, still closed; the legs moved sideways change area and volume
  // little (the squeeze near the mid-plane).
  EXPECT_TRUE(surface_edges(mesh.triangles).closed());
  EXPECT_NEAR(mesh_area(mesh) / area0, 1.0, 0.01);
  EXPECT_NEAR(mesh_volume(mesh) / volume0, 1.0, 0.01);
}

TEST(PoseLegs, LegsThatAreNotApartOrNoGapAreErrors) {
  TriMesh mesh = test::standing_body("mh_body_neutral.obj");
  EXPECT_EQ(pose_legs(mesh, 0).error().code, ExitCode::kUsage);
  // Only closer: the legs are ~35 mm apart.
  const auto wider = pose_legs(mesh, 80);
  ASSERT_FALSE(wider.ok());
  EXPECT_EQ(wider.error().code, ExitCode::kUsage);
  EXPECT_NE(wider.error().message.find("apart already"), std::string::npos)
      << wider.error().message;
  // Lying on its back: nothing stands on two legs.
  TriMesh lying = mesh;
  for (auto& v : lying.vertices) v = Eigen::Vector3d(v.x(), v.z(), v.y() + 200);
  const TriMesh copy = lying;
  const auto r = pose_legs(lying, 12.0);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ExitCode::kInput);
  EXPECT_NE(r.error().message.find("pose: "), std::string::npos) << r.error().message;
  EXPECT_EQ(lying.vertices, copy.vertices);  // left as it was
}

// The arms turned in about the shoulders: only vertices out from the shoulders and below 82 %
// of the height move, never the hips (the raw body's reach past the shoulders' x at 45 % of
// the height: a band of heights swung them out into spikes), the hands come closer to the
// torso (in) or rise (out), and no edge stretches much where the turn fades in (the surface
// does not tear).
class SwingArms : public ::testing::TestWithParam<const char*> {};
TEST_P(SwingArms, TurnsTheArmsAboutTheShoulders) {
  const TriMesh mesh = test::standing_body(GetParam());
  ASSERT_FALSE(mesh.vertices.empty());
  const double top = bounds_of(mesh.vertices).max.z();
  const auto hand = [&](const TriMesh& m) {  // the left hand's lowest vertex
    Eigen::Vector3d low(0, 0, 1e300);
    for (const auto& v : m.vertices) {
      if (v.x() > 0.15 * top && v.z() > 0.2 * top && v.z() < low.z()) low = v;
    }
    return low;
  };
  const auto hip = [&](const Eigen::Vector3d& v) {
    return std::abs(v.x()) < 0.15 * top && v.z() < 0.55 * top;
  };
  TriMesh in = mesh;
  swing_arms(in, 28);
  std::size_t moved = 0;
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Eigen::Vector3d& v = mesh.vertices[i];
    const bool may = std::abs(v.x()) >= kShoulderXShare * top && v.z() <= kArmHighShare * top;
    if (!may || hip(v)) {
      EXPECT_EQ(in.vertices[i], v) << i;
    }
    moved += (in.vertices[i] - v).norm() > 1;
  }
  EXPECT_GT(moved, 500u);
  EXPECT_LT(hand(in).x(), hand(mesh).x() - 50);  // closer to the torso
  TriMesh out = mesh;
  swing_arms(out, -50);
  EXPECT_GT(hand(out).z(), hand(mesh).z() + 200);  // raised
  const auto stretch = [&](const TriMesh& posed) {
    double most = 0;
    for (const auto& t : mesh.triangles) {
      for (int e = 0; e < 3; ++e) {
        const int a = t[e], b = t[(e + 1) % 3];
        const double before = (mesh.vertices[a] - mesh.vertices[b]).norm();
        most = std::max(most, (posed.vertices[a] - posed.vertices[b]).norm() / before);
      }
    }
    return most;
  };
  RecordProperty("arm_edge_stretch_in", std::to_string(stretch(in)));  // measured 1.44
  EXPECT_LT(stretch(in), 1.5);
  // Raised by 50 degrees, the fade over kArmBlendMm stretches the armpit's edges (120 mm below
  // the pivot) by about 120 mm x 0.87 rad / 40 mm = 2.6: a skin that stretches, as it does.
  // Measured 2.53 (neutral), 2.81 (raw); the raw body's hips swung out made edges 9x longer.
  RecordProperty("arm_edge_stretch_out", std::to_string(stretch(out)));
  EXPECT_LT(stretch(out), 3.0);
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    if (hip(mesh.vertices[i])) {
      EXPECT_EQ(out.vertices[i], mesh.vertices[i]) << i;
    }
  }
}
INSTANTIATE_TEST_SUITE_P(Bodies, SwingArms,
                         ::testing::Values("mh_body_neutral.obj", "mh_body_raw.obj"));

}  // namespace
}  // namespace bodyskin
