// Tests of the virtual body-line scanner against independent geometry (scan_oracles.h):
// exact point-triangle distances, brute-force 3D ray casts, and the scanner geometry
// the brief gives (slices at (k + 0.5) * step, heads on the ring, fans spanning the
// working circle).
#include "simulate/body_line_scanner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/axes.h"
#include "io/mesh_reader.h"
#include "scan_oracles.h"
#include "simulate/placement.h"

namespace bodyskin {
namespace {

using test::kPi;

// With noise and artefacts off a point is the exact intersection of a ray with a
// triangle; coordinates are ~1e3 mm, so rounding leaves ~1e-12 mm. 1e-6 mm leaves
// room for the oracle's own rounding and nothing for a wrong hit.
constexpr double kOnMeshMm = 1e-6;
// Slice heights are (k + 0.5) * step computed the same way; any other source of z
// would be off by far more.
constexpr double kSliceZTolMm = 1e-9;
// Geometric identities of the heads and fans (angles, radii) hold to rounding.
constexpr double kGeometryTol = 1e-9;
// Range noise: 6 sigma, never exceeded by the ~1e5 draws of one scan (P = 2e-9 each).
constexpr double kNoiseSigmas = 6.0;
// Statistical checks allow this many standard errors (P < 6e-7 of a false failure; the
// seeds are fixed, so a pass is reproducible, and a wrong model is off by far more).
constexpr double kStandardErrors = 5.0;

ScannerOptions exact_options() {
  ScannerOptions o;
  o.noise_mm = 0.0;
  o.secondary_fraction = 0.0;
  o.outlier_fraction = 0.0;
  o.walls = false;
  return o;
}

std::size_t count_of(const SimulatedScan& s, PointSource source) {
  return static_cast<std::size_t>(std::count(s.source.begin(), s.source.end(), source));
}

double as_double(std::size_t n) { return static_cast<double>(n); }

double slice_z(int k, double step) { return (k + 0.5) * step; }

// Angle of direction v from the aim of the head at `origin` (aimed at the axis).
double angle_from_aim(const Eigen::Vector3d& origin, const Eigen::Vector3d& p) {
  const Eigen::Vector2d aim = -origin.head<2>(), v = p.head<2>() - origin.head<2>();
  return std::atan2(aim.x() * v.y() - aim.y() * v.x(), aim.dot(v));
}

// Camera index of a head position (heads at angle 2*pi*i/cameras).
int camera_of(const Eigen::Vector3d& origin, int cameras) {
  double a = std::atan2(origin.y(), origin.x());
  if (a < 0) a += 2 * kPi;
  return static_cast<int>(std::lround(a / (2 * kPi / cameras))) % cameras;
}

// The off-centre cylinder most tests scan.
constexpr double kCylRadius = 150.0, kCylZ0 = 40.0, kCylZ1 = 1040.0;
constexpr int kCylSides = 64;
const Eigen::Vector2d kCylCentre(23.0, -17.0);
TriMesh test_cylinder() {
  return test::make_cylinder(kCylCentre, kCylRadius, kCylZ0, kCylZ1, kCylSides, 0.1);
}

TEST(BodyLineScanner, CylinderPointsLieExactlyOnTheMesh) {
  const TriMesh mesh = test_cylinder();
  ASSERT_NEAR(mesh_volume(mesh),
              test::cylinder_prism_volume(kCylRadius, kCylZ1 - kCylZ0, kCylSides),
              1e-6 * mesh_volume(mesh));  // closed and facing outwards
  const ScannerOptions o = exact_options();
  const SimulatedScan scan = simulate_scan(mesh, o);
  ASSERT_GT(scan.cloud.size(), 10000u);
  ASSERT_EQ(scan.source.size(), scan.cloud.size());
  ASSERT_EQ(scan.cloud.intensity.size(), scan.cloud.size());
  ASSERT_EQ(scan.ray_origin.size(), scan.cloud.size());
  ASSERT_EQ(scan.slice.size(), scan.cloud.size());

  const test::NearTriangles near(mesh, 50.0, 1.0);
  // The sides are chords of the circle: radial distance between r cos(pi/n) (mid-side,
  // the sagitta r (1 - cos(pi/n)) = 0.18 mm inside) and r (at the vertices).
  const double inner = kCylRadius * std::cos(kPi / kCylSides);
  double worst = 0, min_radial = test::kInf, max_radial = 0;
  std::set<int> slices;
  for (std::size_t i = 0; i < scan.cloud.size(); ++i) {
    const Eigen::Vector3d& p = scan.cloud.positions[i];
    ASSERT_EQ(scan.source[i], PointSource::kBody);
    worst = std::max(worst, near.distance(p));
    const double radial = (p.head<2>() - kCylCentre).norm();
    min_radial = std::min(min_radial, radial);
    max_radial = std::max(max_radial, radial);
    slices.insert(scan.slice[i]);
  }
  EXPECT_LE(worst, kOnMeshMm);
  EXPECT_GE(min_radial, inner - kGeometryTol);
  EXPECT_LE(max_radial, kCylRadius + kGeometryTol);
  // The points really sample the polygon, not only its vertices or mid-sides.
  EXPECT_GT(max_radial - min_radial, 0.8 * (kCylRadius - inner));
  // Slices at 42.5 .. 1037.5 mm cut the side (k = 8 .. 207), and every one has points.
  EXPECT_EQ(slices.size(), 200u);
  EXPECT_EQ(*slices.begin(), 8);
  EXPECT_EQ(*slices.rbegin(), 207);
}

TEST(BodyLineScanner, EllipsoidPointsLieExactlyOnTheMesh) {
  const Eigen::Vector3d centre(10, 5, 600), radii(180, 120, 400);
  const TriMesh mesh = test::make_ellipsoid(centre, radii, 60, 120);
  const double exact_volume = 4.0 / 3.0 * kPi * radii.prod();
  ASSERT_GT(mesh_volume(mesh), 0.99 * exact_volume);  // closed, outwards, fine
  ASSERT_LT(mesh_volume(mesh), exact_volume);         // inscribed
  const SimulatedScan scan = simulate_scan(mesh, exact_options());
  ASSERT_GT(scan.cloud.size(), 5000u);
  const test::NearTriangles near(mesh, 30.0, 1.0);
  double worst = 0;
  for (const Eigen::Vector3d& p : scan.cloud.positions) worst = std::max(worst, near.distance(p));
  EXPECT_LE(worst, kOnMeshMm);
  // Nearly all the height is scanned (slices 40 and 199, at 202.5 and 997.5 mm, cut the
  // ellipsoid 2.5 mm from its poles, where it is ~40 mm across: a ray may miss there).
  const auto [lo, hi] = std::minmax_element(scan.slice.begin(), scan.slice.end());
  EXPECT_GE(*lo, 40);
  EXPECT_LE(*lo, 42);
  EXPECT_LE(*hi, 199);
  EXPECT_GE(*hi, 197);
}

// Regression guard for the plane-through-vertex case: rings of vertices exactly on slice
// planes (every 5th slice) and caps in slice planes. A vertex on the plane counts as
// above it, so each triangle gives one segment or none: a prism's slices must all be
// the same polygon, whether or not they pass through a ring, with one point per ray hit
// and nothing from the caps.
TEST(BodyLineScanner, VerticesOnSlicePlanesAreNotDegenerate) {
  ScannerOptions o = exact_options();
  // Rings every 25 mm from 42.5 (slice 8) to 1042.5 mm (slice 208).
  const TriMesh mesh =
      test::make_cylinder(kCylCentre, kCylRadius, 42.5, 1042.5, kCylSides, 0.1, 40);
  ASSERT_EQ(std::fmod(42.5, o.step_mm), 2.5);
  const SimulatedScan scan = simulate_scan(mesh, o);
  std::map<int, std::vector<std::pair<double, double>>> xy;  // slice -> sorted point xy
  for (std::size_t i = 0; i < scan.cloud.size(); ++i) {
    xy[scan.slice[i]].emplace_back(scan.cloud.positions[i].x(), scan.cloud.positions[i].y());
  }
  const test::NearTriangles near(mesh, 50.0, 1.0);
  double worst = 0;
  for (const Eigen::Vector3d& p : scan.cloud.positions) worst = std::max(worst, near.distance(p));
  EXPECT_LE(worst, kOnMeshMm);
  // The bottom slice touches only the bottom ring and cap (all on or above): no points;
  // the top slice cuts the side exactly at the top ring.
  ASSERT_EQ(xy.size(), 200u);
  EXPECT_EQ(xy.begin()->first, 9);
  EXPECT_EQ(xy.rbegin()->first, 208);
  auto reference = xy.at(10);  // a slice between rings
  std::sort(reference.begin(), reference.end());
  for (auto& [k, points] : xy) {
    std::sort(points.begin(), points.end());
    ASSERT_EQ(points.size(), reference.size()) << "slice " << k;
    for (std::size_t i = 0; i < points.size(); ++i) {
      EXPECT_NEAR(points[i].first, reference[i].first, kGeometryTol) << "slice " << k;
      EXPECT_NEAR(points[i].second, reference[i].second, kGeometryTol) << "slice " << k;
    }
  }
}

TEST(BodyLineScanner, SliceSpacingAndPointsPerSlice) {
  ScannerOptions o = exact_options();
  o.step_mm = 7.0;
  o.cameras = 6;
  o.leds = 20;
  o.working_height_mm = 1000.0;
  o.fit_booth = false;  // the slices as given, though the cylinder reaches 1040 mm
  // (k + 0.5) * 7 <= 1000 for k = 0 .. 142.
  constexpr int kSlices = 143;
  const int rays_per_slice = o.cameras * o.leds;

  const SimulatedScan scan = simulate_scan(test_cylinder(), o);
  EXPECT_EQ(scan.slices, kSlices);
  std::map<int, int> per_slice;
  for (std::size_t i = 0; i < scan.cloud.size(); ++i) {
    ASSERT_GE(scan.slice[i], 0);
    ASSERT_LT(scan.slice[i], kSlices);
    EXPECT_NEAR(scan.cloud.positions[i].z(), slice_z(scan.slice[i], o.step_mm), kSliceZTolMm);
    ++per_slice[scan.slice[i]];
  }
  for (const auto& [k, n] : per_slice) EXPECT_LE(n, rays_per_slice) << "slice " << k;
  // Slices at 45.5 .. 997.5 mm (k = 6 .. 142) cut the cylinder (40 .. 1040 mm).
  EXPECT_EQ(per_slice.size(), 137u);

  // A polygon whose inscribed circle (520 cos(pi/96) = 519.7 mm) contains the working
  // circle: every ray hits, so every slice has exactly cameras * leds points, each head
  // LEDs at the fan angles -a + 2a (j + 0.5) / leds, a = asin(500 / 750).
  const TriMesh wide = test::make_cylinder({0, 0}, 520.0, -10.0, 1010.0, 96);
  const SimulatedScan full = simulate_scan(wide, o);
  EXPECT_EQ(full.slices, kSlices);
  ASSERT_EQ(full.cloud.size(), static_cast<std::size_t>(kSlices * rays_per_slice));
  const double half = std::asin(o.working_radius_mm / o.ring_radius_mm);
  std::map<std::pair<int, int>, std::set<int>> leds_seen;  // (slice, camera) -> LEDs
  for (std::size_t i = 0; i < full.cloud.size(); ++i) {
    const Eigen::Vector3d& origin = full.ray_origin[i];
    const int k = full.slice[i];
    EXPECT_NEAR(origin.head<2>().norm(), o.ring_radius_mm, kGeometryTol);
    EXPECT_NEAR(origin.z(), slice_z(k, o.step_mm), kSliceZTolMm);
    const int camera = camera_of(origin, o.cameras);
    const double phi = 2 * kPi * camera / o.cameras;
    EXPECT_NEAR(
        (origin.head<2>() - o.ring_radius_mm * Eigen::Vector2d(std::cos(phi), std::sin(phi)))
            .norm(),
        0.0, kGeometryTol);
    const double j =
        (angle_from_aim(origin, full.cloud.positions[i]) + half) / (2 * half) * o.leds - 0.5;
    EXPECT_NEAR(j, std::round(j), 1e-6);
    leds_seen[{k, camera}].insert(static_cast<int>(std::lround(j)));
  }
  EXPECT_EQ(leds_seen.size(), static_cast<std::size_t>(kSlices * o.cameras));
  for (const auto& [key, leds] : leds_seen) {
    ASSERT_EQ(leds.size(), static_cast<std::size_t>(o.leds));
    EXPECT_EQ(*leds.begin(), 0);
    EXPECT_EQ(*leds.rbegin(), o.leds - 1);
  }
}

TEST(BodyLineScanner, NearerCylinderOccludesTheFarther) {
  // Two parallel cylinders on the X axis. From the head at +X (camera 0, 750 mm out)
  // the near one (at +200, subtending asin(120/550) = 12.6 deg) hides the far one (at
  // -200, asin(120/950) = 7.3 deg) completely.
  const Eigen::Vector2d far_c(-200, 0), near_c(200, 0);
  constexpr double r = 120;
  const TriMesh far = test::make_cylinder(far_c, r, 30, 630, 48);
  const TriMesh pair = test::merge(far, test::make_cylinder(near_c, r, 30, 630, 48));
  ScannerOptions o = exact_options();
  o.working_height_mm = 700;
  const SimulatedScan scan = simulate_scan(pair, o);
  const SimulatedScan alone = simulate_scan(far, o);
  ASSERT_GT(scan.cloud.size(), 5000u);

  // Every point is the first hit of its ray: a brute-force 3D cast over all triangles
  // from the head towards the point finds nothing nearer.
  double worst = 0;
  for (std::size_t i = 0; i < scan.cloud.size(); ++i) {
    const Eigen::Vector3d& o3 = scan.ray_origin[i];
    const Eigen::Vector3d v = scan.cloud.positions[i] - o3;
    const double t = test::first_hit(o3, v.normalized(), pair);
    worst = std::max(worst, std::abs(t - v.norm()));
  }
  EXPECT_LE(worst, kOnMeshMm);

  const auto on_far = [&](const Eigen::Vector3d& p) {
    return (p.head<2>() - far_c).norm() < r + 1;
  };
  const auto far_points = [&](const SimulatedScan& s, int camera) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < s.cloud.size(); ++i) {
      if (on_far(s.cloud.positions[i]) &&
          (camera < 0 || camera_of(s.ray_origin[i], o.cameras) == camera))
        ++n;
    }
    return n;
  };
  // Camera 0 sees the far cylinder alone with ~14.5 / 2.6 deg = 5-6 rays in each of the
  // 120 slices, the opposite head with ~25 / 2.6 = 9-10 rays per slice.
  EXPECT_GT(far_points(alone, 0), 500u);
  EXPECT_EQ(far_points(scan, 0), 0u);     // ...but not behind the near one
  EXPECT_GT(far_points(scan, 4), 1000u);  // the opposite head still does
  EXPECT_LT(far_points(scan, -1), far_points(alone, -1));
}

