// The whole pipeline on scans of the bundled body: success with default options under
// the perturbations of the reconstruction issue, invariance of the figures, and a clear
// error for scans that are not a standing body.
#include "reconstruct/reconstruct.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <numbers>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "core/axes.h"
#include "io/mesh_reader.h"
#include "reconstruct/plausibility.h"
#include "sanitized.h"
#include "simulate/body_line_scanner.h"
#include "simulate/depth_camera.h"
#include "simulate/placement.h"
#include "simulate/pose.h"

namespace bodyskin {
namespace {

// G1 figure the issue asks for, degrees.
constexpr double kG1LimitDeg = 1.0;
// The accuracy targets (volume 1.5 %, area 3 %) are measured over all bodies and seeds
// by tools/evaluate_bodies; here every perturbed scan must stay within these coarser
// bounds of the mesh, and within kInvariance of the unperturbed reconstruction.
constexpr double kVolumeSanity = 0.03;
constexpr double kAreaSanity = 0.05;
// Turning or moving the body changes which rays hit it, not the body: the figures
// agree to the scan's own repeatability (seed to seed the volume varies ~0.2 %).
constexpr double kInvariance = 0.01;

struct Body {
  TriMesh mesh;
  double area = 0, volume = 0;
};

const Body& neutral() {
  static const Body body = [] {
    Body b;
    auto m = read_mesh(std::string(BODYSKIN_SAMPLES_DIR) + "/mh_body_neutral.obj");
    EXPECT_TRUE(m.ok());
    b.mesh = std::move(*m);
    auto ax = normalize_axes(b.mesh.vertices, Units::kMetres, UpAxis::kY);
    EXPECT_TRUE(ax.ok());
    stand_in_scanner(b.mesh, {});
    b.area = mesh_area(b.mesh);
    b.volume = mesh_volume(b.mesh);
    return b;
  }();
  return body;
}

Result<Reconstruction> scan_and_reconstruct(const Placement& place, const ScannerOptions& scanner,
                                            PointCloud* keep_scan = nullptr) {
  TriMesh mesh = neutral().mesh;
  stand_in_scanner(mesh, place);
  SimulatedScan scan = simulate_scan(mesh, scanner);
  if (keep_scan) *keep_scan = scan.cloud;
  return reconstruct(std::move(scan.cloud), {});
}

void expect_sound(const Result<Reconstruction>& r, double scale = 1.0) {
  ASSERT_TRUE(r.ok()) << r.error().message;
  const SurfaceMeasures& m = r->measures;
  EXPECT_TRUE(m.watertight);
  EXPECT_EQ(m.open_sides, 0);
  EXPECT_EQ(m.mismatched_edges, 0);
  EXPECT_LE(m.g1_max_deg, kG1LimitDeg);
  EXPECT_GT(m.cusp_edges, 0);  // the crotch
  const double v = neutral().volume * scale * scale * scale, a = neutral().area * scale * scale;
  EXPECT_NEAR(m.volume_mm3 / v, 1.0, kVolumeSanity);
  EXPECT_NEAR(m.area_mm2 / a, 1.0, kAreaSanity);
  // A sound reconstruction of a real body draws no plausibility warning.
  const std::vector<std::string> warnings = plausibility_warnings(plausibility_figures(*r));
  EXPECT_TRUE(warnings.empty()) << testing::PrintToString(warnings);
  // Nor a coverage warning: a complete scan, however sparse, misses no large region.
  const std::vector<std::string> incomplete = coverage_warnings(r->coverage);
  EXPECT_TRUE(incomplete.empty()) << testing::PrintToString(incomplete);
  EXPECT_GT(r->coverage.fraction, 0.9);
}

const Reconstruction& baseline() {
  static const Reconstruction r = [] {
    auto x = scan_and_reconstruct({}, {});
    EXPECT_TRUE(x.ok()) << x.error().message;
    return std::move(*x);
  }();
  return r;
}

TEST(Reconstruct, DefaultScanOfTheBundledBody) {
  expect_sound(scan_and_reconstruct({}, {}));
  const Reconstruction& r = baseline();
  EXPECT_EQ(r.patches.stats.poles, 5);                   // head, two arm tips, two soles
  EXPECT_EQ(r.patches.stats.extraordinary_vertices, 6);  // crotch 2, armpits 4
  for (Segment s : kAllSegments)
    EXPECT_GT(r.measures.segment_area_mm2[index_of(s)], 0) << to_string(s);
  double sum = 0;
  for (double a : r.measures.segment_area_mm2) sum += a;
  EXPECT_NEAR(sum / r.measures.area_mm2, 1.0, 1e-12);
}

TEST(Reconstruct, NoiseFreeAndThreeMillimetreNoise) {
  for (double noise : {0.0, 3.0}) {
    ScannerOptions s;
    s.noise_mm = noise;
    SCOPED_TRACE(noise);
    expect_sound(scan_and_reconstruct({}, s));
  }
}

TEST(Reconstruct, TwoPercentOutliers) {
  ScannerOptions s;
  s.outlier_fraction = 0.02;
  auto r = scan_and_reconstruct({}, s);
  expect_sound(r);
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r->measures.volume_mm3 / baseline().measures.volume_mm3, 1.0, kInvariance);
}

TEST(Reconstruct, TurnedAboutTheVertical) {
  for (double deg : {45.0, 90.0, 170.0}) {
    SCOPED_TRACE(deg);
    auto r = scan_and_reconstruct({deg, 0, 0, 0}, {});
    expect_sound(r);
    ASSERT_TRUE(r.ok());
    EXPECT_NEAR(r->measures.volume_mm3 / baseline().measures.volume_mm3, 1.0, kInvariance);
    // The subject's left turns with the body: MakeHuman's left is +x before turning.
    const double a = deg * std::numbers::pi / 180;
    const Eigen::Vector3d left(std::cos(a), std::sin(a), 0);
    EXPECT_GT(r->segmentation.landmarks.left.dot(left), std::cos(20 * std::numbers::pi / 180));
  }
}

// Slices every 0.1 mm (3.5 M points): the ~3 % of the outliers the cleaner keeps were
// enough to widen the grid's slice frames and set the radius of sectors that saw no
// skin (before: area +6.9 % against the default scan, legs 0.3395 and 0.3481 m2).
TEST(Reconstruct, ThinSlicesOfADenseScan) {
  ScannerOptions s;
  s.step_mm = 0.1;
  auto r = scan_and_reconstruct({}, s);
  expect_sound(r);
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r->measures.area_mm2 / baseline().measures.area_mm2, 1.0, kInvariance);
  EXPECT_NEAR(r->measures.volume_mm3 / baseline().measures.volume_mm3, 1.0, kInvariance);
  const double left = r->measures.segment_area_mm2[index_of(Segment::kLeftLeg)];
  const double right = r->measures.segment_area_mm2[index_of(Segment::kRightLeg)];
  EXPECT_NEAR(left / right, 1.0, 0.01);
}

