#include "core/axes.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <random>
#include <tuple>
#include <unordered_map>
#include <utility>

#include "core/weighted_quantile.h"

// How axes.h decides units and up (the contracts are in the header).
//
// Conventions. Internally millimetres, Z up, right-handed. kMinusY is there because depth
// cameras and the clouds fused from them (OpenCV, PCL, KinectFusion) write x right, y down,
// z forward.
//
// Auto units. A standing adult is 0.5-2.5 m tall (DESIGN.md; the plausibility warnings for
// the body itself use this range). "auto" looks for the unit in which the extent of the
// scan along the up axis falls in [kMinScanExtentMm, kMaxScanExtentMm]: a body plus what a
// booth adds to it (the floor, up to kMaxHeadroomMm of headroom above the head; the
// simulator leaves 100 mm). The range must stay narrower than a factor 10 (max/min = 6
// here) so that mm, cm and m cannot both fit one extent. Extents are taken between the
// kExtentLowQuantile and kExtentHighQuantile quantiles so that a few stray points
// (outliers, a far wall) do not decide the units or the up axis.
//
// Auto up, on a capture of a room (a depth camera's frame: a wall behind the body, the
// floor under it): planes holding at least kMinPlaneShare of the points within
// kPlaneTolerance of the largest extent, and little beside them, are found (RANSAC) and set
// aside; of the rest (the body), the taller of y and z is up (taller by kMinUpExtentRatio,
// or up cannot be told), and a floor among the planes (normal within kMaxFloorTiltDeg of
// that axis) tells its sign: the body stands above it. Without a floor the axis is taken
// positive, as mesh formats and scanners write it (and sign_from_body is set when the body
// then shows it is no standing body the + way up, and is, turned over: reconstruct.cpp,
// segment).
//  - A plane is a wall or a floor when the band from kPlaneTolerance to kPlaneSweep times
//    it on either side holds at most kMaxBesidePlane of its inliers (a slab through a body
//    holds as much beside it as in it); its points within kPlaneSweep times the tolerance
//    are set aside.
//  - And a room's plane reaches beyond the body: along its longest direction it spans
//    kMinRoomPlaneSpan times the largest extent of the points off the planes, or more (a
//    box's own faces are no room). Clouds of fewer than kMinPlanePoints points have no
//    planes looked for.
//  - Without a room's planes, up is the taller of y and z of the whole cloud; where the
//    two are within kAmbiguousUpRatio of each other (a booth's cylindrical wall, no plane,
//    as wide as it is tall: heads 1 m from the axis, the wall 2.2 m across and 2.1 m
//    high), of its densest points instead: those in cubes (kDenseCubes to the largest
//    extent) holding at least a share of a typical cube's count (the point-weighted 90th
//    percentile), the share the first of kDenseCubeShares whose points are
//    kAmbiguousUpRatio taller one way than the other. Rays that miss the body see such a
//    wall more sparsely than the body (1.6k against 8.5k points per m2), but unevenly: at
//    30 % or 50 % of the typical count its cubes near the heads stay, at 70 % the body
//    alone (y 750 mm, z 1620 mm).

