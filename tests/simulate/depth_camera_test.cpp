// The depth-camera capture (simulate/depth_camera.h), and what core/axes.h makes of it:
// issue 13 item 5, a raw depth frame with the room behind must not be taken with its
// depth axis, or upside down, as up.
#include "simulate/depth_camera.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "core/axes.h"
#include "io/mesh_reader.h"
#include "simulate/placement.h"
#include "standing_body.h"

namespace bodyskin {
namespace {

// The bundled neutral body, mm, Z up, standing on the floor about the axis.
const TriMesh& body() {
  static const TriMesh mesh = test::standing_body("mh_body_neutral.obj");
  return mesh;
}

double body_height_mm() {
  double top = 0;
  for (const auto& v : body().vertices) top = std::max(top, v.z());
  return top;
}

TEST(DepthCamera, FrontViewSeesTheBodysFrontAndTheRoomInTheCamerasFrame) {
  ASSERT_FALSE(body().vertices.empty());
  const DepthCapture cap = simulate_depth_capture(body(), {});
  ASSERT_EQ(cap.cloud.size(), cap.body_points + cap.room_points);
  EXPECT_GT(cap.body_points, 3000u);
  EXPECT_GT(cap.room_points, cap.body_points);
  EXPECT_FALSE(cap.cloud.has_intensity());
  // Metres; x right, y down, z forward from a camera 2.2 m in front of the body's axis,
  // 1 m above the floor: the floor is at y = +1, the wall 3.4 m deep.
  double max_y = -1e9, max_z = -1e9;
  for (const auto& p : cap.cloud.positions) {
    max_y = std::max(max_y, p.y());
    max_z = std::max(max_z, p.z());
  }
  EXPECT_NEAR(max_y, 1.0, 0.02);
  EXPECT_NEAR(max_z, 3.4, 0.05);
}

TEST(DepthCamera, FusedViewsAllAroundAreInTheFirstCamerasFrame) {
  DepthCameraOptions o;
  o.views = 4;
  o.room = false;
  o.noise_mm = 0;
  const DepthCapture cap = simulate_depth_capture(body(), o);
  EXPECT_EQ(cap.room_points, 0u);
  // Back in the body's frame (mm, Z up), every point lies on the body: within its bounds.
  const Bounds b = bounds_of(body().vertices);
  for (const auto& p : cap.cloud.positions) {
    const Eigen::Vector3d w(p.x() * 1000, p.z() * 1000 - o.distance_mm,
                            o.camera_height_mm - p.y() * 1000);
    ASSERT_GE(w.z(), b.min.z() - 1);
    ASSERT_LE(w.z(), b.max.z() + 1);
    ASSERT_GE(w.x(), b.min.x() - 1);
    ASSERT_LE(w.x(), b.max.x() + 1);
    ASSERT_GE(w.y(), b.min.y() - 1);
    ASSERT_LE(w.y(), b.max.y() + 1);
  }
}

// Before: "the taller of y and z" of the whole frame took +y (the wall spans more of
// y than the floor does of z): the body upside down.
TEST(Axes, DepthFrameWithTheRoomIsMinusYUpInMetres) {
  for (const int views : {1, 4}) {
    SCOPED_TRACE(views);
    DepthCameraOptions o;
    o.views = views;
    const DepthCapture cap = simulate_depth_capture(body(), o);
    const auto d = decide_axes(cap.cloud.positions, Units::kAuto, UpAxis::kAuto);
    ASSERT_TRUE(d.ok()) << d.error().message;
    EXPECT_EQ(d->up, UpAxis::kMinusY) << d->describe();
    EXPECT_EQ(d->units, Units::kMetres) << d->describe();
    EXPECT_TRUE(d->floor_found);
    EXPECT_GE(d->planes, 2);  // the wall and the floor
    EXPECT_LT(d->floor_tilt_deg, 1.0);
    // The body's own height (the wall and floor set aside), not the room's.
    EXPECT_NEAR(d->height_in_units * 1000, body_height_mm(), 0.05 * body_height_mm());
  }
}

TEST(Axes, CameraPitchedTooFarAsksForTheUpAxis) {
  DepthCameraOptions o;
  o.pitch_deg = 8;  // within kMaxFloorTiltDeg: up is -y, the tilt said
  auto d =
      decide_axes(simulate_depth_capture(body(), o).cloud.positions, Units::kAuto, UpAxis::kAuto);
  ASSERT_TRUE(d.ok()) << d.error().message;
  EXPECT_EQ(d->up, UpAxis::kMinusY);
  EXPECT_NEAR(d->floor_tilt_deg, 8.0, 1.0);
  o.pitch_deg = 25;
  d = decide_axes(simulate_depth_capture(body(), o).cloud.positions, Units::kAuto, UpAxis::kAuto);
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().code, ExitCode::kInput);
  EXPECT_NE(d.error().message.find("tilted 25 deg from the"), std::string::npos)
      << d.error().message;
  EXPECT_NE(d.error().message.find("--up"), std::string::npos) << d.error().message;
  // Given, the axis is taken as it is.
  EXPECT_TRUE(decide_axes(simulate_depth_capture(body(), o).cloud.positions, Units::kMetres,
                          UpAxis::kMinusY)
                  .ok());
}

TEST(Axes, MinusAxesAreProperRotationsToZUp) {
  for (const auto& [up, head] : {std::pair{UpAxis::kMinusY, Eigen::Vector3d(0, -1, 0)},
                                 std::pair{UpAxis::kMinusZ, Eigen::Vector3d(0, 0, -1)},
                                 std::pair{UpAxis::kY, Eigen::Vector3d(0, 1, 0)}}) {
    std::vector<Eigen::Vector3d> p = {head, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                      Eigen::Vector3d::UnitZ()};
    AxesDecision d;
    d.up = up;
    apply_axes(p, d);
    EXPECT_TRUE(p[0].isApprox(Eigen::Vector3d::UnitZ())) << to_string(up);
    EXPECT_NEAR(p[1].cross(p[2]).dot(p[3]), 1.0, 1e-12) << to_string(up);  // right-handed
    EXPECT_EQ(parse_up_axis(to_string(up)), up);
  }
}

}  // namespace
}  // namespace bodyskin