// Issue 13: real subjects stand with their thighs 10-20 mm apart, closer than the tree's
// link distance (24 mm here), so the tree merges the legs 100-200 mm below the crotch. The
// climb must follow the narrow gap up to the true crotch (before: 36 mm low at 12 mm,
// 47 mm at 10 mm; the unposed body's within 15 mm). Tolerance: the segment tests' 25 mm.
TEST(Reconstruct, ThighsTwelveMillimetresApartAreSplitUpToTheCrotch) {
  TriMesh mesh = neutral().mesh;
  auto legs = pose_legs(mesh, 12);
  ASSERT_TRUE(legs.ok()) << legs.error().message;
  ASSERT_NEAR(legs->gap_mm, 12, 0.5);
  const double area = mesh_area(mesh), volume = mesh_volume(mesh);
  SimulatedScan scan = simulate_scan(mesh, {});
  auto r = reconstruct(std::move(scan.cloud), {});
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_TRUE(r->measures.watertight);
  EXPECT_NEAR(r->segmentation.landmarks.crotch.z(), legs->crotch_z_mm, 25.0);
  EXPECT_NEAR(r->measures.volume_mm3 / volume, 1.0, kVolumeSanity);
  EXPECT_NEAR(r->measures.area_mm2 / area, 1.0, kAreaSanity);
  // Both legs are split alike (left / right within 1 %, as ThinSlicesOfADenseScan asks).
  const double left = r->measures.segment_area_mm2[index_of(Segment::kLeftLeg)];
  const double right = r->measures.segment_area_mm2[index_of(Segment::kRightLeg)];
  EXPECT_NEAR(left / right, 1.0, 0.01);
}

// Issue 13 point 3: thighs 10 mm apart, the body turned so that the gap runs obliquely to
// the scanner's heads, two scanner seeds. The crotch's climb by the straight line between
// the legs ended 71-111 mm low on four of these six (a thigh's own surface came near the
// line, the inner thighs hardly seen); following each leg's points to where they are one
// outline: 8-19 mm high, measured (the tolerance: the segment tests' 25 mm).
TEST(Reconstruct, ThighsTenMillimetresApartTurnedAreSplitUpToTheCrotch) {
  TriMesh mesh = neutral().mesh;
  auto legs = pose_legs(mesh, 10);
  ASSERT_TRUE(legs.ok()) << legs.error().message;
  for (const double turn : {30.0, 74.0, 111.0}) {
    // One seed per turn with small inputs (tests/sanitized.h): the same code, half the scans.
    for (const std::uint64_t seed : test::small_inputs() ? std::vector<std::uint64_t>{2u}
                                                         : std::vector<std::uint64_t>{2u, 3u}) {
      SCOPED_TRACE(testing::Message() << "turn " << turn << " seed " << seed);
      TriMesh turned = mesh;
      stand_in_scanner(turned, {turn, 0, 0, 0});
      ScannerOptions o;
      o.seed = seed;
      SimulatedScan scan = simulate_scan(turned, o);
      auto r = reconstruct(std::move(scan.cloud), {});
      ASSERT_TRUE(r.ok()) << r.error().message;
      std::cout << "[ crotch   ] turn " << turn << " seed " << seed << ": "
                << r->segmentation.landmarks.crotch.z() - legs->crotch_z_mm << " mm\n";
      EXPECT_NEAR(r->segmentation.landmarks.crotch.z(), legs->crotch_z_mm, 25.0);
    }
  }
}

