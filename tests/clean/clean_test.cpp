// Tests of the clean stage (paper section 3.3) against the virtual body-line scanner:
// every simulated point carries its source (body, secondary reflection, outlier,
// wall, floor), so the precision and recall of each stage are measured exactly.
//
// The figures quoted beside the tolerances were measured on the MakeHuman neutral
// body over the scanner's seeds 1-20 (the tests run seed 1); the tolerances leave
// room for other seeds and small changes of the simulator, not for a wrong algorithm,
// which misses by far more.
#include "clean/clean.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "clean/clean_stages.h"
#include "core/axes.h"
#include "core/closest_point.h"
#include "io/mesh_reader.h"
#include "neutral_body.h"
#include "sanitized.h"
#include "simulate/body_line_scanner.h"
#include "simulate/placement.h"

namespace bodyskin {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kSources = 5;  // PointSource values

// ---- Tolerances (see the file comment) ----
// Walls: every wall point is 250 mm or more from the body (a circle of 800 mm around
// the axis, the hands reach 550 mm); measured: all removed in every case.
constexpr double kMinWallRecall = 0.995;
// Floor: measured 95.6-100 % (what is left lies within ~2 cm of a foot, where it is
// covered by the foot's outline from above and kept with the soles; at a 10 mm step the
// floor has ~65 points, so each one kept is 1.5 %).
constexpr double kMinFloorRecall = 0.95;
// Outliers farther than this from the skin must go...
constexpr double kFarOutlierMm = 15.0;
// ...at least this share of them: measured 93.5-99 % at defaults (the ones missed
// mostly come in pairs, which vouch for each other), 89-100 % in the variants of the
// full-size body, 81 % at worst for the 1.0 m body (~45 such outliers: one miss is 2 %).
constexpr double kMinFarOutlierRecallDefault = 0.85;
constexpr double kMinFarOutlierRecall = 0.75;
// Body points lost: measured at most 0.08 % at defaults (all by the plane test, where
// it misjudges a sharp or sparse part: fingertips, the toes of the lowest slice), 0.35 %
// in the variants, 1.0 % for the 1.0 m body with 3 mm noise (the 3.5 sigma tail of the
// noise is off the local surface, and a small body's parts are sharper at the same
// sampling).
constexpr double kMaxBodyLossDefault = 0.003;
constexpr double kMaxBodyLoss = 0.015;
// Of the points kept, at most this share may be other than body: measured 0.2 % at
// defaults (outliers within ~6 mm of the skin, which the proximity stage leaves by
// design), up to 1.1 % for the 1.0 m body: the outliers are 0.3 % of all the scan's
// points, which for a small body in a booth full of wall points is 2.4 % of its own.
constexpr double kMaxImpurityDefault = 0.005;
constexpr double kMaxImpurity = 0.015;

// ---- The body ----

// The neutral body, read once (neutral_body.h).
const std::optional<TriMesh>& neutral_body() {
  static const std::optional<TriMesh> body = load_neutral_body();
  return body;
}

#define REQUIRE_BODY()                                                                         \
  if (!neutral_body()) FAIL() << "cannot read mh_body_neutral.obj in " << BODYSKIN_BODIES_DIR; \
  static_assert(true)

// How to stand the body in the scanner: scaled to `height_mm` (0: as it is), turned by
// `turn_deg` about the Z axis, then moved `forward_mm` in the direction it faces
// (MakeHuman faces +Z in Y-up, so -Y here): the arms stay clear of the wall.
struct Placement {
  double height_mm = 0;
  double turn_deg = 0;
  double forward_mm = 0;
};

TriMesh placed_body(const Placement& where) {
  TriMesh mesh = *neutral_body();
  const double height = bounds_of(mesh.vertices).extent().z();
  const double scale = where.height_mm > 0 ? where.height_mm / height : 1.0;
  const double a = where.turn_deg * kPi / 180.0, c = std::cos(a), s = std::sin(a);
  for (auto& v : mesh.vertices) {
    const Eigen::Vector3d p = scale * v + Eigen::Vector3d(0, -where.forward_mm, 0);
    v = Eigen::Vector3d(c * p.x() - s * p.y(), s * p.x() + c * p.y(), p.z());
  }
  return mesh;
}

// ---- Distances to the mesh (for the outliers' true distance from the skin) ----

// Closest point of triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).

// Brute force over the triangles whose bounding box comes within `best` of p.
double mesh_distance(const TriMesh& mesh, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]],
                          &c = mesh.vertices[t[2]];
    const Eigen::Vector3d lo = a.cwiseMin(b).cwiseMin(c), hi = a.cwiseMax(b).cwiseMax(c);
    const double box = (lo - p).cwiseMax(p - hi).cwiseMax(0.0).norm();
    if (box >= best) continue;
    best = std::min(best, (p - closest_point_on_triangle(p, a, b, c)).norm());
  }
  return best;
}

// ---- Scoring a clean against the scan's ground truth ----

std::size_t source_index(PointSource s) { return static_cast<std::size_t>(s); }

struct Score {
  std::array<std::size_t, kSources> total{}, kept{};
  std::size_t far_outliers = 0, far_outliers_kept = 0;

  double removed_share(PointSource s) const {
    const std::size_t i = source_index(s);
    return total[i] == 0 ? 1.0 : 1.0 - double(kept[i]) / double(total[i]);
  }
  double body_loss() const { return removed_share(PointSource::kBody); }
  double far_outlier_recall() const {
    return far_outliers == 0 ? 1.0 : 1.0 - double(far_outliers_kept) / double(far_outliers);
  }
  double impurity() const {
    std::size_t all = 0;
    for (const std::size_t k : kept) all += k;
    return all == 0 ? 0.0 : 1.0 - double(kept[source_index(PointSource::kBody)]) / double(all);
  }
};