// The cylinder at default settings (noise 1 mm, all artefacts), and a second seed.
const SimulatedScan& noisy_scan(std::uint64_t seed) {
  static std::map<std::uint64_t, SimulatedScan> scans;
  auto it = scans.find(seed);
  if (it == scans.end()) {
    ScannerOptions o;
    o.seed = seed;
    it = scans.emplace(seed, simulate_scan(test_cylinder(), o)).first;
  }
  return it->second;
}

TEST(BodyLineScanner, RangeNoiseHasTheAskedSigma) {
  const ScannerOptions o;
  ASSERT_EQ(o.noise_mm, 1.0);
  const TriMesh mesh = test_cylinder();
  const SimulatedScan& scan = noisy_scan(o.seed);
  // Signed range error: the measured range minus the true first hit along the same ray
  // (noise moves a point along its ray, so the ray is the direction to the point).
  std::vector<double> err;
  for (std::size_t i = 0; i < scan.cloud.size(); ++i) {
    if (scan.source[i] != PointSource::kBody) continue;
    const Eigen::Vector3d v = scan.cloud.positions[i] - scan.ray_origin[i];
    err.push_back(v.norm() - test::first_hit(scan.ray_origin[i], v.normalized(), mesh));
  }
  const double n = static_cast<double>(err.size());
  ASSERT_GT(n, 10000);
  double sum = 0, sum2 = 0, worst = 0;
  for (double e : err) {
    sum += e;
    worst = std::max(worst, std::abs(e));
  }
  const double mean = sum / n;
  for (double e : err) sum2 += (e - mean) * (e - mean);
  const double sd = std::sqrt(sum2 / (n - 1));
  // Standard errors of a normal sample: sigma / sqrt(n) for the mean, sigma /
  // sqrt(2 (n - 1)) for the standard deviation (0.006 mm at n = 14000).
  EXPECT_NEAR(mean, 0.0, kStandardErrors * o.noise_mm / std::sqrt(n));
  EXPECT_NEAR(sd, o.noise_mm, kStandardErrors * o.noise_mm / std::sqrt(2 * (n - 1)));
  EXPECT_LE(worst, kNoiseSigmas * o.noise_mm);
  // Noise is along the (horizontal) ray: slices stay exact.
  for (std::size_t i = 0; i < scan.cloud.size(); ++i) {
    if (scan.source[i] == PointSource::kFloor) continue;
    ASSERT_NEAR(scan.cloud.positions[i].z(), slice_z(scan.slice[i], o.step_mm), kSliceZTolMm);
  }
}