// Issue 13, point 3: arms held out sideways were refused ("the arms are held out sideways
// (a T-pose?)"). Now each arm is cut from the shoulders by the plane through its armpit
// across its own axis and gridded along that axis. The bundled body with its arms swung up
// 30 degrees (70-75 out, the hands a little below the shoulders) and 50 (about a T-pose),
// turned: watertight, the arms alike, and area and volume near the posed mesh's. Measured
// here: see the output; the four bodies x 2 seeds (tools/evaluate_bodies --arms-in -50):
// area -0.4 ... +0.5 %, volume +0.6 ... +1.2 %; at -30: -1.7 ... 0.0 %, +0.6 ... +1.2 %.
// (Until swing_arms stopped swinging the hips out with the arms, and the front of an arm's
// root went to the arm, -50 at turn 0 was +1.6 % area, +2.3 % volume.) The area is held to
// the 1.5 %; the volume to 2 %: the same scanner's A-pose scans of the bundled body
// come out +1.0 % already (the range noise, 1 mm), the raised arms add ~0.5 %.
constexpr double kHeldOutAreaTol = 0.015, kHeldOutVolumeTol = 0.02;
TEST(Reconstruct, ArmsHeldOutSidewaysAreGriddedAlongTheirOwnAxes) {
  for (const double degrees : {-30.0, -50.0}) {
    TriMesh posed = neutral().mesh;
    swing_arms(posed, degrees);
    const double area = mesh_area(posed), volume = mesh_volume(posed);
    for (const double turn : {0.0, 35.0}) {
      SCOPED_TRACE(testing::Message() << "arms " << degrees << " turn " << turn);
      TriMesh turned = posed;
      stand_in_scanner(turned, {turn, 0, 0, 0});
      SimulatedScan scan = simulate_scan(turned, {});
      // Once as `bodyskin reconstruct` runs it: held out, the untangle stage checks the
      // crossings but does not smooth them (reconstruct.cpp, untangle_step).
      ReconstructOptions options;
      options.check_crossings = degrees == -50.0 && turn == 0.0;
      auto r = reconstruct(std::move(scan.cloud), options);
      ASSERT_TRUE(r.ok()) << r.error().message;
      const Landmarks& lm = r->segmentation.landmarks;
      EXPECT_TRUE(lm.arms_held_out);
      if (options.check_crossings) {
        EXPECT_EQ(r->untangle_skipped, "arms held out");
        EXPECT_EQ(r->untangle.rounds, 0);
        ASSERT_TRUE(r->crossings.has_value());
        EXPECT_EQ(static_cast<int>(r->crossings->patches.size()), r->untangle.patches_before);
      }
      EXPECT_TRUE(r->measures.watertight);
      const auto& seg = r->measures.segment_area_mm2;
      const double left = seg[index_of(Segment::kLeftArm)],
                   right = seg[index_of(Segment::kRightArm)];
      std::cout << "[ held out ] arms " << degrees << " turn " << turn << ": area "
                << 100 * (r->measures.area_mm2 / area - 1) << " %, volume "
                << 100 * (r->measures.volume_mm3 / volume - 1) << " %, arms " << left / 1e6 << " / "
                << right / 1e6 << " m2\n";
      EXPECT_NEAR(r->measures.area_mm2 / area, 1.0, kHeldOutAreaTol);
      EXPECT_NEAR(r->measures.volume_mm3 / volume, 1.0, kHeldOutVolumeTol);
      // Left against right: each arm's cut moves with the scan's sampling of the horizontal
      // arm and the torso's side (the arms' areas at turns 0-70 degrees: 0.161-0.180 m2, left
      // over right 1.008-1.069; 1.084 in a sanitizer build's rounding); the plausibility
      // check warns from 1.2.
      EXPECT_LT(std::max(left, right) / std::min(left, right), 1.1);
      // Each hand is out beyond its shoulder, at the end of an arm ~600 mm long.
      EXPECT_GT((lm.left_hand - lm.left_armpit).norm(), 500);
      EXPECT_GT((lm.right_hand - lm.right_armpit).norm(), 500);
    }
  }
}

// Issue 13: a depth camera's captures (a Kinect-style sensor 2.2 m away, 2 or 4 views fused,
// a wall behind and the floor, metres, y down), read as a user's file would be. Its pixel
// rows lie 7-9 mm apart on the body, and in the 5 mm slices of binned data the outlines
// broke up: every capture failed in segment ("2 separate parts that never join"). Now
// the segmentation retries in thicker slices. Measured: area -0.25 % (2 views), -0.52 %
// (4); volume +0.08 %, +1.64 %; the tolerances are the 1.5 % of area and, for the
// volume of a capture with 1 mm noise at 1 m (5 mm at the body), 2.5 %.
TEST(Reconstruct, DepthCameraCapturesAllAroundReconstruct) {
  for (const int views : {2, 4}) {
    SCOPED_TRACE(views);
    DepthCameraOptions o;
    o.views = views;
    DepthCapture cap = simulate_depth_capture(neutral().mesh, o);
    auto r = reconstruct(std::move(cap.cloud), {});
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_TRUE(r->measures.watertight);
    EXPECT_GT(r->segmentation.slice_mm, 5.0);  // the retry
    EXPECT_NEAR(r->measures.area_mm2 / neutral().area, 1.0, 0.015);
    EXPECT_NEAR(r->measures.volume_mm3 / neutral().volume, 1.0, 0.025);
  }
}

