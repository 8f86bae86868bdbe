// The virtual body-line scanner.
//
// What is modelled, and why
// -------------------------
// The Hamamatsu Body Lines scanner of the paper (Douros, Dekker & Buxton 1999, section
// 1) measures the body slice by slice: a ring of camera heads slides down the booth and,
// at every stop, each head reads the reflections of a fan of infrared LED beams lying in
// the horizontal plane. We reproduce that geometry because every later stage depends on
// it: points come in horizontal slices (the grid stage bins them per slice), a head only
// sees what its beams reach first (the arms hide parts of the torso, the thighs each
// other: the gaps the paper's gap filling is for), and the beams spread out from the
// heads, so points get sparser the further the surface is from the heads (the paper's
// section 5 "beam spread", which thins the head and face).
//
//   slices   z = (k + 0.5) * step_mm, k = 0, 1, ... while z <= working_height_mm
//            (paper: one slice every 5 mm over the ~2 m working height);
//   heads    `cameras` heads at angle 2*pi*i/cameras on a circle of radius
//            ring_radius_mm at the slice height, aimed at the axis (paper: 8);
//   beams    `leds` rays per head in the slice plane, fanned symmetrically about the
//            aim so that the fan just spans the working circle (half-angle
//            asin(working_radius / ring_radius); paper: 32 LEDs per head, 1 m working
//            width, so 8 x 32 = 256 points per slice at most);
//   range    the first hit (t > 0) of each ray on the mesh, plus N(0, noise_mm) along
//            the ray (paper: range accuracy ~2 mm; the default 1 mm sigma puts 95% of
//            the points within 2 mm);
//   intensity of a body point 0.55 + 0.4 |cos(incidence)| + N(0, 0.03), clamped to
//            [0.25, 1]: brighter when the beam meets the skin head-on.
//
//   booth    with fit_booth (the default) the booth grows to the body: the slices go
//            kBoothHeadroomMm above its top, and the working circle, the ring and the
//            wall move out together until the wall is kBoothClearanceMm beyond the
//            farthest point of the body. The Hamamatsu booth's 2.1 m and 1 m suit the
//            paper's subjects; a 2.3 m body in it would lose its head above the last
//            slice and touch the wall with its hands (issue 11, case 9).
//
// Then the artefacts the paper's cleaning stage (section 3) removes, in its order:
//   secondary reflections: ~40% of all points the scanner gives are low-intensity
//            readings of secondary reflections (paper, section 3). Modelled as extra
//            points on the ray of a real return at a wrong range (uniform between 5% of
//            the way from the head and 150 mm beyond the body hit, or up to the far
//            wall), intensity in [0.02, 0.2]; exactly `secondary_fraction` of the output
//            (to rounding).
//   outliers: high-intensity points near the body that survive the intensity and
//            spatial filters (paper, sections 3 and 5, figure 9). Modelled as body hits
//            displaced 5-40 mm, mostly along the ray towards the head (within 20 degrees
//            of it), intensity in [0.85, 1]; exactly `outlier_fraction` of the output
//            (to rounding; as many as there are body hits at most).
//   walls and floor (`walls`): the scanner's internal structure (paper, section 3) and
//            the floor seen by the lowest slices (section 5: the soles are lost to it).
//            A ray that misses the body returns, with probability wall_probability, a
//            point on the booth wall (a circle of radius wall_radius_mm); in slices
//            below 12 mm a ray returns, with probability floor_probability, a point of
//            the floor z = 0 (+ noise) somewhere along its path instead of its first
//            hit. Intensity in [0.3, 0.7].
//
// How: each slice is cut from the mesh once (triangles straddling z = h give 2D
// segments; a vertex with z == h counts as above, so a triangle gives one segment or
// none, and edges are always interpolated from their lower end so that neighbouring
// segments share bit-identical ends: the cut is watertight and no ray slips through).
// Each head's rays are then cast in 2D: a segment is tested only against the rays whose
// angles fall in the angular interval it subtends from the head (padded by one ray), so
// the cost is about one test per ray per crossed surface. With the artefacts off every
// point lies exactly (to rounding) on the mesh.
//
// Random numbers: one std::mt19937_64 seeded with `seed`, turned into uniform and
// normal variates here (not by <random>'s distributions, whose algorithms differ between
// standard libraries), so a seed gives the same scan everywhere.
#include "simulate/body_line_scanner.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <string>

