// Legs brought together (simulate/pose.h): the bundled bodies stand with their thighs
// 30-35 mm apart; the posed mesh must reach the gap asked for, stay closed, and keep its
// crotch where the gap tops out.
#include "simulate/pose.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace bodyskin