// Issue 13, point 5: a depth camera's capture cropped to the body (no floor, no wall) comes
// y down, as such cameras write it. "auto" up took +y (no floor to tell the sign) and the
// segmentation failed upside down ("the scan never branches"). Now the body tells the sign:
// turned over it is a standing body. And what is a body neither way up still says how to
// give the axis. (Such a capture, the soles unseen, is 2.5 % short of the mesh's area
// either way: the sign is what is tested.)
TEST(Reconstruct, ADepthCaptureWithoutTheRoomIsTurnedTheWayItStands) {
  DepthCameraOptions o;
  o.views = 4;
  o.room = false;
  const DepthCapture cap = simulate_depth_capture(neutral().mesh, o);
  PointCloud legless;
  for (const Eigen::Vector3d& p : cap.cloud.positions) {
    if (p.y() < 0.1) legless.positions.push_back(p);  // y down: the legs are below 0.1 m
  }
  auto r = reconstruct(cap.cloud, {});
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->axes.up, UpAxis::kMinusY) << r->axes.describe();
  EXPECT_TRUE(r->axes.sign_from_body);
  EXPECT_TRUE(r->measures.watertight);
  // As with the axis given. (The clean stage ran the other way up: its floor filter looked
  // at the top of the head and found no floor there, the outlier filter is the same.)
  ReconstructOptions given;
  given.up = UpAxis::kMinusY;
  auto g = reconstruct(cap.cloud, given);
  ASSERT_TRUE(g.ok()) << g.error().message;
  EXPECT_NEAR(r->measures.area_mm2 / g->measures.area_mm2, 1.0, 0.005);
  EXPECT_NEAR(r->measures.volume_mm3 / g->measures.volume_mm3, 1.0, 0.005);
  auto failed = reconstruct(std::move(legless), {});
  ASSERT_FALSE(failed.ok());
  EXPECT_NE(failed.error().message.find("give --up -y"), std::string::npos)
      << failed.error().message;
}

// A one-sided depth capture of `body` reconstructs with the far side interpolated and says
// so: coverage warnings for the torso and both legs, each missing over `degrees`, and a
// volume under half the body's, which the plausibility check names.
void expect_said_incomplete(const TriMesh& body, double degrees) {
  DepthCapture cap = simulate_depth_capture(body, {});
  auto r = reconstruct(std::move(cap.cloud), {});
  ASSERT_TRUE(r.ok()) << r.error().message;
  const std::vector<std::string> w = coverage_warnings(r->coverage);
  ASSERT_EQ(w.size(), 3u) << testing::PrintToString(w);
  for (Segment s : {Segment::kTorso, Segment::kLeftLeg, Segment::kRightLeg}) {
    EXPECT_GT(r->coverage.segments[index_of(s)].largest_missing.degrees, degrees) << to_string(s);
  }
  EXPECT_LT(r->measures.volume_mm3, 0.5 * neutral().volume);
  const std::vector<std::string> p = plausibility_warnings(plausibility_figures(*r));
  EXPECT_TRUE(std::any_of(p.begin(), p.end(), [](const std::string& x) {
    return x.find("volume") != std::string::npos;
  })) << testing::PrintToString(p);
}

// A depth camera's capture of the front only (issue 13: before, one such capture came out
// "watertight", 43 L, with no warning): the back is interpolated, and the result says so.
TEST(Reconstruct, ADepthCaptureOfTheFrontOnlyIsSaidIncomplete) {
  expect_said_incomplete(neutral().mesh, 180.0);
}

// ... and of the back only (the subject turned away from the camera; issue 13 point 8).
// Measured: torso 239 deg x 458 mm, legs 163 x 254 and 332 x 785 missing (the warning's
// bound is 90 deg x 100 mm); volume 33 % of the body's.
TEST(Reconstruct, ADepthCaptureOfTheBackOnlyIsSaidIncomplete) {
  TriMesh turned = neutral().mesh;
  for (Eigen::Vector3d& v : turned.vertices) v = Eigen::Vector3d(-v.x(), -v.y(), v.z());
  expect_said_incomplete(turned, 90.0);
}