namespace bodyskin {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Slices below this height see the floor (the first two at the paper's 5 mm step).
constexpr double kFloorSliceHeightMm = 12.0;
// Body intensity model (see the top of the file).
constexpr double kBodyIntensityBase = 0.55;
constexpr double kBodyIntensityPerCos = 0.4;
constexpr double kBodyIntensitySigma = 0.03;
constexpr double kBodyIntensityMin = 0.25;  // above every secondary reflection
constexpr double kSecondaryIntensityMin = 0.02, kSecondaryIntensityMax = 0.2;
constexpr double kOutlierIntensityMin = 0.85, kOutlierIntensityMax = 1.0;
constexpr double kStructureIntensityMin = 0.3, kStructureIntensityMax = 0.7;  // wall, floor
// Secondary reflections lie on the ray from this fraction of the true range...
constexpr double kSecondaryNearFraction = 0.05;
// ... up to this far beyond a body hit (to the far wall for a ray that misses).
constexpr double kSecondaryBeyondBodyMm = 150.0;
constexpr double kOutlierMinMm = 5.0, kOutlierMaxMm = 40.0;
constexpr double kOutlierMaxAngle = 20.0 * kPi / 180.0;  // off the ray, towards the head
// A floor point lies this far along its ray, as a fraction of the ray's end range.
constexpr double kFloorNearFraction = 0.05;
// Rays meeting a segment within this fraction beyond its end still hit it: rounding
// must not let a ray through the shared vertex of two segments.
constexpr double kSegmentEndSlack = 1e-12;
constexpr double kMaxSlices = 100000.0;
constexpr int kMaxCameras = 1000;
constexpr int kMaxLeds = 100000;

// Uniform and normal variates from mt19937_64, the same with every standard library.
class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}

  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  bool chance(double p) { return uniform() < p; }
  // Uniform in 0 .. n-1. Precondition: n > 0.
  std::size_t below(std::size_t n) {
    const auto i = static_cast<std::size_t>(uniform() * static_cast<double>(n));
    return std::min(i, n - 1);
  }
  // Standard normal (Box-Muller, the second variate kept for the next call).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u = 1.0 - uniform();  // (0, 1]: log finite
    const double r = std::sqrt(-2.0 * std::log(u));
    const double a = 2.0 * kPi * uniform();
    spare_ = r * std::sin(a);
    has_spare_ = true;
    return r * std::cos(a);
  }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

Eigen::Vector2d rotate(const Eigen::Vector2d& v, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y()};
}

double slice_height(int k, double step_mm) { return (k + 0.5) * step_mm; }

int slice_count(const ScannerOptions& o) {
  int k = 0;
  while (slice_height(k, o.step_mm) <= o.working_height_mm) ++k;
  return k;
}

struct Head {
  Eigen::Vector2d position;           // on the ring, mm
  Eigen::Vector2d aim;                // unit, towards the axis
  std::vector<Eigen::Vector2d> rays;  // unit; LED j at fraction (j + 0.5) / leds of the fan
  std::vector<double> wall_range;     // per LED: distance to the booth wall behind the body
};