namespace bodyskin {

std::optional<Units> parse_units(std::string_view s) {
  if (s == "mm") return Units::kMillimetres;
  if (s == "cm") return Units::kCentimetres;
  if (s == "m") return Units::kMetres;
  if (s == "auto") return Units::kAuto;
  return std::nullopt;
}

std::optional<UpAxis> parse_up_axis(std::string_view s) {
  if (s == "z" || s == "Z" || s == "+z" || s == "+Z") return UpAxis::kZ;
  if (s == "y" || s == "Y" || s == "+y" || s == "+Y") return UpAxis::kY;
  if (s == "-y" || s == "-Y") return UpAxis::kMinusY;
  if (s == "-z" || s == "-Z") return UpAxis::kMinusZ;
  if (s == "auto") return UpAxis::kAuto;
  return std::nullopt;
}

const char* to_string(Units u) {
  switch (u) {
    case Units::kMillimetres:
      return "mm";
    case Units::kCentimetres:
      return "cm";
    case Units::kMetres:
      return "m";
    case Units::kAuto:
      return "auto";
  }
  return "?";
}

const char* to_string(UpAxis u) {
  switch (u) {
    case UpAxis::kZ:
      return "z";
    case UpAxis::kY:
      return "y";
    case UpAxis::kMinusY:
      return "-y";
    case UpAxis::kMinusZ:
      return "-z";
    case UpAxis::kAuto:
      return "auto";
  }
  return "?";
}

int up_axis_index(UpAxis up) { return up == UpAxis::kY || up == UpAxis::kMinusY ? 1 : 2; }

double up_axis_sign(UpAxis up) {
  return up == UpAxis::kMinusY || up == UpAxis::kMinusZ ? -1.0 : 1.0;
}

double millimetres_per_unit(Units u) {
  switch (u) {
    case Units::kMillimetres:
      return 1.0;
    case Units::kCentimetres:
      return 10.0;
    case Units::kMetres:
      return 1000.0;
    case Units::kAuto:
      break;
  }
  assert(false && "millimetres_per_unit(kAuto)");
  return 1.0;
}

std::string AxesDecision::describe() const {
  char how[160];
  if (!up_detected) {
    std::snprintf(how, sizeof how, "given");
  } else if (sign_from_body) {
    std::snprintf(how, sizeof how,
                  "auto: tallest of y and z; no floor: its sign from the body, which stands this "
                  "way up only");
  } else if (planes == 0 && dense_share > 0) {
    std::snprintf(how, sizeof how,
                  "auto: tallest of y and z of the points in cubes of %.0f%% of a typical "
                  "cube's count or more; the whole scan is about as tall both ways",
                  100 * dense_share);
  } else if (planes == 0) {
    std::snprintf(how, sizeof how, "auto: tallest of y and z");
  } else {
    std::snprintf(how, sizeof how,
                  "auto: tallest of y and z without %d plane%s (%.0f%% of the points)%s", planes,
                  planes == 1 ? "" : "s", 100 * plane_share,
                  floor_found ? ", the body above the floor" : "");
  }
  char buf[320];
  std::snprintf(buf, sizeof buf, "units %s (%s, extent along up %.4g %s), up %s (%s)",
                to_string(units), units_detected ? "auto" : "given", height_in_units,
                to_string(units), to_string(up), how);
  return buf;
}

namespace {

// [q_low, q_high] quantile extent of `v` (reordered). Precondition: !v.empty().
double quantile_extent(std::vector<double>& v) {
  const auto at = [&](double q) {
    const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
    return v[k];
  };
  const double lo = at(kExtentLowQuantile);
  const double hi = at(kExtentHighQuantile);
  return hi - lo;
}

// Every `stride`-th point of `points` whose `keep` is set (all, when `keep` is empty).
std::vector<Eigen::Vector3d> strided(const std::vector<Eigen::Vector3d>& points, std::size_t stride,
                                     const std::vector<char>& keep = {}) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(points.size() / stride + 1);
  for (std::size_t i = 0; i < points.size(); i += stride) {
    if (keep.empty() || keep[i]) out.push_back(points[i]);
  }
  return out;
}

double extent_of(const std::vector<Eigen::Vector3d>& points, int axis) {
  std::vector<double> v;
  v.reserve(points.size());
  for (const auto& p : points) v.push_back(p[axis]);
  return quantile_extent(v);
}

struct Plane {
  Eigen::Vector3d normal;                            // unit
  double offset = 0;                                 // normal . p on the plane
  Eigen::Vector3d along = Eigen::Vector3d::UnitX();  // its inliers' principal direction
  std::vector<std::size_t> inliers;
};

// Greedy RANSAC: up to kMaxPlanes planes, each holding kMinPlaneShare of `pts` within
// `tol`, the largest first; each refitted to its inliers by least squares. Fixed seed:
// the same cloud always gives the same planes.
std::vector<Plane> find_planes(const std::vector<Eigen::Vector3d>& pts, double tol) {
  constexpr int kIterations = 600;
  constexpr std::size_t kProbe = 3000;  // inliers are counted on this many of the rest
  std::vector<Plane> planes;
  const auto need =
      static_cast<std::size_t>(std::ceil(kMinPlaneShare * static_cast<double>(pts.size())));
  std::vector<std::size_t> rest(pts.size());
  for (std::size_t i = 0; i < rest.size(); ++i) rest[i] = i;
  std::mt19937_64 rng(0x5eed);
  while (static_cast<int>(planes.size()) < kMaxPlanes && rest.size() >= need && rest.size() >= 3) {
    std::uniform_int_distribution<std::size_t> pick(0, rest.size() - 1);
    const std::size_t probe_stride = std::max<std::size_t>(1, rest.size() / kProbe);
    std::size_t best = 0;
    Eigen::Vector3d best_n = Eigen::Vector3d::UnitZ();
    double best_d = 0;
    for (int it = 0; it < kIterations; ++it) {
      const Eigen::Vector3d& a = pts[rest[pick(rng)]];
      const Eigen::Vector3d n = (pts[rest[pick(rng)]] - a).cross(pts[rest[pick(rng)]] - a);
      if (n.norm() < 1e-9 * tol * tol) continue;
      const Eigen::Vector3d u = n.normalized();
      const double d = u.dot(a);
      std::size_t count = 0;
      for (std::size_t k = 0; k < rest.size(); k += probe_stride) {
        count += std::abs(u.dot(pts[rest[k]]) - d) < tol;
      }
      if (count > best) std::tie(best, best_n, best_d) = std::tuple(count, u, d);
    }
    Plane pl{best_n, best_d, Eigen::Vector3d::UnitX(), {}};
    for (int refit = 0; refit < 2; ++refit) {
      pl.inliers.clear();
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (std::size_t i : rest) {
        if (std::abs(pl.normal.dot(pts[i]) - pl.offset) < tol) {
          pl.inliers.push_back(i);
          mean += pts[i];
        }
      }
      if (pl.inliers.size() < need) break;
      mean /= static_cast<double>(pl.inliers.size());
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (std::size_t i : pl.inliers) cov += (pts[i] - mean) * (pts[i] - mean).transpose();
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
      pl.normal = eig.eigenvectors().col(0);
      pl.along = eig.eigenvectors().col(2);
      pl.offset = pl.normal.dot(mean);
    }
    if (pl.inliers.size() < need) break;
    // A wall or a floor has (almost) nothing just off it; a slab cut through a body has
    // as much on either side.
    std::size_t beside = 0;
    for (std::size_t i : rest) {
      const double d = std::abs(pl.normal.dot(pts[i]) - pl.offset);
      beside += d >= tol && d < kPlaneSweep * tol;
    }
    if (static_cast<double>(beside) > kMaxBesidePlane * static_cast<double>(pl.inliers.size()))
      break;
    // Set aside with its noise (a depth camera's grows with the square of the range).
    std::vector<std::size_t> left;
    left.reserve(rest.size() - pl.inliers.size());
    pl.inliers.clear();
    for (std::size_t i : rest) {
      if (std::abs(pl.normal.dot(pts[i]) - pl.offset) < kPlaneSweep * tol) {
        pl.inliers.push_back(i);
      } else {
        left.push_back(i);
      }
    }
    rest.swap(left);
    planes.push_back(std::move(pl));
  }
  return planes;
}

// Each point's cube's count, in cubes of side `cube`, and a typical cube's (the
// point-weighted 90th percentile of the counts); none for a cube side of 0.
struct CubeCounts {
  std::vector<std::size_t> of_point;
  double typical = 0;
};
CubeCounts cube_counts(const std::vector<Eigen::Vector3d>& pts, double cube) {
  CubeCounts out;
  if (!(cube > 0) || pts.empty()) return out;
  const auto key = [&](const Eigen::Vector3d& p) {
    const auto c = [&](double v) {
      const double q = v / cube;  // a non-finite coordinate: cube 0
      const double k = std::isnan(q) ? 0.0 : std::floor(std::clamp(q, -1e6, 1e6));
      return static_cast<std::uint64_t>(static_cast<std::int64_t>(k) + (1 << 21)) & 0x3fffffu;
    };
    return (c(p.x()) << 44) | (c(p.y()) << 22) | c(p.z());
  };
  std::unordered_map<std::uint64_t, std::size_t> count;
  std::vector<std::uint64_t> keys;
  keys.reserve(pts.size());
  for (const auto& p : pts) ++count[keys.emplace_back(key(p))];
  std::vector<std::size_t> sizes;
  sizes.reserve(count.size());
  for (const auto& [k, n] : count) sizes.push_back(n);
  out.typical = static_cast<double>(point_weighted_quantile(std::move(sizes), 0.9));
  out.of_point.reserve(pts.size());
  for (const std::uint64_t k : keys) out.of_point.push_back(count[k]);
  return out;
}

double angle_deg(const Eigen::Vector3d& unit_normal, int axis) {
  return std::acos(std::min(1.0, std::abs(unit_normal[axis]))) * 180 / std::numbers::pi;
}

// "auto" up (the head of this file): fills d.up, d.height_in_units and the plane figures, or fails.
Status decide_up(const std::vector<Eigen::Vector3d>& points, AxesDecision& d) {
  d.up_detected = true;
  const std::size_t stride = std::max<std::size_t>(1, points.size() / 50000);
  const std::vector<Eigen::Vector3d> sample = strided(points, stride);
  double largest = 0;
  for (int a = 0; a < 3; ++a) largest = std::max(largest, extent_of(sample, a));
  std::vector<Plane> planes;
  if (largest > 0 && sample.size() >= kMinPlanePoints) {
    planes = find_planes(sample, kPlaneTolerance * largest);
  }
  // A room's planes reach beyond the body in front of them (the wall and the floor of a
  // depth camera's view, metres wide); a box's or a mannequin's own faces do not.
  std::vector<char> off_planes(sample.size(), 1);
  for (const Plane& pl : planes) {
    for (std::size_t i : pl.inliers) off_planes[i] = 0;
  }
  {
    const std::vector<Eigen::Vector3d> rest = strided(sample, 1, off_planes);
    double body_size = 0;
    if (!rest.empty()) {
      for (int a = 0; a < 3; ++a) body_size = std::max(body_size, extent_of(rest, a));
    }
    std::erase_if(planes, [&](const Plane& pl) {
      std::vector<double> v;
      v.reserve(pl.inliers.size());
      for (std::size_t i : pl.inliers) v.push_back(pl.along.dot(sample[i]));
      // No inliers left after the sweep (non-finite coordinates compare false; a fuzzed
      // PLY found it): no wall.
      return rest.empty() || v.empty() || quantile_extent(v) < kMinRoomPlaneSpan * body_size;
    });
  }
  if (planes.empty()) {
    // No room around the body: the whole cloud's taller axis, or its densest points' where
    // that is ambiguous (kAmbiguousUpRatio); the height is the whole cloud's (the units'
    // range allows for a booth).
    double ey = robust_extent(points, 1), ez = robust_extent(points, 2);
    CubeCounts cubes;  // of the sample's points, once needed
    for (const double share : kDenseCubeShares) {
      if (std::max(ey, ez) >= kAmbiguousUpRatio * std::min(ey, ez)) break;
      if (cubes.of_point.empty()) cubes = cube_counts(sample, largest / kDenseCubes);
      std::vector<Eigen::Vector3d> dense;
      for (std::size_t i = 0; i < cubes.of_point.size(); ++i) {
        if (static_cast<double>(cubes.of_point[i]) >= share * cubes.typical)
          dense.push_back(sample[i]);
      }
      if (dense.size() < kMinPlanePoints) break;
      const double dy = extent_of(dense, 1), dz = extent_of(dense, 2);
      if (std::max(dy, dz) >= kAmbiguousUpRatio * std::min(dy, dz))
        ey = dy, ez = dz, d.dense_share = share;
    }
    d.up = ez >= ey ? UpAxis::kZ : UpAxis::kY;
    d.height_in_units = robust_extent(points, up_axis_index(d.up));
    return ok_status();
  }
  std::fill(off_planes.begin(), off_planes.end(), 1);
  std::size_t on = 0;
  for (const Plane& pl : planes) {
    for (std::size_t i : pl.inliers) off_planes[i] = 0;
    on += pl.inliers.size();
  }
  d.planes = static_cast<int>(planes.size());
  d.plane_share = static_cast<double>(on) / static_cast<double>(sample.size());
  const std::vector<Eigen::Vector3d> body = strided(sample, 1, off_planes);
  const double ey = extent_of(body, 1), ez = extent_of(body, 2);
  const int axis = ez >= ey ? 2 : 1;
  const char* axis_name = axis == 2 ? "z" : "y";
  if (std::max(ey, ez) < kMinUpExtentRatio * std::min(ey, ez)) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "cannot tell the up axis: without the %d plane%s found (a floor or walls), the "
                  "body is as tall along y (%.4g) as along z (%.4g); give --up",
                  d.planes, d.planes == 1 ? "" : "s", ey, ez);
    return input_error(buf);
  }
  // The floor: the largest plane facing up (within kMaxFloorTiltDeg); a large plane
  // tilted between that and 45 degrees is a floor seen by a tilted camera.
  const Plane* floor = nullptr;
  for (const Plane& pl : planes) {
    const double tilt = angle_deg(pl.normal, axis);
    if (tilt > 45) continue;
    if (tilt > kMaxFloorTiltDeg) {
      char buf[256];
      std::snprintf(
          buf, sizeof buf,
          "cannot tell the up axis: a plane of %.0f%% of the points (a floor or a wall) is "
          "tilted %.0f deg from the %s axis: the capture is tilted (a pitched "
          "camera?); level the scan, or give --up to take an axis as it is",
          100.0 * static_cast<double>(pl.inliers.size()) / static_cast<double>(sample.size()), tilt,
          axis_name);
      return input_error(buf);
    }
    if (!floor) floor = &pl;
  }
  double sign = 1, floor_height = 0;
  if (floor) {
    d.floor_found = true;
    d.floor_tilt_deg = angle_deg(floor->normal, axis);
    double at = 0;
    for (std::size_t i : floor->inliers) at += sample[i][axis];
    at /= static_cast<double>(floor->inliers.size());
    std::vector<double> v;
    v.reserve(body.size());
    for (const auto& p : body) v.push_back(p[axis]);
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    sign = at > v[v.size() / 2] ? -1 : 1;  // the body stands above its floor
    // The body's height: from the floor to its top (the floor's band took its soles).
    for (double& x : v) x *= sign;
    const auto k =
        static_cast<std::size_t>(kExtentHighQuantile * static_cast<double>(v.size() - 1) + 0.5);
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
    floor_height = v[k] - sign * at;
  }
  d.up = axis == 2 ? (sign > 0 ? UpAxis::kZ : UpAxis::kMinusZ)
                   : (sign > 0 ? UpAxis::kY : UpAxis::kMinusY);
  d.height_in_units = floor ? floor_height : axis == 2 ? ez : ey;
  return ok_status();
}

}  // namespace