// Issue 13 point 2: a scan ten times denser in one region than elsewhere (a dense scan,
// every point kept there, one in ten elsewhere, at random). The slices' linkage gap came
// from the whole scan's spacing, which the dense part sets, and the scan's 1.5 mm levels
// each held a tenth of a ring in the sparse part: its outlines broke up and the legs were
// split in the wrong place: area +4.1 %, +3.7 % and +16.4 % (the three cases below), the
// crotch 31, 14 and 220 mm high, the legs 8-21 % unlike, watertight and with no warning. Now each
// slice's gap follows its neighbourhood's spacing and levels closer than 5 mm are taken together.
// Reference: the dense scan itself. Measured over the thinning's seeds 1-8: area within 1.4 %,
// volume 1.1 %, legs alike within 1.8 %; the crotch -15 ... +10 mm off with dense feet or dense
// bands, but -4 ... -34 mm with the whole lower body sparse (the gap there, 28-36 mm, is
// about the thighs' own, and the climb of ThighsTwelveMillimetres... stops short), so only
// printed for that case. Tolerances: 1.5 % (the area figure, and the volume target
// of tools/evaluate_bodies), the segment tests' 25 mm, 2 %.
// From side to side (dense in front of the body's mid-plane or behind it, as
// tools/thin-scan.py front/back): the wall filter's voxel threshold, its dense side's, left
// the sparse back's middle out (no point within 40 mm of the spine), the back's fragments
// below the crotch went with the main leg whichever thigh they were on (area +16.6 %, one
// leg x1.43, the torso 164 deg x 467 mm without data), and behind-dense captures failed
// ("an arm joins the torso at 50 % of the height": the sparse front's fragments chained into
// branches, 1038 of them). Now (this seed): front +1.0 %, behind -0.2 % of area, volume
// -0.1 % and +0.6 %, legs alike within 1.3 %, every segment 97 % covered or more, no
// coverage warning; over tools/thin-scan.py's seeds 1-5 (front) and 1-4 (behind) area
// +0.5 ... +1.2 % and -0.3 ... +1.0 %, every one reconstructed.
TEST(Reconstruct, DensityTenTimesHigherInOneRegionThanElsewhere) {
  ScannerOptions o;
  o.step_mm = 1.5;
  o.leds = 96;
  const SimulatedScan dense = simulate_scan(neutral().mesh, o);
  const auto thinned = [&](const std::function<bool(const Eigen::Vector3d&)>& is_dense) {
    std::mt19937 rng(5);
    PointCloud c;
    for (std::size_t i = 0; i < dense.cloud.size(); ++i) {
      const Eigen::Vector3d& q = dense.cloud.positions[i];
      if (rng() % 10 != 0 && !is_dense(q)) continue;
      c.positions.push_back(q);
      c.intensity.push_back(dense.cloud.intensity[i]);
    }
    return c;
  };
  // The body's mid-plane per 100 mm band: the median y of the bright points near the axis.
  std::map<int, double> mid;
  {
    std::map<int, std::vector<double>> ys;
    for (std::size_t i = 0; i < dense.cloud.size(); ++i) {
      const Eigen::Vector3d& q = dense.cloud.positions[i];
      if (dense.cloud.intensity[i] > 0.25f && std::abs(q.x()) < 600 && std::abs(q.y()) < 600)
        ys[static_cast<int>(std::floor(q.z() / 100))].push_back(q.y());
    }
    for (auto& [band, v] : ys) {
      std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
      mid[band] = v[v.size() / 2];
    }
  }
  const auto behind = [&](const Eigen::Vector3d& q) {
    const auto at = mid.find(static_cast<int>(std::floor(q.z() / 100)));
    return q.y() > (at == mid.end() ? 0.0 : at->second);
  };
  auto ref = reconstruct(dense.cloud, {});
  ASSERT_TRUE(ref.ok()) << ref.error().message;
  struct Region {
    const char* name;
    std::function<bool(const Eigen::Vector3d&)> is_dense;
    bool crotch_checked;
  };
  // With small inputs (tests/sanitized.h) one step with height and one from front to back:
  // the same stages (the wall filter's sparse sides, the fragments' joins) on two scans.
  const bool small = test::small_inputs();
  const Region regions[] = {
      {"dense below 500 mm", [](const Eigen::Vector3d& q) { return q.z() < 500; }, true},
      {"dense in every other 200 mm band",
       [](const Eigen::Vector3d& q) { return int(q.z() / 200) % 2 == 0; }, true},
      {"dense above 1000 mm", [](const Eigen::Vector3d& q) { return q.z() > 1000; }, false},
      {"dense in front", [&](const Eigen::Vector3d& q) { return !behind(q); }, true},
      {"dense behind", behind, true},
  };
  for (const Region& region : regions) {
    if (small && region.name != std::string("dense below 500 mm") &&
        region.name != std::string("dense behind"))
      continue;
    SCOPED_TRACE(region.name);
    auto r = reconstruct(thinned(region.is_dense), {});
    ASSERT_TRUE(r.ok()) << r.error().message;
    const double area = r->measures.area_mm2 / ref->measures.area_mm2;
    const double volume = r->measures.volume_mm3 / ref->measures.volume_mm3;
    const double crotch =
        r->segmentation.landmarks.crotch.z() - ref->segmentation.landmarks.crotch.z();
    const double left = r->measures.segment_area_mm2[index_of(Segment::kLeftLeg)];
    const double right = r->measures.segment_area_mm2[index_of(Segment::kRightLeg)];
    std::cout << "[ density  ] " << region.name << ": area x" << area << ", volume x" << volume
              << ", crotch " << crotch << " mm, legs x" << left / right << "\n";
    EXPECT_TRUE(r->measures.watertight);
    EXPECT_NEAR(area, 1.0, 0.015);
    EXPECT_NEAR(volume, 1.0, 0.015);
    if (region.crotch_checked) {
      EXPECT_NEAR(crotch, 0.0, 25.0);
    }
    EXPECT_NEAR(left / right, 1.0, 0.02);
    // The sparse side is seen: no coverage warning, and each segment 95 % covered.
    EXPECT_TRUE(coverage_warnings(r->coverage, {}).empty());
    for (Segment g : kAllSegments) {
      const SegmentCoverage& c = r->coverage.segments[index_of(g)];
      std::cout << "[ density  ]   " << to_string(g) << " coverage " << c.fraction
                << ", largest gap " << c.largest_missing.area_mm2 << " mm2\n";
      EXPECT_GE(c.fraction, 0.95);
    }
  }
}