Score score(const SimulatedScan& scan, const std::vector<std::uint32_t>& kept,
            const TriMesh& mesh) {
  std::vector<bool> is_kept(scan.cloud.size(), false);
  for (const std::uint32_t i : kept) is_kept[i] = true;
  Score s;
  for (std::size_t i = 0; i < scan.cloud.size(); ++i) {
    const std::size_t k = source_index(scan.source[i]);
    ++s.total[k];
    s.kept[k] += is_kept[i];
    if (scan.source[i] == PointSource::kOutlier &&
        mesh_distance(mesh, scan.cloud.positions[i]) > kFarOutlierMm) {
      ++s.far_outliers;
      s.far_outliers_kept += is_kept[i];
    }
  }
  return s;
}

std::string describe(const Score& s) {
  char line[400];
  std::snprintf(line, sizeof line,
                "body lost %.3f%%, secondaries removed %.2f%%, walls removed %.2f%%, floor removed "
                "%.1f%%, outliers >15 mm removed %.1f%% (%zu), impurity %.3f%%",
                100 * s.body_loss(), 100 * s.removed_share(PointSource::kSecondary),
                100 * s.removed_share(PointSource::kWall),
                100 * s.removed_share(PointSource::kFloor), 100 * s.far_outlier_recall(),
                s.far_outliers, 100 * s.impurity());
  return line;
}

// The invariants of every successful clean.
void expect_consistent(const PointCloud& cloud, const CleanResult& r) {
  const CleanReport& rep = r.report;
  EXPECT_EQ(rep.input, cloud.size());
  EXPECT_EQ(rep.input, rep.low_intensity + rep.walls + rep.floor + rep.outliers + rep.kept);
  ASSERT_EQ(r.kept.size(), rep.kept);
  ASSERT_EQ(r.body.size(), rep.kept);
  EXPECT_TRUE(std::is_sorted(r.kept.begin(), r.kept.end()));
  EXPECT_TRUE(std::adjacent_find(r.kept.begin(), r.kept.end()) == r.kept.end());
  EXPECT_EQ(r.body.intensity.size(), cloud.has_intensity() ? rep.kept : 0);
  for (std::size_t k = 0; k < r.kept.size(); ++k) {
    ASSERT_LT(r.kept[k], cloud.size());
    ASSERT_EQ(r.body.positions[k], cloud.positions[r.kept[k]]);
    if (cloud.has_intensity()) {
      ASSERT_EQ(r.body.intensity[k], cloud.intensity[r.kept[k]]);
    }
  }
  if (!rep.intensity_used) {
    EXPECT_EQ(rep.low_intensity, 0u);
  }
}

CleanOptions stages(bool spatial, bool proximity) {
  CleanOptions o;
  o.spatial = spatial;
  o.proximity = proximity;
  return o;
}

CleanOptions with_min_intensity(float v) {
  CleanOptions o;
  o.min_intensity = v;
  return o;
}

ScannerOptions step_options(double step_mm) {
  ScannerOptions o;
  o.step_mm = step_mm;
  return o;
}

CleanResult clean_ok(const PointCloud& cloud, const CleanOptions& options = {}) {
  Result<CleanResult> r = clean_scan(cloud, options);
  EXPECT_TRUE(r.ok()) << r.error().message;
  if (!r.ok()) return {};
  expect_consistent(cloud, *r);
  return std::move(r).value();
}

// ---- The neutral body at the scanner's defaults (5 mm step), stage by stage ----

TEST(Clean, NeutralBodyAtDefaultsStageByStage) {
  REQUIRE_BODY();
  const TriMesh mesh = placed_body({});
  const SimulatedScan scan = simulate_scan(mesh, ScannerOptions{});
  const PointCloud& cloud = scan.cloud;

  // The stages run in sequence, so switching the later ones off isolates each.
  const CleanResult s1 = clean_ok(cloud, stages(false, false));
  const CleanResult s12 = clean_ok(cloud, stages(true, false));
  const CleanResult all = clean_ok(cloud);
  const Score a1 = score(scan, s1.kept, mesh), a12 = score(scan, s12.kept, mesh),
              a = score(scan, all.kept, mesh);
  std::cout << "[ clean    ] neutral body, defaults: " << describe(a) << "\n";

  // Stage 1: the threshold lies in the gap between the secondary reflections and every
  // real return, so it removes exactly the secondaries.
  ASSERT_TRUE(s1.report.intensity_used);
  float brightest_secondary = 0, dimmest_return = 1;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (scan.source[i] == PointSource::kSecondary) {
      brightest_secondary = std::max(brightest_secondary, cloud.intensity[i]);
    } else {
      dimmest_return = std::min(dimmest_return, cloud.intensity[i]);
    }
  }
  EXPECT_GT(s1.report.intensity_threshold, brightest_secondary);
  EXPECT_LT(s1.report.intensity_threshold, dimmest_return);
  EXPECT_EQ(a1.removed_share(PointSource::kSecondary), 1.0);
  EXPECT_EQ(s1.report.low_intensity, a1.total[source_index(PointSource::kSecondary)]);
  EXPECT_EQ(s1.report.walls + s1.report.floor + s1.report.outliers, 0u);

  // Stage 2: walls and floor; stage 2 alone takes at most 0.1 % of the body (measured:
  // none).
  EXPECT_GE(a12.removed_share(PointSource::kWall), kMinWallRecall);
  EXPECT_GE(a12.removed_share(PointSource::kFloor), 0.9);
  EXPECT_LE(a12.body_loss(), 0.001);
  EXPECT_EQ(s12.report.outliers, 0u);
  EXPECT_GT(s12.report.floor, 0u);
  // The floor is z = 0 plus 1 mm noise; its height is the median of ~130 points.
  EXPECT_NEAR(s12.report.floor_z_mm, 0.0, 0.5);

  // Stage 3 and the whole.
  EXPECT_GE(a.far_outlier_recall(), kMinFarOutlierRecallDefault);
  EXPECT_LE(a.body_loss(), kMaxBodyLossDefault);
  EXPECT_LE(a.impurity(), kMaxImpurityDefault);
  EXPECT_GE(a.removed_share(PointSource::kFloor), kMinFloorRecall);
  EXPECT_GE(a.removed_share(PointSource::kWall), kMinWallRecall);
  EXPECT_EQ(all.report.low_intensity, s1.report.low_intensity);
  EXPECT_EQ(all.report.walls, s12.report.walls);
  EXPECT_EQ(all.report.floor, s12.report.floor);
  EXPECT_GT(all.report.outliers, 0u);
}

