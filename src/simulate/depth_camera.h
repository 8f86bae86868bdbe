// A depth camera's capture of a body standing in a room: what a Kinect-style sensor, or
// the cloud KinectFusion fuses from one, writes. Each view is a pinhole camera (a depth
// image `width` x `height` over `fov_x_deg`) on a circle about the body's vertical axis
// at `distance_mm`, `camera_height_mm` above the floor, pitched down by `pitch_deg`;
// every pixel whose ray meets the body (or the room) gives a point, with Gaussian range
// noise that grows with the square of the depth (`noise_mm` at 1 m). The room is a wall
// `wall_behind_mm` behind the body (seen from the first view) and the floor.
//
// The points are written as such sensors write them: in the first camera's frame
// (x right, y down, z forward: up is -y), in metres, without intensity.
#pragma once

#include <cstddef>
#include <cstdint>

#include "core/point_cloud.h"
#include "core/tri_mesh.h"

namespace bodyskin {

struct DepthCameraOptions {
  int width = 320, height = 240;   // pixels of a depth image
  double fov_x_deg = 70.0;         // horizontal field of view (Kinect v2: 70 x 60 degrees)
  double distance_mm = 2200.0;     // camera to the body's vertical axis
  double camera_height_mm = 1000;  // above the floor
  double pitch_deg = 0;            // tilted down (+) or up
  int views = 1;                   // evenly spaced about the body; 1: the front only
  double noise_mm = 1.0;           // range sigma at 1 m depth
  bool room = true;                // a wall behind the body and the floor under it
  double wall_behind_mm = 1200;    // the wall's distance behind the body's axis
  std::uint64_t seed = 1;
};

struct DepthCapture {
  PointCloud cloud;             // first camera's frame, metres
  std::size_t body_points = 0;  // of them, on the body
  std::size_t room_points = 0;  // on the wall and the floor
};

// `body`: mm, Z up, standing on z = 0 about the vertical axis through x = y = 0, facing
// -y (the first view looks at its front).
DepthCapture simulate_depth_capture(const TriMesh& body, const DepthCameraOptions& options);

}  // namespace bodyskin