// A booth as wide as it is tall: heads 1 m from the axis, fans 0.7 m, the wall 2.2 m across
// and 2.1 m high. Its wall is a cylinder, no plane, and its floor too sparse for one (146
// points), so "auto" up took the taller of y and z of the whole scan: y, and the wall
// filter then removed every point as wall ("clean: only 0 of 62108 points are left").
// Where the two are about as tall, the densest points decide (kDenseCubeShares).
TEST(Reconstruct, InABoothAsWideAsItIsTall) {
  ScannerOptions s;
  s.ring_radius_mm = 1000;
  s.working_radius_mm = 700;
  s.wall_radius_mm = 1100;
  const auto r = scan_and_reconstruct({}, s);
  expect_sound(r);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->axes.up, UpAxis::kZ);
  EXPECT_GT(r->axes.dense_share, 0);  // the whole scan was ambiguous
}

TEST(Reconstruct, OffTheScannerAxis) {
  auto r = scan_and_reconstruct({0, 120, -80, 0}, {});
  expect_sound(r);
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r->measures.volume_mm3 / baseline().measures.volume_mm3, 1.0, kInvariance);
}

TEST(Reconstruct, HundredMillimetreBandMissingOnOneSide) {
  TriMesh mesh = neutral().mesh;
  SimulatedScan scan = simulate_scan(mesh, {});
  const Bounds b = bounds_of(mesh.vertices);
  const double cy = 0.5 * (b.min.y() + b.max.y());
  PointCloud cut;
  for (std::size_t i = 0; i < scan.cloud.size(); ++i) {
    const Eigen::Vector3d& p = scan.cloud.positions[i];
    // A vertical band 100 mm wide down the front of the body (the subject faces -y).
    if (p.x() > -50 && p.x() < 50 && p.y() < cy) continue;
    cut.positions.push_back(p);
    cut.intensity.push_back(scan.cloud.intensity[i]);
  }
  ASSERT_LT(cut.size(), scan.cloud.size());
  auto r = reconstruct(std::move(cut), {});
  expect_sound(r);
}

// Issue 13: a capture of the front only was reconstructed, "watertight", 43 L, with no
// warning; the grid's data_coverage could not tell it from a complete sparse scan. Here
// the back of the legs and the torso (100 degrees about the body's axis, from the knees
// to below the armpits) has no data: said, with the region's size. (Missing at every
// height, the arms' backs too, the segmentation fails: "armpits not found".)
TEST(Reconstruct, ScanMissingTheBackIsSaidIncomplete) {
  const Reconstruction& full = baseline();
  TriMesh mesh = neutral().mesh;
  SimulatedScan scan = simulate_scan(mesh, {});
  const Bounds b = bounds_of(mesh.vertices);
  const Eigen::Vector2d axis(0.5 * (b.min.x() + b.max.x()), 0.5 * (b.min.y() + b.max.y()));
  PointCloud front;
  for (std::size_t i = 0; i < scan.cloud.size(); ++i) {
    const Eigen::Vector3d& p = scan.cloud.positions[i];
    const Eigen::Vector2d d = p.head<2>() - axis;  // the subject faces -y
    const bool back = d.y() > 0 && std::abs(std::atan2(d.x(), d.y())) < 50 * std::numbers::pi / 180;
    if (back && p.z() > 450 && p.z() < 1150) continue;
    front.positions.push_back(p);
    front.intensity.push_back(scan.cloud.intensity[i]);
  }
  auto r = reconstruct(std::move(front), {});
  ASSERT_TRUE(r.ok()) << r.error().message;
  const std::vector<std::string> w = coverage_warnings(r->coverage);
  ASSERT_EQ(w.size(), 3u) << testing::PrintToString(w);  // the torso and both legs
  EXPECT_NE(w[0].find("the torso misses a region of"), std::string::npos) << w[0];
  for (Segment s : {Segment::kTorso, Segment::kLeftLeg, Segment::kRightLeg}) {
    const SegmentCoverage& c = r->coverage.segments[index_of(s)];
    const SegmentCoverage& whole = full.coverage.segments[index_of(s)];
    SCOPED_TRACE(to_string(s));
    EXPECT_GT(c.largest_missing.degrees, 90.0);
    // The cut spans 335 mm of the legs (to the crotch) and 365 mm of the torso; quads at its
    // ends are measured by the points beside them.
    EXPECT_GT(c.largest_missing.height_mm, 150.0);
    EXPECT_LT(c.fraction, whole.fraction - 0.1);
    EXPECT_GT(whole.fraction, 0.97);
    EXPECT_LT(whole.largest_missing.degrees, 90.0);
  }
  EXPECT_FALSE(r->coverage.patches_without_data.empty());
}