std::vector<Head> make_heads(const ScannerOptions& o, double half_angle) {
  std::vector<Head> heads(static_cast<std::size_t>(o.cameras));
  for (int i = 0; i < o.cameras; ++i) {
    const double phi = 2.0 * kPi * i / o.cameras;
    Head& h = heads[static_cast<std::size_t>(i)];
    h.position = o.ring_radius_mm * Eigen::Vector2d(std::cos(phi), std::sin(phi));
    h.aim = -Eigen::Vector2d(std::cos(phi), std::sin(phi));
    for (int j = 0; j < o.leds; ++j) {
      const double theta = -half_angle + 2.0 * half_angle * (j + 0.5) / o.leds;
      const Eigen::Vector2d d = rotate(h.aim, theta);
      h.rays.push_back(d);
      // |position + t d| = wall radius, the positive root (the head is inside the wall).
      const double b = h.position.dot(d);
      const double c = h.position.squaredNorm() - o.wall_radius_mm * o.wall_radius_mm;
      h.wall_range.push_back(-b + std::sqrt(std::max(0.0, b * b - c)));
    }
  }
  return heads;
}

// Triangles of each slice: those with a vertex below the plane and one on or above it.
std::vector<std::vector<int>> triangles_by_slice(const TriMesh& mesh, int slices, double step) {
  std::vector<std::vector<int>> by_slice(static_cast<std::size_t>(slices));
  if (slices == 0) return by_slice;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    const double z0 = mesh.vertices[tri[0]].z(), z1 = mesh.vertices[tri[1]].z(),
                 z2 = mesh.vertices[tri[2]].z();
    const double zmin = std::min({z0, z1, z2}), zmax = std::max({z0, z1, z2});
    if (!std::isfinite(zmin) || !std::isfinite(zmax)) continue;
    // A first guess at the lowest slice above zmin, then exact comparisons with the
    // very heights the slices use.
    const double guess = std::clamp(std::floor(zmin / step - 0.5) - 1.0, 0.0, double(slices));
    int k = static_cast<int>(guess);
    while (k < slices && slice_height(k, step) <= zmin) ++k;
    for (; k < slices && slice_height(k, step) <= zmax; ++k) {
      by_slice[static_cast<std::size_t>(k)].push_back(static_cast<int>(t));
    }
  }
  return by_slice;
}

struct Segment {
  Eigen::Vector2d a, b;
  int triangle;
};

// Where edge uv crosses z = h. Precondition: one end below h, the other on or above.
// Interpolated from the lower end, so both triangles of an edge get the same bits.
Eigen::Vector2d edge_crossing(const Eigen::Vector3d& u, const Eigen::Vector3d& v, double h) {
  const Eigen::Vector3d& lo = u.z() < v.z() ? u : v;
  const Eigen::Vector3d& hi = u.z() < v.z() ? v : u;
  const double s = (h - lo.z()) / (hi.z() - lo.z());
  return lo.head<2>() + s * (hi.head<2>() - lo.head<2>());
}

void cut_slice(const TriMesh& mesh, const std::vector<int>& triangles, double h,
               std::vector<Segment>& segments) {
  segments.clear();
  for (int t : triangles) {
    const auto& tri = mesh.triangles[static_cast<std::size_t>(t)];
    bool above[3];
    for (int v = 0; v < 3; ++v) above[v] = mesh.vertices[tri[v]].z() >= h;
    if (above[0] == above[1] && above[1] == above[2]) continue;
    // The vertex alone on its side of the plane; the two edges from it cross.
    const int lone = above[0] == above[1] ? 2 : (above[0] == above[2] ? 1 : 0);
    const Eigen::Vector3d& p = mesh.vertices[tri[lone]];
    const Eigen::Vector3d& q = mesh.vertices[tri[(lone + 1) % 3]];
    const Eigen::Vector3d& r = mesh.vertices[tri[(lone + 2) % 3]];
    segments.push_back({edge_crossing(p, q, h), edge_crossing(p, r, h), t});
  }
}

// Distance t > 0 along o + t d at which the ray meets segment ab, or +inf.
double ray_segment(const Eigen::Vector2d& o, const Eigen::Vector2d& d, const Segment& seg) {
  const Eigen::Vector2d e = seg.b - seg.a;
  const double denom = cross2(d, e);
  if (denom == 0.0) return kInf;  // parallel: the neighbouring segments are hit at the ends
  const Eigen::Vector2d w = seg.a - o;
  const double t = cross2(w, e) / denom;
  const double s = cross2(w, d) / denom;
  if (!(t > 0.0) || s < -kSegmentEndSlack || s > 1.0 + kSegmentEndSlack) return kInf;
  return t;
}