// The soles: body points in the lowest 20 mm (the four lowest slices) survive the
// floor, with 1 mm and with 3 mm noise (where the floor's band is 13 mm thick).
TEST(Clean, KeepsTheSoles) {
  REQUIRE_BODY();
  const TriMesh mesh = placed_body({});
  for (const double noise : {1.0, 3.0}) {
    ScannerOptions o;
    o.noise_mm = noise;
    const SimulatedScan scan = simulate_scan(mesh, o);
    const CleanResult r = clean_ok(scan.cloud);
    std::vector<bool> kept(scan.cloud.size(), false);
    for (const std::uint32_t i : r.kept) kept[i] = true;
    std::size_t soles = 0, soles_kept = 0;
    for (std::size_t i = 0; i < scan.cloud.size(); ++i) {
      if (scan.source[i] != PointSource::kBody || scan.cloud.positions[i].z() > 20.0) continue;
      ++soles;
      soles_kept += kept[i];
    }
    ASSERT_GT(soles, 100u);
    std::cout << "[ clean    ] soles, noise " << noise << " mm: kept " << soles_kept << " of "
              << soles << "\n";
    // Measured 95-97 %: the floor stage keeps them all (the toe tips that no foot
    // covers from above are within 20 mm of the toes above the floor's band); the plane
    // test takes a few of the sparsest toe and heel points of the lowest slice.
    EXPECT_GE(double(soles_kept), 0.93 * double(soles)) << "noise " << noise;
  }
}

// ---- Variants: placement, size, noise (10 mm step to keep the suite fast) ----

struct Variant {
  const char* name;
  Placement where;
  double noise_mm;
};

void PrintTo(const Variant& v, std::ostream* os) { *os << v.name; }

class CleanVariants : public ::testing::TestWithParam<Variant> {};

TEST_P(CleanVariants, MeetsTheTolerances) {
  REQUIRE_BODY();
  const Variant& v = GetParam();
  const TriMesh mesh = placed_body(v.where);
  ScannerOptions o = step_options(10.0);
  o.noise_mm = v.noise_mm;
  const SimulatedScan scan = simulate_scan(mesh, o);
  const CleanResult r = clean_ok(scan.cloud);
  const Score s = score(scan, r.kept, mesh);
  std::cout << "[ clean    ] " << v.name << ": " << describe(s) << "\n";
  EXPECT_TRUE(r.report.intensity_used);
  EXPECT_EQ(s.removed_share(PointSource::kSecondary), 1.0);
  EXPECT_GE(s.removed_share(PointSource::kWall), kMinWallRecall);
  EXPECT_GE(s.removed_share(PointSource::kFloor), kMinFloorRecall);
  EXPECT_GE(s.far_outlier_recall(), kMinFarOutlierRecall);
  EXPECT_LE(s.body_loss(), kMaxBodyLoss);
  EXPECT_LE(s.impurity(), kMaxImpurity);
  // Floor at z = 0 with the scan's noise: the median of ~60 points.
  EXPECT_NEAR(r.report.floor_z_mm, 0.0, 0.5 + 0.3 * v.noise_mm);
}

INSTANTIATE_TEST_SUITE_P(NeutralBody, CleanVariants,
                         ::testing::Values(Variant{"centred", {}, 1.0}, Variant{"noise_0", {}, 0.0},
                                           Variant{"noise_3", {}, 3.0},
                                           Variant{"off_centre_turned_60", {0, 60, 200}, 1.0},
                                           Variant{"off_centre_turned_225", {0, 225, 200}, 1.0},
                                           Variant{"height_1000", {1000, 0, 0}, 1.0},
                                           Variant{"height_1000_noise_3", {1000, 30, 100}, 3.0},
                                           Variant{"height_2000", {2000, 0, 0}, 1.0}),
                         [](const ::testing::TestParamInfo<Variant>& p) {
                           return std::string(p.param.name);
                         });

// ---- Density: the tolerances hold for a scan 30-70x denser than the paper's ----

// Issue 11, case 8: a 4.9M-point scan (0.5 mm step, 224 LEDs) kept half its outliers,
// which at that density have neighbours of their own within the proximity test's radius
// and vouched for each other (area +4 %, one leg +18 %). Regression at 2.4M points (1 mm
// step, 224 LEDs; before the fix: outliers >15 mm removed 78.5 %, impurity 0.40 %); 0.6M
// with small inputs.
TEST(Clean, DenseScanMeetsTheTolerances) {
  REQUIRE_BODY();
  const TriMesh mesh = placed_body({});
  ScannerOptions o;
  o.step_mm = test::small_inputs() ? 2.0 : 1.0;
  o.leds = test::small_inputs() ? 112 : 224;
  const SimulatedScan scan = simulate_scan(mesh, o);
  const CleanResult r = clean_ok(scan.cloud);
  const Score s = score(scan, r.kept, mesh);
  std::cout << "[ clean    ] dense, " << scan.cloud.size() << " points: " << describe(s) << "\n";
  EXPECT_EQ(s.removed_share(PointSource::kSecondary), 1.0);
  EXPECT_GE(s.removed_share(PointSource::kWall), kMinWallRecall);
  EXPECT_GE(s.removed_share(PointSource::kFloor), kMinFloorRecall);
  EXPECT_GE(s.far_outlier_recall(), kMinFarOutlierRecallDefault);
  EXPECT_LE(s.body_loss(), kMaxBodyLossDefault);
  EXPECT_LE(s.impurity(), kMaxImpurityDefault);
}

