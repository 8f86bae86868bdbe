#include "simulate/pose.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "sample/surface_sample.h"

namespace bodyskin {

namespace {

// The surface is measured on samples this far apart (mm): the gap to a fraction of that.
constexpr double kSampleSpacingMm = 2.0;
constexpr double kBandMm = 4.0;
// A sample this close to the mid-plane (mm) is the surface crossing it.
constexpr double kMidPlaneMm = 5.0;
// The crotch is looked for between these shares of the height (an adult's is near 0.47).
constexpr double kCrotchLow = 0.25, kCrotchHigh = 0.65;
// Samples of one band further apart than this along x are separate parts (a leg, a hand).
constexpr double kPartGapMm = 15.0;
// Only the part of a leg this near its inner edge (along x) can be nearest the other leg.
constexpr double kInnerSideMm = 20.0;
// The shift: whole below this far under the crotch, none this far above it, smooth between.
constexpr double kFullShiftBelowCrotchMm = 60.0;
constexpr double kShiftFadeAboveCrotchMm = 30.0;
// Within this distance of the mid-plane the shift grows from nothing (mm).
constexpr double kMidPlaneBlendMm = 40.0;
constexpr double kGapToleranceMm = 0.5;
// The shift toward the mid-plane stays below this share of kMidPlaneBlendMm.
constexpr double kMaxShiftShare = 0.9;
constexpr int kPoseRounds = 3;

double smoothstep01(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

// A band's parts along x on one side of the mid-plane: [lo, hi] intervals, sorted.
using Parts = std::vector<std::array<double, 2>>;

Parts parts_of(std::vector<double> x) {
  Parts out;
  std::sort(x.begin(), x.end());
  for (double v : x) {
    if (out.empty() || v - out.back()[1] > kPartGapMm) {
      out.push_back({v, v});
    } else {
      out.back()[1] = v;
    }
  }
  return out;
}

// The surface, banded by height: the samples of each band and its parts.
struct Banded {
  double xc = 0;                                   // the body's mid-plane x = xc
  double height = 0;                               // of the mesh, from z = 0
  double crotch = 0;                               // z
  std::vector<std::vector<Eigen::Vector3d>> band;  // by floor(z / kBandMm)
  std::vector<std::array<Parts, 2>> parts;         // per band: x < xc, x >= xc (each side apart,
                                                   // so that legs closer than kPartGapMm stay two)
  int band_of(double z) const {
    return std::clamp(static_cast<int>(std::floor(z / kBandMm)), 0,
                      static_cast<int>(band.size()) - 1);
  }
};

// The leg part of a band on one side (side > 0: x >= xc): the part nearest the mid-plane on
// that side (above the crotch, that side of the hips).
std::optional<std::array<double, 2>> leg_part(const std::array<Parts, 2>& parts, int side) {
  const Parts& p = parts[side > 0 ? 1 : 0];
  if (p.empty()) return std::nullopt;
  return side > 0 ? p.front() : p.back();
}

Result<Banded> band_surface(const std::vector<Eigen::Vector3d>& samples, const Bounds& box) {
  Banded b;
  b.xc = 0.5 * (box.min.x() + box.max.x());
  b.height = box.max.z();
  if (b.height <= 0 || box.min.z() < -1e-6) {
    return input_error("pose: the body does not stand on the floor (z = 0)");
  }
  b.band.resize(static_cast<std::size_t>(std::ceil(b.height / kBandMm)) + 1);
  double crotch = b.height * kCrotchHigh;
  bool found = false;
  for (const auto& p : samples) {
    b.band[static_cast<std::size_t>(b.band_of(p.z()))].push_back(p);
    if (std::abs(p.x() - b.xc) < kMidPlaneMm && p.z() < b.height * kCrotchHigh) {
      if (p.z() < b.height * kCrotchLow) {
        return input_error(
            "pose: the legs are not apart: the surface crosses the body's mid-plane " +
            std::to_string(static_cast<int>(p.z())) + " mm above the floor");
      }
      crotch = std::min(crotch, p.z());
      found = true;
    }
  }
  if (!found)
    return input_error("pose: no crotch: nothing crosses the mid-plane below 65% of the height");
  b.crotch = crotch;
  for (const auto& s : b.band) {
    std::array<std::vector<double>, 2> x;
    for (const auto& p : s) x[p.x() >= b.xc ? 1 : 0].push_back(p.x());
    b.parts.push_back({parts_of(std::move(x[0])), parts_of(std::move(x[1]))});
  }
  return b;
}

// The narrowest gap between the legs below crotch - kGapBelowCrotchMm, the surface moved
// by `shift` first.
template <class Shift>
LegPose leg_gap(const Banded& b, Shift&& shift) {
  LegPose r;
  r.crotch_z_mm = b.crotch;
  r.gap_mm = 1e300;
  const int top = b.band_of(b.crotch - kGapBelowCrotchMm);
  std::vector<std::vector<Eigen::Vector3d>> left(static_cast<std::size_t>(top + 1)),
      right(static_cast<std::size_t>(top + 1));
  for (int k = 0; k <= top; ++k) {
    const auto l = leg_part(b.parts[k], +1), rp = leg_part(b.parts[k], -1);
    for (const auto& p : b.band[k]) {
      if (p.z() > b.crotch - kGapBelowCrotchMm) continue;
      if (l && p.x() >= (*l)[0] && p.x() < (*l)[0] + kInnerSideMm) left[k].push_back(shift(p));
      if (rp && p.x() <= (*rp)[1] && p.x() > (*rp)[1] - kInnerSideMm) right[k].push_back(shift(p));
    }
  }
  for (int k = 0; k <= top; ++k) {
    for (int j = std::max(0, k - 1); j <= std::min(top, k + 1); ++j) {
      for (const auto& a : left[k]) {
        for (const auto& c : right[j]) {
          const double d = (a - c).norm();
          if (d < r.gap_mm) {
            r.gap_mm = d;
            r.gap_z_mm = 0.5 * (a.z() + c.z());
          }
        }
      }
    }
  }
  return r;
}

Result<Banded> banded(const TriMesh& mesh) {
  if (mesh.triangles.empty()) return input_error("pose: the mesh has no triangles");
  SurfaceSampleOptions so;
  so.spacing = kSampleSpacingMm;
  const SurfaceSample s = sample_surface(mesh.vertices, mesh.triangles, so);
  return band_surface(s.points, bounds_of(mesh.vertices));
}

// The sideways shift of a point of the body by `d` toward the mid-plane (negative: away).
struct LegShift {
  const Banded& b;
  double d;
  Eigen::Vector3d operator()(const Eigen::Vector3d& p) const {
    const double z0 = b.crotch - kFullShiftBelowCrotchMm;
    const double w =
        1 - smoothstep01((p.z() - z0) / (kFullShiftBelowCrotchMm + kShiftFadeAboveCrotchMm));
    if (w <= 0) return p;
    const int k = b.band_of(p.z());
    const int side = p.x() >= b.xc ? 1 : -1;
    const auto part = leg_part(b.parts[k], side);
    // Only the legs (and the hips above the crotch), not the hands beside them.
    if (!part || p.x() < (*part)[0] - kPartGapMm || p.x() > (*part)[1] + kPartGapMm) return p;
    const double blend = std::min(1.0, std::abs(p.x() - b.xc) / kMidPlaneBlendMm);
    Eigen::Vector3d q = p;
    q.x() -= side * d * w * blend;
    return q;
  }
};

// The legs of the banded surface as it is.
Result<LegPose> legs_of(const Banded& b) {
  const LegPose r = leg_gap(b, [](const Eigen::Vector3d& p) { return p; });
  if (r.gap_mm > 1e299) return input_error("pose: no legs found below the crotch");
  return r;
}

}  // namespace

Result<LegPose> measure_legs(const TriMesh& mesh) {
  auto b = banded(mesh);
  BODYSKIN_TRY(b);
  return legs_of(*b);
}

Result<LegPose> pose_legs(TriMesh& mesh, double gap_mm) {
  if (!(gap_mm > 0)) return usage_error("pose: the thigh gap must be > 0 mm");
  auto b = banded(mesh);
  BODYSKIN_TRY(b);
  const double crotch0 = b->crotch;
  const auto legs0 = legs_of(*b);
  BODYSKIN_TRY(legs0);
  const double g0 = legs0->gap_mm;
  if (gap_mm >= g0) {
    return usage_error("pose: the legs are " + std::to_string(g0) +
                       " mm apart already; a thigh gap brings them closer only");
  }
  // Rounds of a bisection on the shift, on the surface as the last round left it (the
  // shifted samples predict the moved triangles' gap to a millimetre or so). The gap
  // narrows as the legs come closer; near the mid-plane a point moves by the shift times
  // its distance over kMidPlaneBlendMm, so with a shift below that no point crosses the
  // mid-plane: the surfaces squeeze together, they never cross.
  TriMesh posed = mesh;
  LegPose after;
  for (int round = 0; round < kPoseRounds; ++round) {
    const auto gap_at = [&](double d) { return leg_gap(*b, LegShift{*b, d}).gap_mm; };
    double lo = 0, hi = kMaxShiftShare * kMidPlaneBlendMm;
    for (int i = 0; i < 40 && hi - lo > 0.01; ++i) {
      const double mid = 0.5 * (lo + hi);
      (gap_at(mid) > gap_mm ? lo : hi) = mid;
    }
    const LegShift shift{*b, 0.5 * (lo + hi)};
    for (auto& v : posed.vertices) v = shift(v);
    b = banded(posed);
    BODYSKIN_TRY(b);
    const auto legs = legs_of(*b);
    BODYSKIN_TRY(legs);
    after = *legs;
    if (std::abs(after.gap_mm - gap_mm) <= kGapToleranceMm) break;
  }
  if (std::abs(after.gap_mm - gap_mm) > kGapToleranceMm ||
      after.crotch_z_mm < crotch0 - kFullShiftBelowCrotchMm) {
    return input_error("pose: the legs cannot be brought to a " + std::to_string(gap_mm) +
                       " mm gap (reached " + std::to_string(after.gap_mm) + " mm, the crotch at " +
                       std::to_string(after.crotch_z_mm) + " mm)");
  }
  mesh = std::move(posed);
  return after;
}

void swing_arms(TriMesh& mesh, double degrees) {
  const Bounds box = bounds_of(mesh.vertices);
  const double top = box.max.z(), xc = 0.5 * (box.min.x() + box.max.x());
  const double sz = kShoulderZShare * top, sx = kShoulderXShare * top;
  const double a = degrees * std::numbers::pi / 180;
  const auto out_by = [&](const Eigen::Vector3d& v) { return std::abs(v.x() - xc) - sx; };
  // The arms: the vertices out from the shoulders and below kArmHighShare that are reached
  // through edges among such vertices from the upper arms (out by kArmBlendMm, above
  // kArmSeedShare). The air between arm and torso keeps the hips out even where they reach
  // past the shoulders' x (a band of heights took them in, swung about a pivot 0.35 of the
  // height above them: triangles torn across the air); the hands come along however low they hang.
  const auto may_turn = [&](const Eigen::Vector3d& v) {
    return out_by(v) >= 0 && v.z() <= kArmHighShare * top;
  };
  std::vector<std::vector<int>> next(mesh.vertices.size());
  for (const auto& t : mesh.triangles) {
    for (int e = 0; e < 3; ++e) {
      const int p = t[e], q = t[(e + 1) % 3];
      if (may_turn(mesh.vertices[p]) && may_turn(mesh.vertices[q]))
        next[p].push_back(q), next[q].push_back(p);
    }
  }
  std::vector<char> arm(mesh.vertices.size(), 0);
  std::vector<int> stack;
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Eigen::Vector3d& v = mesh.vertices[i];
    if (may_turn(v) && out_by(v) >= kArmBlendMm && v.z() >= kArmSeedShare * top)
      arm[i] = 1, stack.push_back(static_cast<int>(i));
  }
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    for (const int j : next[i]) {
      if (!arm[j]) arm[j] = 1, stack.push_back(j);
    }
  }
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    if (!arm[i]) continue;
    Eigen::Vector3d& v = mesh.vertices[i];
    const double x = v.x() - xc;
    const double side = x > 0 ? 1 : -1, w = std::min(1.0, out_by(v) / kArmBlendMm);
    const double t = -side * a * w, dx = x - side * sx, dz = v.z() - sz;
    v.x() = xc + side * sx + dx * std::cos(t) - dz * std::sin(t);
    v.z() = sz + dx * std::sin(t) + dz * std::cos(t);
  }
}

}  // namespace bodyskin