// First hit of each of `head`'s rays on `segments`: range (inf on a miss) and segment.
void cast_fan(const Head& head, const std::vector<Segment>& segments, double half_angle,
              std::vector<double>& range, std::vector<int>& hit_segment) {
  const std::size_t leds = head.rays.size();
  range.assign(leds, kInf);
  hit_segment.assign(leds, -1);
  const double rays_per_radian = static_cast<double>(leds) / (2.0 * half_angle);
  const double last = static_cast<double>(leds) - 1.0;
  for (std::size_t s = 0; s < segments.size(); ++s) {
    const Segment& seg = segments[s];
    const Eigen::Vector2d va = seg.a - head.position, vb = seg.b - head.position;
    // Angles from the aim: the segment subtends less than pi, so the swept interval is
    // [theta_a, theta_a + delta] (possibly reaching past +-pi: also tried shifted).
    const double theta_a = std::atan2(cross2(head.aim, va), head.aim.dot(va));
    const double delta = std::atan2(cross2(va, vb), va.dot(vb));
    const double lo = std::min(theta_a, theta_a + delta);
    const double hi = std::max(theta_a, theta_a + delta);
    for (const double shift : {0.0, -2.0 * kPi, 2.0 * kPi}) {
      if ((shift < 0.0 && hi <= kPi) || (shift > 0.0 && lo >= -kPi)) continue;
      // Ray j's angle is -half_angle + (j + 0.5) / rays_per_radian; one ray of padding
      // on each side against rounding.
      const double first = std::ceil((lo + shift + half_angle) * rays_per_radian - 0.5) - 1.0;
      const double past = std::floor((hi + shift + half_angle) * rays_per_radian - 0.5) + 1.0;
      const double j0 = std::max(first, 0.0), j1 = std::min(past, last);
      if (!(j0 <= j1)) continue;
      for (auto j = static_cast<std::size_t>(j0); j <= static_cast<std::size_t>(j1); ++j) {
        const double t = ray_segment(head.position, head.rays[j], seg);
        if (t < range[j]) {
          range[j] = t;
          hit_segment[j] = static_cast<int>(s);
        }
      }
    }
  }
}

// One real return of a ray (body, wall or floor), before noise and artefacts.
struct Primary {
  int slice, camera, led;
  PointSource source;  // kBody, kWall or kFloor
  int triangle;        // the body triangle hit, or -1
  double range;        // along the ray to the body hit, the wall, or above the floor point
  double end_range;    // the body hit if any, else the far wall: secondaries lie before it
  bool ray_hits_body;
};

std::string option_error(const std::string& what, double value) {
  std::ostringstream s;
  s << "simulate: " << what << " (got " << value << ")";
  return s.str();
}

}  // namespace

Status check_scanner_options(const ScannerOptions& o) {
  const auto bad = [](const std::string& what, double value) -> Status {
    return usage_error(option_error(what, value));
  };
  if (!(o.step_mm > 0.0)) return bad("step_mm must be > 0", o.step_mm);
  if (o.cameras < 1 || o.cameras > kMaxCameras) return bad("cameras must be 1..1000", o.cameras);
  if (o.leds < 1 || o.leds > kMaxLeds) return bad("leds must be 1..100000", o.leds);
  if (!(o.noise_mm >= 0.0) || !std::isfinite(o.noise_mm))
    return bad("noise_mm must be >= 0", o.noise_mm);
  if (!(o.secondary_fraction >= 0.0 && o.secondary_fraction < 1.0)) {
    return bad("secondary_fraction must be in [0, 1)", o.secondary_fraction);
  }
  if (!(o.outlier_fraction >= 0.0 && o.outlier_fraction <= 1.0)) {
    return bad("outlier_fraction must be in [0, 1]", o.outlier_fraction);
  }
  if (!(o.wall_probability >= 0.0 && o.wall_probability <= 1.0)) {
    return bad("wall_probability must be in [0, 1]", o.wall_probability);
  }
  if (!(o.floor_probability >= 0.0 && o.floor_probability <= 1.0)) {
    return bad("floor_probability must be in [0, 1]", o.floor_probability);
  }
  if (!(o.working_radius_mm > 0.0))
    return bad("working_radius_mm must be > 0", o.working_radius_mm);
  if (!(o.ring_radius_mm > o.working_radius_mm) || !std::isfinite(o.ring_radius_mm)) {
    return bad("ring_radius_mm must be > working_radius_mm", o.ring_radius_mm);
  }
  if (!(o.wall_radius_mm >= o.ring_radius_mm) || !std::isfinite(o.wall_radius_mm)) {
    return bad("wall_radius_mm must be >= ring_radius_mm", o.wall_radius_mm);
  }
  if (!std::isfinite(o.working_height_mm) || o.working_height_mm / o.step_mm > kMaxSlices) {
    return bad("working_height_mm / step_mm must be at most 100000", o.working_height_mm);
  }
  return ok_status();
}