// ---- Tall bodies (issue 11, case 9) ----

// A 2.3 m and a 2.5 m body, each in a booth grown to it (the simulator's default):
// before the fix the 2.3 m body stood in the 2.1 m booth, its head cut, and 915 points
// of the wall by its hands (5 %) were kept.
TEST(Clean, TallBodiesInABoothForTheirHeight) {
  REQUIRE_BODY();
  for (const double height : {2300.0, 2500.0}) {
    SCOPED_TRACE(height);
    const TriMesh mesh = placed_body({height, 0, 0});
    const SimulatedScan scan = simulate_scan(mesh, ScannerOptions{});
    const CleanResult r = clean_ok(scan.cloud);
    const Score s = score(scan, r.kept, mesh);
    std::cout << "[ clean    ] height " << height << ": " << describe(s) << "\n";
    EXPECT_EQ(s.removed_share(PointSource::kSecondary), 1.0);
    EXPECT_GE(s.removed_share(PointSource::kWall), kMinWallRecall);
    EXPECT_GE(s.removed_share(PointSource::kFloor), kMinFloorRecall);
    EXPECT_GE(s.far_outlier_recall(), kMinFarOutlierRecall);
    EXPECT_LE(s.body_loss(), kMaxBodyLoss);
    EXPECT_LE(s.impurity(), kMaxImpurity);
    double top = 0;
    for (const Eigen::Vector3d& p : r.body.positions) top = std::max(top, p.z());
    EXPECT_GT(top, height - 2 * ScannerOptions{}.step_mm);  // the head is there
  }
}

// The wall need not be far: the 2.3 m body in the 2.1 m booth (fit_booth off), its
// fingertips 40 mm from the wall. The strips of wall in the columns of the hands were
// taken in over the whole height (before the fix: 915 wall points kept, 94.9 % removed);
// now what stays is next to the hands (33 points).
TEST(Clean, WallNextToTheHandsStaysOut) {
  REQUIRE_BODY();
  const TriMesh mesh = placed_body({2300, 0, 0});
  ScannerOptions o;
  o.fit_booth = false;
  const SimulatedScan scan = simulate_scan(mesh, o);
  const CleanResult r = clean_ok(scan.cloud);
  const Score s = score(scan, r.kept, mesh);
  std::cout << "[ clean    ] 2.3 m body in the 2.1 m booth: " << describe(s) << "\n";
  EXPECT_GE(s.removed_share(PointSource::kWall), kMinWallRecall);
  EXPECT_LE(s.body_loss(), kMaxBodyLoss);
  EXPECT_LE(s.impurity(), kMaxImpurity);
}

// Issue 13: density varying 10x between regions. A scan sliced every 2.5 mm with 64 rays a
// head (4x the default density) keeps every point below `z_dense` and one in ten above: the
// typical voxel count of the whole scan, or of the 200 mm bands at the step, was the dense
// part's, and the sparse body voxels there fell below 30 % of it, cutting the body in two.
SimulatedScan thinned_above(const TriMesh& mesh, double z_dense, std::uint32_t keep_one_in) {
  ScannerOptions o;
  o.step_mm = 2.5;
  o.leds = 64;
  const SimulatedScan dense = simulate_scan(mesh, o);
  SimulatedScan out;
  std::mt19937 rng(7);
  for (std::size_t i = 0; i < dense.cloud.size(); ++i) {
    if (dense.cloud.positions[i].z() >= z_dense && rng() % keep_one_in != 0) continue;
    out.cloud.positions.push_back(dense.cloud.positions[i]);
    out.cloud.intensity.push_back(dense.cloud.intensity[i]);
    out.source.push_back(dense.source[i]);
  }
  return out;
}

TEST(Clean, DensityStepsTenfoldWithHeight) {
  REQUIRE_BODY();
  const TriMesh mesh = placed_body({});
  // The dense feet alone with small inputs (tests/sanitized.h): the same code, one scan.
  for (const double z_dense :
       test::small_inputs() ? std::vector<double>{500.0} : std::vector<double>{500.0, 1000.0}) {
    SCOPED_TRACE(z_dense);
    const SimulatedScan scan = thinned_above(mesh, z_dense, 10);
    // Stages 1 and 2 (intensity, floor and walls): the body stays whole.
    CleanOptions walls_only;
    walls_only.proximity = false;
    const CleanResult w = clean_ok(scan.cloud, walls_only);
    const Score ws = score(scan, w.kept, mesh);
    std::cout << "[ clean    ] 10x sparser above " << z_dense
              << " mm, intensity, floor and walls: " << describe(ws) << "\n";
    EXPECT_LE(ws.body_loss(), kMaxBodyLoss);
    EXPECT_GE(ws.removed_share(PointSource::kWall), kMinWallRecall);
    // The whole clean, printed: the proximity stage's thresholds come from the scan's
    // median spacing and typical neighbour count, which the dense part sets, and it takes
    // 1.5 % of the sparse part's body points with the outliers (issue 13 point 2, open).
    const CleanResult r = clean_ok(scan.cloud);
    std::cout << "[ clean    ] 10x sparser above " << z_dense
              << " mm, all stages: " << describe(score(scan, r.kept, mesh)) << "\n";
  }
}