TEST(BodyLineScanner, ArtefactFractionsAndIntensities) {
  const ScannerOptions o;
  const TriMesh mesh = test_cylinder();
  const SimulatedScan& scan = noisy_scan(o.seed);
  const double n = static_cast<double>(scan.cloud.size());
  ASSERT_GT(n, 30000);
  // The counts are set exactly (secondary = f / (1 - f) x real returns, outliers = f x
  // total, each rounded to a whole point): the fractions are right to 1 / n.
  EXPECT_NEAR(as_double(count_of(scan, PointSource::kSecondary)) / n, o.secondary_fraction,
              1.0 / n);
  EXPECT_NEAR(as_double(count_of(scan, PointSource::kOutlier)) / n, o.outlier_fraction, 1.0 / n);
  EXPECT_GT(count_of(scan, PointSource::kOutlier), 50u);

  const double wall_sigma = kNoiseSigmas * o.noise_mm;
  const test::NearTriangles near(mesh, 50.0, 50.0);
  float body_min = 1, secondary_max = 0;
  std::size_t outliers_in_front = 0;
  std::map<int, int> returns_per_slice;  // body, outlier, wall, floor: one per ray at most
  for (std::size_t i = 0; i < scan.cloud.size(); ++i) {
    const Eigen::Vector3d& p = scan.cloud.positions[i];
    const Eigen::Vector3d& origin = scan.ray_origin[i];
    const float intensity = scan.cloud.intensity[i];
    ASSERT_GE(intensity, 0.0f);
    ASSERT_LE(intensity, 1.0f);
    const double z = slice_z(scan.slice[i], o.step_mm);
    switch (scan.source[i]) {
      case PointSource::kBody:
        body_min = std::min(body_min, intensity);
        ++returns_per_slice[scan.slice[i]];
        break;
      case PointSource::kSecondary:
        secondary_max = std::max(secondary_max, intensity);
        EXPECT_GE(intensity, 0.02f);
        EXPECT_LE(intensity, 0.2f);
        EXPECT_LE((p - origin).norm(), 2 * o.wall_radius_mm);  // on the ray, inside the booth
        break;
      case PointSource::kOutlier: {
        EXPECT_GE(intensity, 0.85f);
        const double d = near.distance(p);  // near the body: 5-40 mm from a hit, plus noise
        EXPECT_LE(d, 40.0 + wall_sigma);
        const Eigen::Vector3d v = p - origin;
        if (test::first_hit(origin, v.normalized(), mesh) > v.norm()) ++outliers_in_front;
        ++returns_per_slice[scan.slice[i]];
        break;
      }
      case PointSource::kWall:
        EXPECT_NEAR(p.head<2>().norm(), o.wall_radius_mm, wall_sigma);
        EXPECT_GE(intensity, 0.3f);
        EXPECT_LE(intensity, 0.7f);
        ++returns_per_slice[scan.slice[i]];
        break;
      case PointSource::kFloor:
        EXPECT_LT(z, 12.0);
        EXPECT_LE(std::abs(p.z()), wall_sigma);
        EXPECT_LE(p.head<2>().norm(), o.wall_radius_mm);
        EXPECT_GE(intensity, 0.3f);
        EXPECT_LE(intensity, 0.7f);
        ++returns_per_slice[scan.slice[i]];
        break;
    }
  }
  // An intensity threshold separates secondary reflections from the body (paper, 3).
  EXPECT_LT(secondary_max, body_min);
  // Outliers are displaced towards the head (within 20 degrees of the ray): nearly all
  // lie in front of the surface; only near-grazing hits can push one inside.
  EXPECT_GE(as_double(outliers_in_front), 0.9 * as_double(count_of(scan, PointSource::kOutlier)));
  for (const auto& [k, returns] : returns_per_slice) EXPECT_LE(returns, o.cameras * o.leds);

  // Walls: a ray missing the body returns a wall point with probability 0.25. Rays of
  // slices at or above 12 mm (no floor) that missed: all of them minus the body hits.
  int floor_slices = 0;
  while (slice_z(floor_slices, o.step_mm) < 12.0) ++floor_slices;
  ASSERT_EQ(floor_slices, 2);
  std::size_t hits = 0, walls = 0, floors = 0;
  for (std::size_t i = 0; i < scan.cloud.size(); ++i) {
    if (scan.slice[i] < floor_slices) {
      floors += scan.source[i] == PointSource::kFloor;
      continue;
    }
    hits += scan.source[i] == PointSource::kBody || scan.source[i] == PointSource::kOutlier;
    walls += scan.source[i] == PointSource::kWall;
  }
  const double rays = double(o.cameras * o.leds);
  const double misses = (scan.slices - floor_slices) * rays - double(hits);
  const auto binomial_se = [](double p, double trials) { return std::sqrt(p * (1 - p) / trials); };
  EXPECT_NEAR(as_double(walls) / misses, o.wall_probability,
              kStandardErrors * binomial_se(o.wall_probability, misses));
  // Floor: each ray of the floor slices (the cylinder starts at 40 mm) with probability 0.3.
  const double floor_rays = floor_slices * rays;
  EXPECT_NEAR(as_double(floors) / floor_rays, o.floor_probability,
              kStandardErrors * binomial_se(o.floor_probability, floor_rays));
}