ScannerOptions booth_for(const TriMesh& mesh, const ScannerOptions& options) {
  ScannerOptions o = options;
  if (!o.fit_booth) return o;
  double top = -kInf, reach = 0.0;
  for (const Eigen::Vector3d& v : mesh.vertices) {
    if (!v.allFinite()) continue;
    top = std::max(top, v.z());
    reach = std::max(reach, v.head<2>().norm());
  }
  if (top + kBoothHeadroomMm > o.working_height_mm) {
    o.working_height_mm = std::min(top + kBoothHeadroomMm, kMaxSlices * o.step_mm);
  }
  const double grow = reach + kBoothClearanceMm - o.wall_radius_mm;
  if (grow > 0.0) {
    o.working_radius_mm += grow;
    o.ring_radius_mm += grow;
    o.wall_radius_mm += grow;
  }
  return o;
}

namespace {

// What simulate_scan's steps share: the booth and its heads, the one random stream they
// draw from in turn (so the order of the steps is the order of the draws: a seed's scan
// stays the same only if it stays), and the scan they build.
struct ScanRun {
  const TriMesh& mesh;
  const ScannerOptions& o;  // the booth (booth_for)
  double half_angle;        // of each head's fan
  const std::vector<Head>& heads;
  const std::vector<Eigen::Vector3d>& normals;  // per triangle: unit, or zero if degenerate
  Random& rng;
  SimulatedScan& scan;
  // Pass 1: the real returns, and how many of them are body hits.
  std::vector<Primary> primaries{};
  std::size_t body_count = 0;
  // Pass 2: the secondaries per primary, and the outliers the selection sampling still
  // has to place among the body hits still to come.
  std::vector<int> secondaries_of{};
  std::size_t outliers_left = 0, bodies_left = 0;
};

std::vector<Eigen::Vector3d> triangle_normals(const TriMesh& mesh) {
  std::vector<Eigen::Vector3d> normals(mesh.triangles.size(), Eigen::Vector3d::Zero());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    const Eigen::Vector3d n = (mesh.vertices[tri[1]] - mesh.vertices[tri[0]])
                                  .cross(mesh.vertices[tri[2]] - mesh.vertices[tri[0]]);
    if (n.norm() > 0.0) normals[t] = n.normalized();
  }
  return normals;
}