// ---- Intensity ----

TEST(Clean, IntensityScaleDoesNotMatter) {
  REQUIRE_BODY();
  const SimulatedScan scan = simulate_scan(placed_body({}), step_options(10.0));
  const CleanResult unit = clean_ok(scan.cloud);
  ASSERT_TRUE(unit.report.intensity_used);
  for (const float scale : {255.0f, 65535.0f}) {
    PointCloud scaled = scan.cloud;
    for (float& v : scaled.intensity) v *= scale;
    const CleanResult r = clean_ok(scaled);
    EXPECT_EQ(r.kept, unit.kept) << "x" << scale;
    EXPECT_EQ(r.report.low_intensity, unit.report.low_intensity);
    EXPECT_NEAR(r.report.intensity_threshold / scale, unit.report.intensity_threshold, 1e-5);
  }
  // And 8-bit integers (rounded, as a scanner writes them).
  PointCloud bytes = scan.cloud;
  for (float& v : bytes.intensity) v = std::round(v * 255.0f);
  const CleanResult r = clean_ok(bytes);
  EXPECT_EQ(r.kept, unit.kept);
}

// Issue 11, case 7: one wild intensity (a saturation code of 3e38) among the 70,000 of a
// scan switched the threshold off (the histogram spanned [0, 3e38]): area +75 %. The range
// is now taken from quantiles, so the same points are dropped as without it.
TEST(Clean, OneWildIntensityDoesNotSwitchTheThresholdOff) {
  REQUIRE_BODY();
  const SimulatedScan scan = simulate_scan(placed_body({}), step_options(10.0));
  const CleanResult plain = clean_ok(scan.cloud);
  ASSERT_TRUE(plain.report.intensity_used);
  for (const float wild : {3e38f, -3e38f}) {
    PointCloud cloud = scan.cloud;
    cloud.intensity[cloud.size() / 2] = wild;
    const CleanResult r = clean_ok(cloud);
    ASSERT_TRUE(r.report.intensity_used) << wild;
    EXPECT_NEAR(r.report.intensity_threshold, plain.report.intensity_threshold,
                0.05 * plain.report.intensity_threshold)
        << wild;
    // The wild point itself may go either way (3e38 passes, -3e38 does not).
    EXPECT_LE(std::max(r.report.low_intensity, plain.report.low_intensity) -
                  std::min(r.report.low_intensity, plain.report.low_intensity),
              1u)
        << wild;
  }
}

// Issue 11, case 6: NaN and infinite intensities were kept by stage 1 (a third of them
// NaN gave area 1.669 instead of 1.596 m2): a point without a valid intensity goes with the
// secondary reflections, and no kept point has one.
TEST(Clean, NonFiniteIntensitiesAreDroppedByStageOne) {
  REQUIRE_BODY();
  const SimulatedScan scan = simulate_scan(placed_body({}), step_options(10.0));
  PointCloud cloud = scan.cloud;
  std::mt19937 rng(42);
  std::bernoulli_distribution third(1.0 / 3.0);
  std::size_t bad = 0, low = 0;
  const float inf = std::numeric_limits<float>::infinity();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (third(rng)) {
      cloud.intensity[i] = (i % 3 == 0) ? inf : std::numeric_limits<float>::quiet_NaN();
      ++bad;
    }
  }
  const CleanResult r = clean_ok(cloud, stages(false, false));
  ASSERT_TRUE(r.report.intensity_used);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    low += std::isfinite(cloud.intensity[i]) && cloud.intensity[i] < r.report.intensity_threshold;
  }
  EXPECT_EQ(r.report.low_intensity, low + bad);
  for (const float v : r.body.intensity) EXPECT_TRUE(std::isfinite(v));
  // And with the threshold given.
  const CleanResult given = clean_ok(cloud, with_min_intensity(r.report.intensity_threshold));
  for (const float v : given.body.intensity) EXPECT_TRUE(std::isfinite(v));
}

TEST(Clean, MinIntensityOverridesTheHistogram) {
  REQUIRE_BODY();
  const SimulatedScan scan = simulate_scan(placed_body({}), step_options(10.0));
  constexpr float kThreshold = 0.6f;  // inside the walls' and the body's range
  const CleanResult r = clean_ok(scan.cloud, with_min_intensity(kThreshold));
  EXPECT_TRUE(r.report.intensity_used);
  EXPECT_EQ(r.report.intensity_threshold, kThreshold);
  const auto below = static_cast<std::size_t>(
      std::count_if(scan.cloud.intensity.begin(), scan.cloud.intensity.end(),
                    [](float v) { return v < kThreshold; }));
  EXPECT_EQ(r.report.low_intensity, below);
  for (const float v : r.body.intensity) EXPECT_GE(v, kThreshold);

  // A threshold of 0 keeps every point through stage 1.
  const CleanResult none = clean_ok(scan.cloud, with_min_intensity(0.0f));
  EXPECT_EQ(none.report.low_intensity, 0u);
}