// Outliers replace body hits, so there are never more than body hits (the rest of the
// fraction is not made up from other points): with outlier_fraction 1 every body hit is
// one, displaced 5-40 mm from where the exact scan puts it, on the same ray.
TEST(BodyLineScanner, OutliersAreAtMostTheBodyHits) {
  ScannerOptions o = exact_options();
  const TriMesh mesh = test_cylinder();
  const SimulatedScan exact = simulate_scan(mesh, o);
  o.outlier_fraction = 1.0;
  const SimulatedScan all = simulate_scan(mesh, o);
  ASSERT_GT(exact.cloud.size(), 1000u);
  ASSERT_EQ(all.cloud.size(), exact.cloud.size());
  EXPECT_EQ(count_of(all, PointSource::kBody), 0u);
  EXPECT_EQ(count_of(all, PointSource::kOutlier), count_of(exact, PointSource::kBody));
  EXPECT_EQ(all.slice, exact.slice);
  EXPECT_EQ(all.ray_origin, exact.ray_origin);
  for (std::size_t i = 0; i < all.cloud.size(); ++i) {
    const double d = (all.cloud.positions[i] - exact.cloud.positions[i]).norm();
    ASSERT_GE(d, 5.0 - kOnMeshMm) << i;
    ASSERT_LE(d, 40.0 + kOnMeshMm) << i;
    ASSERT_GE(all.cloud.intensity[i], 0.85f) << i;
  }
}