// Pass 1: the real returns, slice by slice, head by head, LED by LED.
void cast_primaries(ScanRun& run, const std::vector<std::vector<int>>& by_slice) {
  const ScannerOptions& o = run.o;
  Random& rng = run.rng;
  std::vector<Primary>& primaries = run.primaries;
  std::vector<Segment> segments;
  std::vector<double> range;
  std::vector<int> hit_segment;
  for (int k = 0; k < run.scan.slices; ++k) {
    const double h = slice_height(k, o.step_mm);
    const bool floor_slice = o.walls && h < kFloorSliceHeightMm;
    cut_slice(run.mesh, by_slice[static_cast<std::size_t>(k)], h, segments);
    if (segments.empty() && !o.walls) continue;
    for (int i = 0; i < o.cameras; ++i) {
      const Head& head = run.heads[static_cast<std::size_t>(i)];
      cast_fan(head, segments, run.half_angle, range, hit_segment);
      for (int j = 0; j < o.leds; ++j) {
        const auto jj = static_cast<std::size_t>(j);
        const bool hit = hit_segment[jj] >= 0;
        const double end_range = hit ? range[jj] : head.wall_range[jj];
        if (floor_slice && rng.chance(o.floor_probability)) {
          const double along = rng.uniform(kFloorNearFraction, 1.0) * end_range;
          primaries.push_back({k, i, j, PointSource::kFloor, -1, along, end_range, hit});
        } else if (hit) {
          const int tri = segments[static_cast<std::size_t>(hit_segment[jj])].triangle;
          primaries.push_back({k, i, j, PointSource::kBody, tri, range[jj], end_range, true});
          ++run.body_count;
        } else if (o.walls && rng.chance(o.wall_probability)) {
          primaries.push_back({k, i, j, PointSource::kWall, -1, end_range, end_range, false});
        }
      }
    }
  }
}

// The artefacts' counts and the secondaries' rays; returns the scan's point count.
std::size_t plan_artefacts(ScanRun& run) {
  const ScannerOptions& o = run.o;
  const std::vector<Primary>& primaries = run.primaries;
  // Artefact counts: secondaries are extra points, `secondary_fraction` of the total;
  // outliers replace body hits, `outlier_fraction` of the total.
  const auto primary_count = static_cast<double>(primaries.size());
  const auto secondary_count = static_cast<std::size_t>(
      std::llround(o.secondary_fraction / (1.0 - o.secondary_fraction) * primary_count));
  const std::size_t total = primaries.size() + secondary_count;
  const std::size_t outlier_count = std::min(
      run.body_count, static_cast<std::size_t>(std::llround(o.outlier_fraction * double(total))));

  // Secondary reflections go to rays of real returns chosen uniformly (with repeats).
  std::vector<int>& secondaries_of = run.secondaries_of;
  secondaries_of.assign(primaries.size(), 0);
  if (!primaries.empty()) {
    for (std::size_t s = 0; s < secondary_count; ++s)
      ++secondaries_of[run.rng.below(primaries.size())];
  }
  run.outliers_left = outlier_count;
  run.bodies_left = run.body_count;
  return total;
}

void emit(SimulatedScan& scan, const Eigen::Vector3d& p, double intensity, PointSource source,
          const Eigen::Vector3d& origin, int k) {
  scan.cloud.positions.push_back(p);
  scan.cloud.intensity.push_back(static_cast<float>(std::clamp(intensity, 0.0, 1.0)));
  scan.source.push_back(source);
  scan.ray_origin.push_back(origin);
  scan.slice.push_back(k);
}

// A body hit at `p` (noise added), ray direction d: a body point, or one of the outliers.
void emit_body_hit(ScanRun& run, const Primary& pr, const Eigen::Vector2d& d,
                   const Eigen::Vector3d& p, const Eigen::Vector3d& origin) {
  Random& rng = run.rng;
  // Selection sampling: exactly outlier_count of the body hits, uniformly.
  const bool outlier = rng.uniform() * static_cast<double>(run.bodies_left--) <
                       static_cast<double>(run.outliers_left);
  if (outlier) {
    --run.outliers_left;
    const double offset = rng.uniform(kOutlierMinMm, kOutlierMaxMm);
    const Eigen::Vector2d dir = rotate(-d, rng.uniform(-kOutlierMaxAngle, kOutlierMaxAngle));
    const Eigen::Vector3d q = p + offset * Eigen::Vector3d(dir.x(), dir.y(), 0.0);
    emit(run.scan, q, rng.uniform(kOutlierIntensityMin, kOutlierIntensityMax),
         PointSource::kOutlier, origin, pr.slice);
  } else {
    const double cos_incidence = std::abs(
        run.normals[static_cast<std::size_t>(pr.triangle)].dot(Eigen::Vector3d(d.x(), d.y(), 0.0)));
    const double intensity = kBodyIntensityBase + kBodyIntensityPerCos * cos_incidence +
                             kBodyIntensitySigma * rng.normal();
    emit(run.scan, p, std::max(intensity, kBodyIntensityMin), PointSource::kBody, origin, pr.slice);
  }
}