// A scanner with no intensity channel (and so no secondary reflections in its output).
TEST(Clean, WithoutIntensityStillRemovesWallsAndFloor) {
  REQUIRE_BODY();
  const TriMesh mesh = placed_body({});
  ScannerOptions o = step_options(10.0);
  o.secondary_fraction = 0.0;
  SimulatedScan scan = simulate_scan(mesh, o);
  scan.cloud.intensity.clear();
  const CleanResult r = clean_ok(scan.cloud, with_min_intensity(0.5f));  // ignored: no intensity
  const Score s = score(scan, r.kept, mesh);
  std::cout << "[ clean    ] no intensity: " << describe(s) << "\n";
  EXPECT_FALSE(r.report.intensity_used);
  EXPECT_GE(s.removed_share(PointSource::kWall), kMinWallRecall);
  EXPECT_GE(s.removed_share(PointSource::kFloor), kMinFloorRecall);
  EXPECT_GE(s.far_outlier_recall(), kMinFarOutlierRecall);
  EXPECT_LE(s.body_loss(), kMaxBodyLoss);
  EXPECT_LE(s.impurity(), kMaxImpurity);
}

// A body-line scan whose intensity was dropped: the secondaries (40 %) fill the booth
// between the heads and the body. The voxels they fill are too sparse to join the body
// to the walls, so walls and floor still go; the secondaries within a few cm of the
// skin are only thinned by the proximity stage. Measured: walls 100 %, floor 92-99 %,
// secondaries 85-88 %, body loss at most 0.02 %.
TEST(Clean, IntensityDroppedFromABodyLineScan) {
  REQUIRE_BODY();
  const TriMesh mesh = placed_body({});
  SimulatedScan scan = simulate_scan(mesh, step_options(10.0));
  scan.cloud.intensity.clear();
  const CleanResult r = clean_ok(scan.cloud);
  const Score s = score(scan, r.kept, mesh);
  std::cout << "[ clean    ] intensity dropped: " << describe(s) << "\n";
  EXPECT_FALSE(r.report.intensity_used);
  EXPECT_GE(s.removed_share(PointSource::kWall), kMinWallRecall);
  EXPECT_GE(s.removed_share(PointSource::kFloor), 0.85);
  EXPECT_GE(s.removed_share(PointSource::kSecondary), 0.8);
  EXPECT_LE(s.body_loss(), kMaxBodyLoss);
}

// ---- A scan without booth: nothing is taken for floor or walls ----

TEST(Clean, NoBoothNoFloor) {
  REQUIRE_BODY();
  const TriMesh mesh = placed_body({});
  ScannerOptions o = step_options(10.0);
  o.walls = false;
  const SimulatedScan scan = simulate_scan(mesh, o);
  const CleanResult r = clean_ok(scan.cloud);
  EXPECT_EQ(r.report.floor, 0u);
  EXPECT_EQ(r.report.walls, 0u);
  const Score s = score(scan, r.kept, mesh);
  EXPECT_LE(s.body_loss(), kMaxBodyLoss);
  // floor_z_mm falls back to the lowest point kept: the lowest slice, z = step / 2.
  EXPECT_NEAR(r.report.floor_z_mm, 5.0, 1e-9);
}

// ---- Failures ----

TEST(Clean, EmptyScanFails) {
  const Result<CleanResult> r = clean_scan(PointCloud{});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ExitCode::kReconstruct);
  EXPECT_EQ(r.error().message.rfind("clean: ", 0), 0u) << r.error().message;
  EXPECT_NE(r.error().message.find("empty"), std::string::npos) << r.error().message;
}

TEST(Clean, TooFewPointsFail) {
  // 100 points of a small cylinder (10 slices of 10): too few to be a body.
  PointCloud cloud;
  for (int i = 0; i < 100; ++i) {
    const double a = 2 * kPi * (i % 10) / 10.0;
    cloud.positions.emplace_back(100 * std::cos(a), 100 * std::sin(a), 5.0 * (i / 10));
  }
  const Result<CleanResult> r = clean_scan(cloud);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ExitCode::kReconstruct);
  EXPECT_EQ(r.error().message.rfind("clean: only ", 0), 0u) << r.error().message;
  EXPECT_NE(r.error().message.find(" of 100 points"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("at least 500"), std::string::npos) << r.error().message;
}

// A scan of the empty booth: walls and floor only. No component is body-like (the
// wall is seen in arcs, none of which surrounds its own axis), so nothing is left.
TEST(Clean, EmptyBoothFails) {
  const SimulatedScan scan = simulate_scan(TriMesh{}, step_options(10.0));
  ASSERT_GT(scan.cloud.size(), 10000u);
  const Result<CleanResult> r = clean_scan(scan.cloud);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ExitCode::kReconstruct);
  EXPECT_EQ(r.error().message.rfind("clean: only 0 of ", 0), 0u) << r.error().message;
}

// 100 000 copies of one point: no body, and no quadratic blow-up on the way (every
// point lands in one cell of every grid).
TEST(Clean, DegenerateCloudFails) {
  PointCloud cloud;
  cloud.positions.assign(100000, Eigen::Vector3d(10, 20, 900));
  cloud.intensity.assign(100000, 0.8f);
  const Result<CleanResult> r = clean_scan(cloud);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ExitCode::kReconstruct);
  EXPECT_EQ(r.error().message.rfind("clean: only 0 of 100000", 0), 0u) << r.error().message;
}

TEST(Clean, StagesThatRemoveTooMuchFail) {
  REQUIRE_BODY();
  const SimulatedScan scan = simulate_scan(placed_body({}), step_options(10.0));
  // A threshold above every intensity removes everything.
  const Result<CleanResult> r = clean_scan(scan.cloud, with_min_intensity(2.0f));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ExitCode::kReconstruct);
  EXPECT_NE(r.error().message.find("only 0 of"), std::string::npos) << r.error().message;
}