double robust_extent(const std::vector<Eigen::Vector3d>& points, int axis) {
  assert(!points.empty());
  // At most ~200k samples, evenly strided: quantiles to well under 1 % of the
  // extent, in linear time.
  const std::size_t stride = std::max<std::size_t>(1, points.size() / 200000);
  std::vector<double> v;
  v.reserve(points.size() / stride + 1);
  for (std::size_t i = 0; i < points.size(); i += stride) v.push_back(points[i][axis]);
  return quantile_extent(v);
}

Result<AxesDecision> decide_axes(const std::vector<Eigen::Vector3d>& points, Units units,
                                 UpAxis up) {
  if (points.empty()) return input_error("no points to decide units and up axis from");
  AxesDecision d;
  if (up == UpAxis::kAuto) {
    // A standing body is taller than it is deep; of the two axes scanners and
    // modellers use for "up", take the one with the larger extent (of the body: a
    // room's floor and walls set aside).
    if (Status st = decide_up(points, d); !st.ok()) return st.error();
  } else {
    d.up = up;
    d.height_in_units = robust_extent(points, up_axis_index(d.up));
  }
  if (units == Units::kAuto) {
    d.units_detected = true;
    bool found = false;
    for (Units u : {Units::kMillimetres, Units::kCentimetres, Units::kMetres}) {
      const double h_mm = d.height_in_units * millimetres_per_unit(u);
      if (h_mm >= kMinScanExtentMm && h_mm <= kMaxScanExtentMm) {
        d.units = u;
        found = true;
        break;
      }
    }
    if (!found) {
      char buf[256];
      std::snprintf(buf, sizeof buf,
                    "cannot tell the units: the extent along the up axis (%s) is %.6g, which is "
                    "no scan of a standing body (%.3g-%.3g m: a body 0.5-2.5 m tall plus booth "
                    "headroom) in mm, cm or m; give --units",
                    to_string(d.up), d.height_in_units, kMinScanExtentMm / 1000.0,
                    kMaxScanExtentMm / 1000.0);
      return input_error(buf);
    }
  } else {
    d.units = units;
  }
  return d;
}

void apply_axes(std::vector<Eigen::Vector3d>& points, const AxesDecision& d) {
  const double s = millimetres_per_unit(d.units);
  switch (d.up) {
    case UpAxis::kY:
      for (auto& p : points) p = Eigen::Vector3d(p.x(), -p.z(), p.y()) * s;
      break;
    case UpAxis::kMinusY:
      for (auto& p : points) p = Eigen::Vector3d(p.x(), p.z(), -p.y()) * s;
      break;
    case UpAxis::kMinusZ:
      for (auto& p : points) p = Eigen::Vector3d(p.x(), -p.y(), -p.z()) * s;
      break;
    case UpAxis::kZ:
    case UpAxis::kAuto:
      if (s != 1.0) {
        for (auto& p : points) p *= s;
      }
      break;
  }
}

Result<AxesDecision> normalize_axes(std::vector<Eigen::Vector3d>& points, Units units, UpAxis up) {
  auto d = decide_axes(points, units, up);
  if (d.ok()) apply_axes(points, *d);
  return d;
}

}  // namespace bodyskin