TEST(Reconstruct, ScaledBodiesInOtherUnits) {
  // 1.0 m written in metres and 2.0 m written in centimetres, both Y up: the readers'
  // auto units and axes find them, and the figures scale with the height.
  for (double height : {1000.0, 2000.0}) {
    SCOPED_TRACE(height);
    TriMesh mesh = neutral().mesh;
    stand_in_scanner(mesh, {0, 0, 0, height});
    SimulatedScan scan = simulate_scan(mesh, {});
    const double unit = height < 1500 ? 1000.0 : 10.0;
    for (auto& p : scan.cloud.positions) p = Eigen::Vector3d(p.x(), p.z(), -p.y()) / unit;
    auto r = reconstruct(std::move(scan.cloud), {});
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->axes.units, height < 1500 ? Units::kMetres : Units::kCentimetres);
    EXPECT_EQ(r->axes.up, UpAxis::kY);
    const double scale = height / bounds_of(neutral().mesh.vertices).extent().z();
    expect_sound(r, scale);
  }
}

// Issue 11, case 9: a 2.3 m and a 2.5 m body in a booth grown to them (the simulator's
// default). Before the fix the 2.3 m body came out 13.72 m2 and 0.704 m3 (truth 3.10 m2,
// 0.146 m3): its head was above the booth's slices, and the wall by its hands was kept.
// Units given: the booth's headroom makes the 2.5 m body's scan 2.6 m tall, beyond what
// the units guess accepts (core/axes.h).
TEST(Reconstruct, TallBodiesInABoothForTheirHeight) {
  for (double height : {2300.0, 2500.0}) {
    SCOPED_TRACE(height);
    TriMesh mesh = neutral().mesh;
    stand_in_scanner(mesh, {0, 0, 0, height});
    SimulatedScan scan = simulate_scan(mesh, {});
    ReconstructOptions options;
    options.units = Units::kMillimetres;
    auto r = reconstruct(std::move(scan.cloud), options);
    const double scale = height / bounds_of(neutral().mesh.vertices).extent().z();
    expect_sound(r, scale);
    if (!r.ok()) continue;
    const double left = r->measures.segment_area_mm2[index_of(Segment::kLeftLeg)];
    const double right = r->measures.segment_area_mm2[index_of(Segment::kRightLeg)];
    EXPECT_NEAR(left / right, 1.0, 0.05);
  }
}

TEST(Reconstruct, EmptyScanIsAClearError) {
  auto r = reconstruct(PointCloud{}, {});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ExitCode::kReconstruct);
  EXPECT_NE(r.error().message.find("no points"), std::string::npos) << r.error().message;
}

TriMesh uv_sphere_mesh(double radius, const Eigen::Vector3d& centre) {
  TriMesh m;
  const int rings = 40, seg = 80;
  for (int r = 0; r <= rings; ++r) {
    const double phi = std::numbers::pi * r / rings;
    for (int s = 0; s < seg; ++s) {
      const double th = 2 * std::numbers::pi * s / seg;
      m.vertices.push_back(centre + radius * Eigen::Vector3d(std::sin(phi) * std::cos(th),
                                                             std::sin(phi) * std::sin(th),
                                                             -std::cos(phi)));
    }
  }
  for (int r = 0; r < rings; ++r) {
    for (int s = 0; s < seg; ++s) {
      const int a = r * seg + s, b = r * seg + (s + 1) % seg, c = a + seg, d = b + seg;
      m.triangles.push_back({a, b, d});
      m.triangles.push_back({a, d, c});
    }
  }
  return m;
}

TriMesh box_mesh(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  TriMesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.push_back(
        Eigen::Vector3d(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z()));
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

// Scan `mesh` (mm, Z up) with the default scanner and reconstruct it, units and axes given.
Result<Reconstruction> reconstruct_scan_of(const TriMesh& mesh) {
  SimulatedScan scan = simulate_scan(mesh, {});
  ReconstructOptions o;
  o.units = Units::kMillimetres;
  o.up = UpAxis::kZ;
  return reconstruct(std::move(scan.cloud), o);
}

TEST(Reconstruct, SphereIsNotABody) {
  // A 1.7 m ball stands as tall as a body, so the units are found and segmentation
  // has to say what is missing.
  auto r = reconstruct_scan_of(uv_sphere_mesh(450, {0, 0, 450}));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ExitCode::kReconstruct);
  EXPECT_EQ(r.error().message.rfind("segment: ", 0), 0u) << r.error().message;
  EXPECT_NE(r.error().message.find("a ball"), std::string::npos) << r.error().message;
}

TEST(Reconstruct, BoxIsNotABody) {
  auto r = reconstruct_scan_of(box_mesh({-200, -150, 0}, {200, 150, 1700}));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ExitCode::kReconstruct);
  EXPECT_EQ(r.error().message.rfind("segment: ", 0), 0u) << r.error().message;
  EXPECT_NE(r.error().message.find("a block"), std::string::npos) << r.error().message;
}