TEST(Clean, NonFinitePositionsAreOutliers) {
  REQUIRE_BODY();
  SimulatedScan scan = simulate_scan(placed_body({}), step_options(10.0));
  const CleanResult before = clean_ok(scan.cloud);
  PointCloud cloud = scan.cloud;
  cloud.positions.emplace_back(std::numeric_limits<double>::quiet_NaN(), 0.0, 500.0);
  cloud.intensity.push_back(0.9f);
  cloud.positions.emplace_back(0.0, std::numeric_limits<double>::infinity(), 500.0);
  cloud.intensity.push_back(0.9f);
  const CleanResult after = clean_ok(cloud);
  EXPECT_EQ(after.report.outliers, before.report.outliers + 2);
  EXPECT_EQ(after.kept, before.kept);
}

// ---- Stage 1 on its own: synthetic histograms ----

std::vector<float> mixture(std::initializer_list<std::array<double, 3>> parts, std::uint32_t seed) {
  // parts: {count, mean, sigma}
  std::mt19937 rng(seed);
  std::vector<float> v;
  for (const auto& [count, mean, sigma] : parts) {
    std::normal_distribution<double> d(mean, sigma);
    for (int i = 0; i < int(count); ++i) v.push_back(static_cast<float>(d(rng)));
  }
  return v;
}

TEST(CleanIntensity, ValleyBetweenTwoModes) {
  const std::vector<float> v = mixture({{4000, 0.1, 0.04}, {6000, 0.8, 0.08}}, 1);
  const std::optional<double> t = clean_detail::intensity_valley_threshold(v);
  ASSERT_TRUE(t);
  // The valley of this mixture (density minimum) is at ~0.32.
  EXPECT_GT(*t, 0.25);
  EXPECT_LT(*t, 0.45);
}

TEST(CleanIntensity, AThirdPopulationBetweenDoesNotMoveIt) {
  // Secondaries 0.02-0.2 (40 %), a wall plateau 0.3-0.7 (25 %), the body 0.55-0.95:
  // the simulator's mix, where Otsu would land inside the walls.
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<float> v;
  for (int i = 0; i < 40000; ++i) v.push_back(static_cast<float>(0.02 + 0.18 * u(rng)));
  for (int i = 0; i < 25000; ++i) v.push_back(static_cast<float>(0.3 + 0.4 * u(rng)));
  for (int i = 0; i < 35000; ++i) v.push_back(static_cast<float>(0.55 + 0.4 * std::sqrt(u(rng))));
  const std::optional<double> t = clean_detail::intensity_valley_threshold(v);
  ASSERT_TRUE(t);
  EXPECT_GT(*t, 0.2);
  EXPECT_LT(*t, 0.3);
}

TEST(CleanIntensity, UnimodalConstantOrTooFewGiveNone) {
  EXPECT_FALSE(clean_detail::intensity_valley_threshold(mixture({{10000, 0.7, 0.1}}, 3)));
  EXPECT_FALSE(clean_detail::intensity_valley_threshold(std::vector<float>(5000, 128.0f)));
  EXPECT_FALSE(
      clean_detail::intensity_valley_threshold(mixture({{30, 0.1, 0.01}, {30, 0.9, 0.01}}, 4)));
  EXPECT_FALSE(clean_detail::intensity_valley_threshold(std::vector<float>{}));
  // Two modes with a shallow dip between (at half the lower peak) are one population.
  EXPECT_FALSE(
      clean_detail::intensity_valley_threshold(mixture({{5000, 0.5, 0.1}, {5000, 0.8, 0.1}}, 5)));
}

TEST(CleanIntensity, NonFiniteValuesAreIgnored) {
  std::vector<float> v = mixture({{4000, 0.1, 0.04}, {6000, 0.8, 0.08}}, 6);
  const std::optional<double> clean = clean_detail::intensity_valley_threshold(v);
  v.push_back(std::numeric_limits<float>::quiet_NaN());
  v.push_back(std::numeric_limits<float>::infinity());
  const std::optional<double> t = clean_detail::intensity_valley_threshold(v);
  ASSERT_TRUE(clean && t);
  EXPECT_EQ(*clean, *t);
}

TEST(CleanIntensity, ABrightMinorityIsNotTheBody) {
  // 95 % dim, 5 % bright: the split would keep only 5 %. Allowed (kMaxLowFraction 0.9
  // keeps splits that drop up to 90 %)... but 97 % dim is refused.
  EXPECT_TRUE(
      clean_detail::intensity_valley_threshold(mixture({{8500, 0.2, 0.03}, {1500, 0.8, 0.03}}, 7)));
  EXPECT_FALSE(
      clean_detail::intensity_valley_threshold(mixture({{9700, 0.2, 0.03}, {300, 0.8, 0.03}}, 8)));
}

// ---- Stage 2 on its own: a column, a floor and a panel ----

// A vertical column like a body-line scan of a torso: rings of radius 150 mm about
// (cx, cy), 5 mm apart from z0 up to 1700 mm, a point every ~10 mm along each.
std::vector<Eigen::Vector3d> column(double cx, double cy, double z0) {
  std::vector<Eigen::Vector3d> pos;
  for (double z = z0; z <= 1700; z += 5) {
    for (int i = 0; i < 94; ++i) {
      const double a = 2 * kPi * i / 94;
      pos.emplace_back(cx + 150 * std::cos(a), cy + 150 * std::sin(a), z);
    }
  }
  return pos;
}

clean_detail::Ids all_ids(std::size_t n) {
  clean_detail::Ids ids(n);
  for (std::size_t i = 0; i < n; ++i) ids[i] = static_cast<std::uint32_t>(i);
  return ids;
}