TEST(BodyLineScanner, DeterministicForASeed) {
  ScannerOptions o;
  const SimulatedScan& a = noisy_scan(o.seed);
  const SimulatedScan again = simulate_scan(test_cylinder(), o);
  ASSERT_EQ(a.cloud.size(), again.cloud.size());
  EXPECT_EQ(a.cloud.positions, again.cloud.positions);
  EXPECT_EQ(a.cloud.intensity, again.cloud.intensity);
  EXPECT_EQ(a.source, again.source);
  EXPECT_EQ(a.slice, again.slice);
  EXPECT_EQ(a.ray_origin, again.ray_origin);

  const SimulatedScan& b = noisy_scan(o.seed + 1);
  std::size_t same = 0;
  const std::size_t n = std::min(a.cloud.size(), b.cloud.size());
  for (std::size_t i = 0; i < n; ++i) same += a.cloud.positions[i] == b.cloud.positions[i];
  EXPECT_LT(same, n / 100) << "another seed gives another scan";
}

TEST(BodyLineScanner, EmptySceneGivesOnlyTheBooth) {
  ScannerOptions o;
  const SimulatedScan scan = simulate_scan(TriMesh{}, o);
  EXPECT_EQ(scan.slices, 420);  // (k + 0.5) * 5 <= 2100 for k = 0 .. 419
  EXPECT_EQ(count_of(scan, PointSource::kBody), 0u);
  EXPECT_EQ(count_of(scan, PointSource::kOutlier), 0u);  // no body hit to displace
  EXPECT_GT(count_of(scan, PointSource::kWall), 0u);
  EXPECT_GT(count_of(scan, PointSource::kFloor), 0u);
  o.walls = false;
  EXPECT_TRUE(simulate_scan(TriMesh{}, o).cloud.empty());
}