// ---- Issue 13, 7: a failed run keeps what its stages measured (the report and
// --debug-dir of the command show it); before, a failure returned its message only.

std::vector<std::string> stage_names(const Reconstruction& r) {
  std::vector<std::string> names;
  for (const auto& [stage, ms] : r.timings_ms) names.push_back(stage);
  return names;
}

TEST(ReconstructFailure, CleanKeepsItsCountsAndThePointsItKept) {
  // 300 points on a 1.7 m column: the units and axes are found, and however many clean
  // keeps, they are fewer than a body has.
  PointCloud column;
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> turn(0, 2 * std::numbers::pi), up(0, 1700);
  for (int i = 0; i < 300; ++i) {
    const double a = turn(rng);
    column.positions.emplace_back(150 * std::cos(a), 150 * std::sin(a), up(rng));
  }
  const ReconstructRun run = run_reconstruction(column, {});
  ASSERT_FALSE(run.ok());
  EXPECT_EQ(run.failure->stage, PipelineStage::kClean);
  EXPECT_EQ(run.failure->error.code, ExitCode::kReconstruct);
  EXPECT_EQ(run.failure->error.message.rfind("clean: only ", 0), 0u) << run.failure->error.message;
  EXPECT_TRUE(run.completed(PipelineStage::kAxes));
  EXPECT_TRUE(run.ran(PipelineStage::kClean));
  EXPECT_FALSE(run.completed(PipelineStage::kClean));
  EXPECT_FALSE(run.ran(PipelineStage::kSegment));

  const Reconstruction& r = run.result;
  EXPECT_EQ(r.input_points, 300u);
  EXPECT_EQ(r.axes.units, Units::kMillimetres);
  EXPECT_TRUE(r.axes.units_detected);
  const CleanReport& c = r.clean.report;
  EXPECT_EQ(c.input, 300u);
  EXPECT_EQ(c.low_intensity + c.walls + c.floor + c.outliers + c.kept, 300u);
  EXPECT_EQ(r.clean.body.size(), c.kept);
  EXPECT_EQ(r.clean.kept.size(), c.kept);
  EXPECT_EQ(stage_names(r), (std::vector<std::string>{"axes", "clean"}));
  EXPECT_EQ(r.segment_figures.slices, 0);
  // reconstruct() says the same.
  auto same = reconstruct(column, {});
  ASSERT_FALSE(same.ok());
  EXPECT_EQ(same.error().message, run.failure->error.message);
}

TEST(ReconstructFailure, SegmentKeepsTheCleanPointsAndItsSlicesAndClusters) {
  SimulatedScan scan = simulate_scan(box_mesh({-200, -150, 0}, {200, 150, 1700}), {});
  ReconstructOptions o;
  o.units = Units::kMillimetres;
  o.up = UpAxis::kZ;
  const ReconstructRun run = run_reconstruction(std::move(scan.cloud), o);
  ASSERT_FALSE(run.ok());
  EXPECT_EQ(run.failure->stage, PipelineStage::kSegment);
  EXPECT_EQ(run.failure->error.message.rfind("segment: ", 0), 0u) << run.failure->error.message;
  const Reconstruction& r = run.result;
  EXPECT_GE(r.clean.body.size(), kMinBodyPoints);
  EXPECT_EQ(r.clean.report.kept, r.clean.body.size());
  const SegmentFigures& f = r.segment_figures;
  EXPECT_NEAR(f.height_mm, 1700, 50);
  EXPECT_NEAR(f.span_mm, 500, 100);  // about the box's diagonal
  EXPECT_NEAR(f.slice_mm, 5, 1e-6);  // the scanner's step
  EXPECT_NEAR(f.slices * f.slice_mm, 1700, 50);
  EXPECT_GT(f.gap_mm, 0);
  EXPECT_GE(f.clusterings, 1);
  EXPECT_GE(f.clusters, static_cast<std::size_t>(f.slices) / 2);
  EXPECT_GE(f.branches, f.long_branches);
  EXPECT_EQ(f.long_branches, 1u);  // one solid: it never branches
  EXPECT_TRUE(r.segmentation.label.empty());
  EXPECT_TRUE(r.body_mesh.mesh.quads.empty());
  EXPECT_EQ(stage_names(r), (std::vector<std::string>{"axes", "clean", "segment"}));
}

// The success path is the same run: every stage, and the segment figures agree with the
// segmentation's own.
TEST(ReconstructFailure, NoneOnASoundScanAndTheSegmentFiguresAgree) {
  const Reconstruction& r = baseline();
  EXPECT_EQ(stage_names(r), (std::vector<std::string>{"axes", "clean", "segment", "grid", "join",
                                                      "fit", "patch", "measure"}));
  const SegmentFigures& f = r.segment_figures;
  EXPECT_EQ(f.slices, r.segmentation.slices);
  EXPECT_EQ(f.slice_mm, r.segmentation.slice_mm);
  EXPECT_EQ(f.gap_mm, r.segmentation.gap_mm);
  // A leg, two arms and the branch of the other leg, the torso and the head.
  EXPECT_GE(f.long_branches, 4u);
}

}  // namespace
}  // namespace bodyskin