// The floor (find_floor): a noiseless plane 2.4 m wide under the column, whose lowest ring is
// 5 mm above it. Its band is the least (1.5 mm); what no ring covers from above goes, the
// rest (within 30 mm of the column's outline) stays with the column; the column stays whole.
TEST(CleanSpatial, TheFloorUnderAColumnGoesAndTheColumnStays) {
  std::vector<Eigen::Vector3d> pos = column(0, 0, 5);
  const std::size_t body = pos.size();
  for (int i = -60; i <= 60; ++i) {
    for (int j = -60; j <= 60; ++j) pos.emplace_back(20.0 * i, 20.0 * j, 0);
  }
  const std::size_t floor = pos.size() - body;
  const clean_detail::SpatialResult r =
      clean_detail::remove_walls_and_floor(pos, all_ids(pos.size()));
  ASSERT_TRUE(r.floor_fit.found);
  EXPECT_EQ(r.floor_fit.z_mm, 0.0);
  EXPECT_EQ(r.floor_fit.band_mm, 1.5);
  EXPECT_GE(double(r.floor), 0.9 * double(floor));
  EXPECT_EQ(r.walls, 0u);
  EXPECT_EQ(r.floor + r.kept.size(), pos.size());
  std::size_t body_kept = 0;
  for (const std::uint32_t i : r.kept) body_kept += i < body;
  EXPECT_EQ(body_kept, body);
}

// The body (connected_to_body): the best-scoring component that surrounds its axis. A flat
// panel beside the column, denser (a point every 5 mm) and so scoring higher (27 200 points
// at an RMS radius of 115 mm against 31 960 at 150 mm), fills two sectors seen from its
// centroid: it is not the body, and lying 450 mm from it, it goes as a wall.
TEST(CleanSpatial, ADenserPanelBesideTheColumnIsAWall) {
  std::vector<Eigen::Vector3d> pos = column(0, 0, 5);
  const std::size_t body = pos.size();
  for (double z = 5; z <= 1700; z += 5) {
    for (int j = 0; j < 80; ++j) pos.emplace_back(600, -200 + 5.0 * j, z);
  }
  const clean_detail::SpatialResult r =
      clean_detail::remove_walls_and_floor(pos, all_ids(pos.size()));
  EXPECT_FALSE(r.floor_fit.found);
  EXPECT_EQ(r.floor, 0u);
  EXPECT_EQ(r.walls, pos.size() - body);
  ASSERT_EQ(r.kept.size(), body);
  EXPECT_EQ(r.kept.back(), body - 1);
}

// ---- Stage 3 on its own: a plane with points off it ----

TEST(CleanProximity, RemovesPointsOffAPlaneAndKeepsThePlane) {
  // A vertical plane sampled like a body-line scan (slices 5 mm apart, 4 mm along the
  // slice, 1 mm noise across), and 50 isolated points 10-40 mm off it, 60 mm or more
  // apart (two outliers closer than the plane test's radius can vouch for each other;
  // proximity.cpp).
  std::mt19937 rng(9);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3d> pos;
  for (int s = 0; s < 100; ++s) {
    for (int i = 0; i < 100; ++i) pos.emplace_back(4.0 * i, noise(rng), 5.0 * s + 2.5);
  }
  const std::size_t plane = pos.size();
  for (int k = 0; k < 50; ++k) {
    pos.emplace_back(40 + 70 * (k % 5), (k % 2 ? -1 : 1) * (10 + 30 * u(rng)), 25 + 45 * (k / 5));
  }
  clean_detail::Ids all(pos.size());
  for (std::size_t i = 0; i < pos.size(); ++i) all[i] = static_cast<std::uint32_t>(i);
  const clean_detail::ProximityResult r = clean_detail::remove_outliers(pos, all);
  std::size_t plane_kept = 0, off_kept = 0;
  for (const std::uint32_t i : r.kept) (i < plane ? plane_kept : off_kept) += 1;
  EXPECT_EQ(off_kept, 0u);
  // The plane's 4 sigma tail at most (a point 4 mm off with neighbours at 1 mm RMS).
  EXPECT_GE(plane_kept, plane - 5);
  EXPECT_EQ(r.outliers + r.kept.size(), pos.size());
}

// Outliers are a share of the points, so a dense scan has dense outliers: a plane
// sampled every 0.5 mm, and 0.3 % as many points scattered 10-40 mm off it (about 5 of
// them within 15 mm of each other). They must not vouch for each other (before the fix
// of issue 11 case 8, 287 of the 480 stayed).
TEST(CleanProximity, OutliersOfADenseScanDoNotVouchForEachOther) {
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3d> pos;
  for (int s = 0; s < 400; ++s) {
    for (int i = 0; i < 400; ++i) pos.emplace_back(0.5 * i, noise(rng), 0.5 * s + 0.25);
  }
  const std::size_t plane = pos.size();
  const auto off = static_cast<std::size_t>(0.003 * double(plane));
  for (std::size_t k = 0; k < off; ++k) {
    // Away from the plane's edges, where its points have half their neighbours.
    pos.emplace_back(20 + 160 * u(rng), (u(rng) < 0.5 ? -1 : 1) * (10 + 30 * u(rng)),
                     20 + 160 * u(rng));
  }
  clean_detail::Ids all(pos.size());
  for (std::size_t i = 0; i < pos.size(); ++i) all[i] = static_cast<std::uint32_t>(i);
  const clean_detail::ProximityResult r = clean_detail::remove_outliers(pos, all);
  std::size_t plane_kept = 0, off_kept = 0;
  for (const std::uint32_t i : r.kept) (i < plane ? plane_kept : off_kept) += 1;
  std::cout << "[ clean    ] dense plane: " << off_kept << " of " << off << " off it kept, "
            << plane - plane_kept << " of " << plane << " on it removed (thinning " << r.thinning
            << ")\n";
  EXPECT_GT(r.thinning, 1u);
  EXPECT_LE(off_kept, off / 50);
  EXPECT_GE(plane_kept, plane - plane / 1000);
}

}  // namespace
}  // namespace bodyskin
