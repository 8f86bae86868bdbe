#include "core/patch_surface.h"

#include <cassert>

namespace bodyskin {

void bernstein(double t, double b[4], double d[4]) {
  const double s = 1.0 - t;
  b[0] = s * s * s;
  b[1] = 3.0 * t * s * s;
  b[2] = 3.0 * t * t * s;
  b[3] = t * t * t;
  d[0] = -3.0 * s * s;
  d[1] = 3.0 * s * s - 6.0 * t * s;
  d[2] = 6.0 * t * s - 3.0 * t * t;
  d[3] = 3.0 * t * t;
}

std::array<Eigen::Vector3d, 4> side_points(const Patch& p, int side) {
  assert(side >= 0 && side < 4);
  std::array<Eigen::Vector3d, 4> r;
  for (int k = 0; k < 4; ++k) {
    switch (side) {
      case 0:
        r[k] = p.cp[0][k];
        break;
      case 1:
        r[k] = p.cp[k][3];
        break;
      case 2:
        r[k] = p.cp[3][k];
        break;
      default:
        r[k] = p.cp[k][0];
        break;
    }
  }
  return r;
}

Eigen::Vector2d side_uv(int side, double t) {
  switch (side) {
    case 0:
      return {t, 0.0};
    case 1:
      return {1.0, t};
    case 2:
      return {t, 1.0};
    default:
      return {0.0, t};
  }
}

void patch_derivatives(const ControlNet& cp, double u, double v, Eigen::Vector3d* s,
                       Eigen::Vector3d* su, Eigen::Vector3d* sv) {
  double bu[4], du[4], bv[4], dv[4];
  bernstein(u, bu, du);
  bernstein(v, bv, dv);
  Eigen::Vector3d p = Eigen::Vector3d::Zero(), pu = p, pv = p;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      p += bv[i] * bu[j] * cp[i][j];
      pu += bv[i] * du[j] * cp[i][j];
      pv += dv[i] * bu[j] * cp[i][j];
    }
  }
  if (s) *s = p;
  if (su) *su = pu;
  if (sv) *sv = pv;
}

Eigen::Vector3d patch_point(const ControlNet& cp, double u, double v) {
  Eigen::Vector3d p;
  patch_derivatives(cp, u, v, &p, nullptr, nullptr);
  return p;
}

double control_net_diagonal(const ControlNet& cp) {
  Eigen::Vector3d lo = cp[0][0], hi = cp[0][0];
  for (const auto& row : cp) {
    for (const auto& p : row) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  return (hi - lo).norm();
}

bool side_is_degenerate(const Patch& p, int side) {
  const auto pts = side_points(p, side);
  const double tol = kDegenerateSideRelTol * control_net_diagonal(p.cp);
  for (int k = 1; k < 4; ++k) {
    if (!((pts[k] - pts[0]).norm() <= tol)) return false;
  }
  return true;
}

LinkState check_link(const PatchSurface& surface, int patch, int side) {
  const int np = static_cast<int>(surface.patches.size());
  const int na = static_cast<int>(surface.adjacency.size());
  if (patch < 0 || patch >= na || side < 0 || side > 3) return LinkState::kNone;
  const PatchSide& link = surface.adjacency[patch][side];
  if (link.patch < 0) return LinkState::kNone;
  if (patch >= np || link.patch >= np || link.patch >= na || link.side < 0 || link.side > 3) {
    return LinkState::kAsymmetric;
  }
  if (link.patch == patch && link.side == side) return LinkState::kAsymmetric;
  const PatchSide& back = surface.adjacency[link.patch][link.side];
  if (back.patch != patch || back.side != side || back.reversed != link.reversed ||
      back.cusp != link.cusp) {
    return LinkState::kAsymmetric;
  }
  const auto a = side_points(surface.patches[patch], side);
  const auto b = side_points(surface.patches[link.patch], link.side);
  for (int k = 0; k < 4; ++k) {
    if (a[k] != b[link.reversed ? 3 - k : k]) return LinkState::kMismatched;
  }
  return LinkState::kShared;
}

}  // namespace bodyskin