TEST(BodyLineScanner, OptionsOutOfRangeAreUsageErrors) {
  EXPECT_TRUE(check_scanner_options(ScannerOptions{}).ok());
  const auto rejected = [](ScannerOptions o, const std::string& field) {
    const Status s = check_scanner_options(o);
    if (s.ok()) return ::testing::AssertionFailure() << field << " accepted";
    if (s.error().code != ExitCode::kUsage) return ::testing::AssertionFailure() << "not kUsage";
    if (s.error().message.find(field) == std::string::npos) {
      return ::testing::AssertionFailure()
             << "message does not name " << field << ": " << s.error().message;
    }
    return ::testing::AssertionSuccess();
  };
  ScannerOptions o;
  o.step_mm = 0;
  EXPECT_TRUE(rejected(o, "step_mm"));
  o = {};
  o.cameras = 0;
  EXPECT_TRUE(rejected(o, "cameras"));
  o = {};
  o.leds = -3;
  EXPECT_TRUE(rejected(o, "leds"));
  o = {};
  o.noise_mm = -1;
  EXPECT_TRUE(rejected(o, "noise_mm"));
  o = {};
  o.secondary_fraction = 1.0;
  EXPECT_TRUE(rejected(o, "secondary_fraction"));
  o = {};
  o.outlier_fraction = 1.5;
  EXPECT_TRUE(rejected(o, "outlier_fraction"));
  o = {};
  o.ring_radius_mm = o.working_radius_mm;
  EXPECT_TRUE(rejected(o, "ring_radius_mm"));
  o = {};
  o.wall_radius_mm = 700;
  EXPECT_TRUE(rejected(o, "wall_radius_mm"));
  o = {};
  o.working_height_mm = 1e9;
  EXPECT_TRUE(rejected(o, "working_height_mm"));
}

