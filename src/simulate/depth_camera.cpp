#include "simulate/depth_camera.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

namespace bodyskin {

namespace {

constexpr double kNearMm = 100.0;  // nothing closer to a camera is imaged
constexpr double kTileMm = 250.0;  // the room's planes are imaged in tiles this wide

struct Camera {
  Eigen::Matrix3d world_to_cam;  // rows: right, down, forward
  Eigen::Vector3d position;
  double f = 0, cx = 0, cy = 0;  // pixels
};

Camera make_camera(const DepthCameraOptions& o, double azimuth) {
  Camera c;
  // The first camera stands at -y and looks along +y at the body's front.
  const Eigen::Vector3d back(std::sin(azimuth), -std::cos(azimuth), 0);
  c.position = o.distance_mm * back + Eigen::Vector3d(0, 0, o.camera_height_mm);
  const double pitch = o.pitch_deg * std::numbers::pi / 180;
  const Eigen::Vector3d level = -back;
  const Eigen::Vector3d forward =
      std::cos(pitch) * level - std::sin(pitch) * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d down = forward.cross(right);
  c.world_to_cam.row(0) = right;
  c.world_to_cam.row(1) = down;
  c.world_to_cam.row(2) = forward;
  c.f = 0.5 * o.width / std::tan(0.5 * o.fov_x_deg * std::numbers::pi / 180);
  c.cx = 0.5 * o.width;
  c.cy = 0.5 * o.height;
  return c;
}

// One depth image: z-buffer of the triangles (camera frame), and which pixel saw the body.
struct DepthImage {
  std::vector<double> depth;  // forward distance, mm; +inf where nothing was seen
  std::vector<char> body;
};

void rasterize(const Camera& c, const DepthCameraOptions& o, const Eigen::Vector3d& a0,
               const Eigen::Vector3d& b0, const Eigen::Vector3d& c0, bool is_body,
               DepthImage& img) {
  const std::array<Eigen::Vector3d, 3> v = {c.world_to_cam * (a0 - c.position),
                                            c.world_to_cam * (b0 - c.position),
                                            c.world_to_cam * (c0 - c.position)};
  if (v[0].z() < kNearMm || v[1].z() < kNearMm || v[2].z() < kNearMm) return;
  std::array<Eigen::Vector2d, 3> s;
  for (int i = 0; i < 3; ++i) {
    s[i] = {c.f * v[i].x() / v[i].z() + c.cx, c.f * v[i].y() / v[i].z() + c.cy};
  }
  const double area = (s[1] - s[0]).x() * (s[2] - s[0]).y() - (s[1] - s[0]).y() * (s[2] - s[0]).x();
  if (std::abs(area) < 1e-12) return;
  const int x0 =
      std::max(0, static_cast<int>(std::floor(std::min({s[0].x(), s[1].x(), s[2].x()}))));
  const int x1 =
      std::min(o.width - 1, static_cast<int>(std::ceil(std::max({s[0].x(), s[1].x(), s[2].x()}))));
  const int y0 =
      std::max(0, static_cast<int>(std::floor(std::min({s[0].y(), s[1].y(), s[2].y()}))));
  const int y1 =
      std::min(o.height - 1, static_cast<int>(std::ceil(std::max({s[0].y(), s[1].y(), s[2].y()}))));
  for (int py = y0; py <= y1; ++py) {
    for (int px = x0; px <= x1; ++px) {
      const Eigen::Vector2d q(px + 0.5, py + 0.5);
      // Barycentric coordinates in the image; 1/z is linear there.
      const auto edge = [&](int i, int j) {
        return ((s[j] - s[i]).x() * (q - s[i]).y() - (s[j] - s[i]).y() * (q - s[i]).x()) / area;
      };
      const double w0 = edge(1, 2), w1 = edge(2, 0), w2 = edge(0, 1);
      if (w0 < 0 || w1 < 0 || w2 < 0) continue;
      const double z = 1.0 / (w0 / v[0].z() + w1 / v[1].z() + w2 / v[2].z());
      const std::size_t k = static_cast<std::size_t>(py) * o.width + px;
      if (z < img.depth[k]) {
        img.depth[k] = z;
        img.body[k] = is_body;
      }
    }
  }
}

}  // namespace

DepthCapture simulate_depth_capture(const TriMesh& body, const DepthCameraOptions& o) {
  DepthCapture out;
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  const Camera first = make_camera(o, 0);
  const std::size_t pixels = static_cast<std::size_t>(o.width) * o.height;
  for (int view = 0; view < o.views; ++view) {
    const Camera cam = make_camera(o, 2 * std::numbers::pi * view / o.views);
    DepthImage img{std::vector<double>(pixels, std::numeric_limits<double>::infinity()),
                   std::vector<char>(pixels, 0)};
    for (const auto& t : body.triangles) {
      rasterize(cam, o, body.vertices[t[0]], body.vertices[t[1]], body.vertices[t[2]], true, img);
    }
    if (o.room) {
      // The floor, and the wall behind the body where this camera stands in front of it,
      // 8 m wide, in tiles of kTileMm: a tile reaching behind the camera is not imaged
      // (no clipping), the rest of the plane still is. Both sides of each tile are imaged.
      const double w = 4000, back = o.wall_behind_mm, top = 3000;
      const double front = -o.distance_mm - 4000;
      const bool sees_wall = cam.position.y() < back - kNearMm;
      const auto tiles = [&](const Eigen::Vector3d& origin, const Eigen::Vector3d& u,
                             const Eigen::Vector3d& v, double lu, double lv) {
        for (double a = 0; a < lu; a += kTileMm) {
          for (double b = 0; b < lv; b += kTileMm) {
            const Eigen::Vector3d p00 = origin + a * u + b * v;
            const Eigen::Vector3d p10 = origin + std::min(lu, a + kTileMm) * u + b * v;
            const Eigen::Vector3d p11 =
                origin + std::min(lu, a + kTileMm) * u + std::min(lv, b + kTileMm) * v;
            const Eigen::Vector3d p01 = origin + a * u + std::min(lv, b + kTileMm) * v;
            rasterize(cam, o, p00, p10, p11, false, img);
            rasterize(cam, o, p00, p11, p01, false, img);
            rasterize(cam, o, p00, p11, p10, false, img);
            rasterize(cam, o, p00, p01, p11, false, img);
          }
        }
      };
      tiles({-w, front, 0}, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), 2 * w,
            back - front);
      if (sees_wall) {
        tiles({-w, back, 0}, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ(), 2 * w, top);
      }
    }
    const Eigen::Matrix3d cam_to_world = cam.world_to_cam.transpose();
    for (int py = 0; py < o.height; ++py) {
      for (int px = 0; px < o.width; ++px) {
        const std::size_t k = static_cast<std::size_t>(py) * o.width + px;
        if (!std::isfinite(img.depth[k])) continue;
        const double z = img.depth[k];
        const double sigma = o.noise_mm * (z / 1000) * (z / 1000);
        const double zn = z + sigma * unit(rng);
        const Eigen::Vector3d p_cam((px + 0.5 - cam.cx) / cam.f * zn,
                                    (py + 0.5 - cam.cy) / cam.f * zn, zn);
        const Eigen::Vector3d world = cam_to_world * p_cam + cam.position;
        out.cloud.positions.push_back(first.world_to_cam * (world - first.position) / 1000.0);
        ++(img.body[k] ? out.body_points : out.room_points);
      }
    }
  }
  return out;
}

}  // namespace bodyskin