// Pass 2 for primary n: its point with noise (or as an outlier), then its secondaries.
void emit_primary(ScanRun& run, std::size_t n) {
  const ScannerOptions& o = run.o;
  Random& rng = run.rng;
  const Primary& pr = run.primaries[n];
  const Head& head = run.heads[static_cast<std::size_t>(pr.camera)];
  const Eigen::Vector2d& d = head.rays[static_cast<std::size_t>(pr.led)];
  const double h = slice_height(pr.slice, o.step_mm);
  const Eigen::Vector3d origin(head.position.x(), head.position.y(), h);
  const auto on_ray = [&](double t) {
    const Eigen::Vector2d q = head.position + t * d;
    return Eigen::Vector3d(q.x(), q.y(), h);
  };
  switch (pr.source) {
    case PointSource::kBody:
      emit_body_hit(run, pr, d, on_ray(pr.range + o.noise_mm * rng.normal()), origin);
      break;
    case PointSource::kWall: {
      // The intensity drawn first, then the noise: once one call's two arguments, whose order
      // was the compiler's (GCC the intensity first, Clang the noise), so that a seed gave
      // Clang builds other scans. GCC's scans are as they were.
      const double intensity = rng.uniform(kStructureIntensityMin, kStructureIntensityMax);
      const double noise = o.noise_mm * rng.normal();
      emit(run.scan, on_ray(pr.range + noise), intensity, PointSource::kWall, origin, pr.slice);
      break;
    }
    case PointSource::kFloor: {
      Eigen::Vector3d p = on_ray(pr.range);
      p.z() = o.noise_mm * rng.normal();
      emit(run.scan, p, rng.uniform(kStructureIntensityMin, kStructureIntensityMax),
           PointSource::kFloor, origin, pr.slice);
      break;
    }
    default:
      assert(false && "a primary is a body, wall or floor return");
  }
  const double far = pr.end_range + (pr.ray_hits_body ? kSecondaryBeyondBodyMm : 0.0);
  for (int s = 0; s < run.secondaries_of[n]; ++s) {
    const double t = rng.uniform(kSecondaryNearFraction * pr.end_range, far);
    emit(run.scan, on_ray(t), rng.uniform(kSecondaryIntensityMin, kSecondaryIntensityMax),
         PointSource::kSecondary, origin, pr.slice);
  }
}

}  // namespace

SimulatedScan simulate_scan(const TriMesh& mesh, const ScannerOptions& options) {
  assert(check_scanner_options(options).ok());
  const ScannerOptions o = booth_for(mesh, options);
  const double half_angle = std::asin(o.working_radius_mm / o.ring_radius_mm);
  const std::vector<Head> heads = make_heads(o, half_angle);
  SimulatedScan scan;
  scan.booth = o;
  scan.slices = slice_count(o);
  const std::vector<std::vector<int>> by_slice = triangles_by_slice(mesh, scan.slices, o.step_mm);
  const std::vector<Eigen::Vector3d> normals = triangle_normals(mesh);
  Random rng(o.seed);
  ScanRun run{mesh, o, half_angle, heads, normals, rng, scan};

  cast_primaries(run, by_slice);
  const std::size_t total = plan_artefacts(run);

  scan.cloud.positions.reserve(total);
  scan.cloud.intensity.reserve(total);
  scan.source.reserve(total);
  scan.ray_origin.reserve(total);
  scan.slice.reserve(total);

  // Pass 2: noise and artefacts, in output order.
  for (std::size_t n = 0; n < run.primaries.size(); ++n) emit_primary(run, n);
  assert(run.outliers_left == 0);
  return scan;
}

}  // namespace bodyskin