// The ground-truth MakeHuman bodies of tests/data/bodies (metres, Y up), with the area and
// volume of their README's table.
struct TruthBody {
  const char* file;
  double area_m2;
  double volume_m3;
};

void PrintTo(const TruthBody& body, std::ostream* os) { *os << body.file; }

class TruthBodies : public ::testing::TestWithParam<TruthBody> {};

TEST_P(TruthBodies, AreaVolumeAndScan) {
  const TruthBody& body = GetParam();
  const std::filesystem::path dir = BODYSKIN_BODIES_DIR;
  Result<TriMesh> read = read_mesh((dir / body.file).string());
  ASSERT_TRUE(read.ok()) << read.error().message;
  TriMesh mesh = std::move(read).value();
  ASSERT_TRUE(normalize_axes(mesh.vertices, Units::kMetres, UpAxis::kY).ok());

  // The table rounds area to 1e-4 m2 and volume to 1e-5 m3.
  EXPECT_NEAR(mesh_area(mesh) / 1e6, body.area_m2, 0.5e-4 + 1e-9);
  EXPECT_NEAR(mesh_volume(mesh) / 1e9, body.volume_m3, 0.5e-5 + 1e-12);

  // Stand it in the scanner as the CLI does: footprint centred, feet on the floor.
  const Bounds b = bounds_of(mesh.vertices);
  const Eigen::Vector3d shift(0.5 * (b.min.x() + b.max.x()), 0.5 * (b.min.y() + b.max.y()),
                              b.min.z());
  for (auto& v : mesh.vertices) v -= shift;
  const double height = b.extent().z();
  ASSERT_GT(height, 1500.0);

  const ScannerOptions o;
  const SimulatedScan scan = simulate_scan(mesh, o);
  const int rays = o.cameras * o.leds;
  std::map<int, int> returns_per_slice;
  std::size_t body_points = 0;
  for (std::size_t i = 0; i < scan.cloud.size(); ++i) {
    const PointSource s = scan.source[i];
    if (s != PointSource::kSecondary) ++returns_per_slice[scan.slice[i]];
    body_points += s == PointSource::kBody;
  }
  for (const auto& [k, n] : returns_per_slice) EXPECT_LE(n, rays) << "slice " << k;
  // A body about 0.5 m across seen from 0.75 m fills a good part of each 1 m fan: the
  // slices through it hold between 15% and 75% of their rays' worth of body points.
  const double body_slices = height / o.step_mm;
  EXPECT_GT(body_points, 0.15 * rays * body_slices);
  EXPECT_LT(body_points, 0.75 * rays * body_slices);

  // Body points lie within the noise of the mesh (noise is along the ray, so the
  // distance to the surface is at most the range error).
  const test::NearTriangles near(mesh, 20.0, kNoiseSigmas * o.noise_mm + 0.5);
  double worst = 0;
  for (std::size_t i = 0; i < scan.cloud.size(); ++i) {
    if (scan.source[i] == PointSource::kBody)
      worst = std::max(worst, near.distance(scan.cloud.positions[i]));
  }
  EXPECT_LE(worst, kNoiseSigmas * o.noise_mm);

  // And without noise or artefacts, exactly on it, fingers and all.
  const SimulatedScan exact = simulate_scan(mesh, exact_options());
  double exact_worst = 0;
  for (const Eigen::Vector3d& p : exact.cloud.positions)
    exact_worst = std::max(exact_worst, near.distance(p));
  EXPECT_LE(exact_worst, kOnMeshMm);
}

INSTANTIATE_TEST_SUITE_P(MakeHuman, TruthBodies,
                         ::testing::Values(TruthBody{"mh_body_raw.obj", 1.6138, 0.05490},
                                           TruthBody{"mh_body_neutral.obj", 1.6125, 0.05491},
                                           TruthBody{"mh_body_female.obj", 1.4647, 0.04797},
                                           TruthBody{"mh_body_male.obj", 1.7949, 0.06332}),
                         [](const ::testing::TestParamInfo<TruthBody>& param_info) {
                           std::string name = param_info.param.file;
                           name = name.substr(8, name.size() - 12);  // mh_body_<name>.obj
                           return name;
                         });

// Issue 11, case 9: a body taller or wider than the booth. With the default fit_booth
// the slices reach over its head and the wall stands kBoothClearanceMm beyond its
// farthest point (before: a 2.3 m body lost everything above 2.1 m, and its fingertips
// were 40 mm from the wall); the sample body's booth is the default one; without
// fit_booth the booth is as given.
TEST(BodyLineScanner, BoothGrowsToATallBody) {
  const std::filesystem::path dir = BODYSKIN_BODIES_DIR;
  Result<TriMesh> read = read_mesh((dir / "mh_body_neutral.obj").string());
  ASSERT_TRUE(read.ok()) << read.error().message;
  TriMesh sample = std::move(read).value();
  ASSERT_TRUE(normalize_axes(sample.vertices, Units::kMetres, UpAxis::kY).ok());
  stand_in_scanner(sample, {});
  const ScannerOptions defaults;
  const SimulatedScan at_defaults = simulate_scan(sample, defaults);
  EXPECT_EQ(at_defaults.booth.working_height_mm, defaults.working_height_mm);
  EXPECT_EQ(at_defaults.booth.wall_radius_mm, defaults.wall_radius_mm);

  for (const double height : {2300.0, 2500.0}) {
    SCOPED_TRACE(height);
    TriMesh mesh = sample;
    stand_in_scanner(mesh, {0, 0, 0, height});
    double reach = 0;
    for (const Eigen::Vector3d& v : mesh.vertices) reach = std::max(reach, v.head<2>().norm());
    const SimulatedScan scan = simulate_scan(mesh, defaults);
    double top = 0, nearest_wall = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < scan.cloud.size(); ++i) {
      const Eigen::Vector3d& p = scan.cloud.positions[i];
      if (scan.source[i] == PointSource::kBody) top = std::max(top, p.z());
      if (scan.source[i] == PointSource::kWall)
        nearest_wall = std::min(nearest_wall, p.head<2>().norm());
    }
    EXPECT_GT(top, height - defaults.step_mm);
    EXPECT_GE(nearest_wall, reach + kBoothClearanceMm - kNoiseSigmas * defaults.noise_mm);
    EXPECT_GE(scan.booth.working_height_mm, height + kBoothHeadroomMm);
    EXPECT_TRUE(check_scanner_options(scan.booth).ok());

    ScannerOptions as_given = defaults;
    as_given.fit_booth = false;
    const SimulatedScan cut = simulate_scan(mesh, as_given);
    EXPECT_EQ(cut.booth.working_height_mm, defaults.working_height_mm);
    EXPECT_EQ(cut.slices, at_defaults.slices);
  }
}

}  // namespace
}  // namespace bodyskin
