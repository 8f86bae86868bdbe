// Landmarks and segments (src/segment): the ground-truth MakeHuman bodies scanned by the
// virtual body-line scanner, checked against truths taken from the meshes themselves,
// and each assumption of paper section 3.2 broken on purpose.
//
// Frame of the bodies: read as metres, Y up; normalize_axes turns (x, y, z) into
// (x, -z, y), so a MakeHuman body (facing +Z in its own frame) faces -Y here and the
// subject's left is +X. Each body is centred on the footprint with its lowest point at
// z = 0 before any rotation, offset or scaling; checks on the labels are made in this
// unrotated frame.
#include "segment/segment.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <numbers>
#include <numeric>
#include <optional>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "clean/clean.h"
#include "core/axes.h"
#include "core/tri_mesh.h"
#include "io/mesh_reader.h"
#include "sanitized.h"
#include "simulate/body_line_scanner.h"
#include "simulate/pose.h"

namespace bodyskin {
namespace {

constexpr double kPi = std::numbers::pi;

// ---- Tolerances (measured worst cases in brackets, over the 4 bodies, rotations,
// offsets, noise 0-3 mm, 5 and 10 mm slices, a missing band, 1.0-2.0 m heights) ----

// The crotch slice sees the thighs' inner surfaces through ~25 mm of sampling
// (the heads' rays are ~27 mm apart at the body) [20 mm].
constexpr double kCrotchTolMm = 25.0;
// The armpit's fold is seen by few rays; the web above it sometimes by none [32 mm].
constexpr double kArmpitTolMm = 35.0;
// A hand tip lies between two slices: one slice step, and 10 mm more because a
// fingertip (~15 mm wide) is narrower than the heads' ray spacing, so its last slice
// may get no ray [18 mm at 10 mm slices on the 2 m body].
constexpr double kTipSlackMm = 10.0;
// The subject faces -Y in the unrotated frame [1.5 deg].
constexpr double kForwardTolDeg = 15.0;
// Points of a labelled limb on the wrong side of the body's midplane (unrotated X):
// none with noise 0; range noise can push a few points at the crotch across [3].
constexpr double kWrongSideShare = 0.002;

// ---- Mesh truths: loops of the mesh's horizontal cross-sections ----------------------

struct Loop {
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  double length = 0, xmin = 1e300, xmax = -1e300;
};

// The loops of `mesh` cut by the plane z = h (segments joined by the mesh edges they
// cross).
std::vector<Loop> loops_at(const TriMesh& mesh, double h) {
  std::vector<std::array<Eigen::Vector2d, 2>> segs;
  std::vector<std::array<long long, 2>> edges;
  const auto cross = [&](int a, int b) {
    const Eigen::Vector3d& u = mesh.vertices[a];
    const Eigen::Vector3d& v = mesh.vertices[b];
    const double s = (h - u.z()) / (v.z() - u.z());
    return Eigen::Vector2d(u.head<2>() + s * (v - u).head<2>());
  };
  const auto edge = [](int a, int b) {
    return static_cast<long long>(std::min(a, b)) * 100000000LL + std::max(a, b);
  };
  for (const auto& t : mesh.triangles) {
    bool above[3];
    for (int i = 0; i < 3; ++i) above[i] = mesh.vertices[t[i]].z() >= h;
    if (above[0] == above[1] && above[1] == above[2]) continue;
    const int lone = above[0] == above[1] ? 2 : (above[0] == above[2] ? 1 : 0);
    const int p = t[lone], q = t[(lone + 1) % 3], r = t[(lone + 2) % 3];
    segs.push_back({cross(p, q), cross(p, r)});
    edges.push_back({edge(p, q), edge(p, r)});
  }
  std::vector<int> parent(segs.size());
  std::iota(parent.begin(), parent.end(), 0);
  std::function<int(int)> find = [&](int a) {
    return parent[a] == a ? a : parent[a] = find(parent[a]);
  };
  std::map<long long, int> first;
  for (std::size_t i = 0; i < segs.size(); ++i) {
    for (long long e : edges[i]) {
      const auto [it, fresh] = first.emplace(e, static_cast<int>(i));
      if (!fresh) parent[find(static_cast<int>(i))] = find(it->second);
    }
  }
  std::map<int, Loop> by_root;
  for (std::size_t i = 0; i < segs.size(); ++i) {
    Loop& l = by_root[find(static_cast<int>(i))];
    const double len = (segs[i][1] - segs[i][0]).norm();
    l.centroid += len * 0.5 * (segs[i][0] + segs[i][1]);
    l.length += len;
    for (const auto& s : segs[i]) {
      l.xmin = std::min(l.xmin, s.x());
      l.xmax = std::max(l.xmax, s.x());
    }
  }
  std::vector<Loop> out;
  for (auto& [root, l] : by_root) {
    if (l.length > 0) l.centroid /= l.length;
    out.push_back(l);
  }
  return out;
}

// Truths of an unrotated body (mm): top, crotch (the highest height with two leg
// loops), armpits (going up from the hands, the last height at which the arm's loop
// is still apart), hand tips (lowest vertices far out to each side).
struct Truth {
  double top = 0, crotch = 0, left_armpit = 0, right_armpit = 0, left_hand = 0, right_hand = 0;
};
constexpr double kLimbLoopMm = 150;  // a loop longer than this is a limb, not an ear or a fingertip

Truth mesh_truth(const TriMesh& mesh) {
  Truth t;
  for (const auto& v : mesh.vertices) t.top = std::max(t.top, v.z());
  for (double z = 1; z < 0.65 * t.top; z += 0.5) {
    int legs = 0;
    for (const Loop& l : loops_at(mesh, z)) {
      if (l.length > kLimbLoopMm && l.xmin * l.xmax > 0 && std::abs(l.centroid.x()) < 0.15 * t.top)
        ++legs;
    }
    if (legs >= 2) t.crotch = z;
  }
  t.left_hand = t.right_hand = 1e300;
  for (const auto& v : mesh.vertices) {
    if (v.z() < 0.2 * t.top) continue;
    if (v.x() > 0.15 * t.top) t.left_hand = std::min(t.left_hand, v.z());
    if (v.x() < -0.15 * t.top) t.right_hand = std::min(t.right_hand, v.z());
  }
  bool left = true, right = true;
  for (double z = std::max(t.left_hand, t.right_hand) + 0.09 * t.top; z < t.top && (left || right);
       z += 0.5) {
    bool l_apart = false, r_apart = false;
    for (const Loop& l : loops_at(mesh, z)) {
      if (l.length < kLimbLoopMm) continue;
      if (l.xmin > 0 && l.centroid.x() > 0.07 * t.top) l_apart = true;
      if (l.xmax < 0 && l.centroid.x() < -0.07 * t.top) r_apart = true;
    }
    if (left && l_apart) t.left_armpit = z;
    if (right && r_apart) t.right_armpit = z;
    left = left && l_apart;
    right = right && r_apart;
  }
  return t;
}

// ---- The ground-truth bodies -----------------------------------------------------------

struct Body {
  TriMesh mesh;  // mm, Z up, footprint centred, lowest point at z = 0
  Truth truth;
};

const Body* truth_body(const std::string& name) {
  static std::map<std::string, std::optional<Body>> cache;
  auto it = cache.find(name);
  if (it == cache.end()) {
    std::optional<Body> body;
    const std::string path = std::string(BODYSKIN_BODIES_DIR) + "/mh_body_" + name + ".obj";
    if (std::filesystem::exists(path)) {
      auto mesh = read_mesh(path);
      if (mesh.ok() && normalize_axes(mesh->vertices, Units::kMetres, UpAxis::kY).ok()) {
        const Bounds b = bounds_of(mesh->vertices);
        const Eigen::Vector3d shift(0.5 * (b.min.x() + b.max.x()), 0.5 * (b.min.y() + b.max.y()),
                                    b.min.z());
        for (auto& v : mesh->vertices) v -= shift;
        body = Body{*mesh, mesh_truth(*mesh)};
      }
    }
    it = cache.emplace(name, std::move(body)).first;
  }
  return it->second ? &*it->second : nullptr;
}

#define REQUIRE_BODY(var, name)       \
  const Body* var = truth_body(name); \
  if (!var) FAIL() << "cannot read body " << name << " under " << BODYSKIN_BODIES_DIR

// How a body is placed and scanned.
struct Placement {
  double rotate_deg = 0;            // about the vertical, before the offset
  Eigen::Vector2d offset = {0, 0};  // mm, from the scanner's axis
  double height_mm = 0;             // 0: as modelled
  double noise_mm = 0;
  double step_mm = 5;
  double band_mm = 0;  // drop a vertical band this wide at the front
  std::uint64_t seed = 1;
  bool wide_booth = false;  // a booth that holds a body well off the axis
};

struct Scan {
  PointCloud cloud;
  std::vector<Eigen::Vector3d> body_frame;  // each point in the unrotated, unscaled body frame
  double scale = 1;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
};

ScannerOptions clean_options(const Placement& pl) {
  ScannerOptions o;
  o.secondary_fraction = 0;
  o.outlier_fraction = 0;
  o.walls = false;
  o.noise_mm = pl.noise_mm;
  o.step_mm = pl.step_mm;
  o.seed = pl.seed;
  if (pl.wide_booth) {
    o.ring_radius_mm = 1100;
    o.working_radius_mm = 800;
    o.wall_radius_mm = 1150;
  }
  return o;
}

Scan scan_body(const Body& body, const Placement& pl) {
  Scan s;
  s.scale = pl.height_mm > 0 ? pl.height_mm / body.truth.top : 1.0;
  s.rotation =
      Eigen::AngleAxisd(pl.rotate_deg * kPi / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d offset(pl.offset.x(), pl.offset.y(), 0);
  TriMesh mesh = body.mesh;
  for (auto& v : mesh.vertices) v = s.rotation * (s.scale * v) + offset;
  const SimulatedScan raw = simulate_scan(mesh, clean_options(pl));
  for (const auto& q : raw.cloud.positions) {
    const Eigen::Vector3d b = s.rotation.transpose() * (q - offset) / s.scale;
    if (pl.band_mm > 0 && std::abs(b.x()) * s.scale < 0.5 * pl.band_mm && b.y() < 0) continue;
    s.cloud.positions.push_back(q);
    s.body_frame.push_back(b);
  }
  return s;
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180 / kPi;
}

// Every check of a successful segmentation of `scan` of `body` placed as `pl`.
void expect_body_segmented(const Body& body, const Placement& pl, const Scan& scan,
                           const Segmentation& seg) {
  const Landmarks& lm = seg.landmarks;
  const Truth& tr = body.truth;
  const double s = scan.scale;
  SCOPED_TRACE("rotate " + std::to_string(pl.rotate_deg) + " height " + std::to_string(s * tr.top) +
               " noise " + std::to_string(pl.noise_mm) + " step " + std::to_string(pl.step_mm) +
               " band " + std::to_string(pl.band_mm));
  // Heights.
  EXPECT_LE(s * tr.top - lm.head_top.z(), pl.step_mm + 1e-9);
  EXPECT_GE(s * tr.top - lm.head_top.z(), 0.0);
  EXPECT_NEAR(lm.crotch.z(), s * tr.crotch, kCrotchTolMm);
  EXPECT_NEAR(lm.left_armpit.z(), s * tr.left_armpit, kArmpitTolMm);
  EXPECT_NEAR(lm.right_armpit.z(), s * tr.right_armpit, kArmpitTolMm);
  EXPECT_NEAR(lm.left_hand.z(), s * tr.left_hand, pl.step_mm + kTipSlackMm);
  EXPECT_NEAR(lm.right_hand.z(), s * tr.right_hand, pl.step_mm + kTipSlackMm);
  EXPECT_NEAR(lm.left_foot.z(), 0.0, pl.step_mm);
  EXPECT_NEAR(lm.right_foot.z(), 0.0, pl.step_mm);
  // Facing, left, and the landmarks on their sides (in the body frame).
  const Eigen::Vector3d fwd = scan.rotation.transpose() * lm.forward;
  EXPECT_TRUE(lm.facing_found);
  EXPECT_LT(angle_deg(fwd, Eigen::Vector3d(0, -1, 0)), kForwardTolDeg);
  EXPECT_NEAR(lm.forward.norm(), 1.0, 1e-9);
  EXPECT_NEAR(lm.forward.z(), 0.0, 1e-12);
  EXPECT_LT((lm.left - Eigen::Vector3d::UnitZ().cross(lm.forward)).norm(), 1e-9);
  const Eigen::Vector3d offset(pl.offset.x(), pl.offset.y(), 0);
  const auto body_x = [&](const Eigen::Vector3d& q) {
    return (scan.rotation.transpose() * (q - offset)).x();
  };
  EXPECT_GT(body_x(lm.left_hand), 0.0);
  EXPECT_LT(body_x(lm.right_hand), 0.0);
  EXPECT_GT(body_x(lm.left_armpit), 0.0);
  EXPECT_LT(body_x(lm.right_armpit), 0.0);
  EXPECT_GT(body_x(lm.left_foot), 0.0);
  EXPECT_LT(body_x(lm.right_foot), 0.0);
  EXPECT_NEAR(body_x(lm.crotch), 0.0, 0.03 * s * tr.top);
  EXPECT_NEAR(body_x(lm.head_top), 0.0, 0.03 * s * tr.top);
  EXPECT_GT(lm.c7.z(), std::max(lm.left_armpit.z(), lm.right_armpit.z()));
  EXPECT_LT(lm.c7.z(), lm.head_top.z() - 0.1 * s * tr.top);
  EXPECT_GT((scan.rotation.transpose() * (lm.c7 - offset)).y(), 0.0) << "C7 is on the back (+Y)";

  // Labels: every point, each limb on its side, each segment between its cuts.
  ASSERT_EQ(seg.label.size(), scan.cloud.size());
  ASSERT_EQ(seg.slice.size(), scan.cloud.size());
  std::size_t wrong_side = 0, off_slice = 0, off_range = 0, off_cut = 0;
  std::array<std::size_t, kSegmentCount> count{};
  const double half = 0.5 * seg.slice_mm + 1e-9;
  const LandmarkSlices& ls = seg.landmark_slices;
  for (std::size_t i = 0; i < scan.cloud.size(); ++i) {
    const Segment g = seg.label[i];
    const double x = scan.body_frame[i].x(), z = scan.cloud.positions[i].z();
    ++count[index_of(g)];
    if ((g == Segment::kLeftArm || g == Segment::kLeftLeg) && x < 0) ++wrong_side;
    if ((g == Segment::kRightArm || g == Segment::kRightLeg) && x > 0) ++wrong_side;
    const int k = seg.slice[i];
    if (std::abs(z - seg.slice_z(k)) > half) ++off_slice;
    const auto& r = seg.range[index_of(g)];
    if (k < r.first || k > r.last) ++off_range;
    bool in_cut = true;
    switch (g) {
      case Segment::kLeftLeg:
      case Segment::kRightLeg:
        in_cut = k <= ls.crotch;
        break;
      case Segment::kTorso:
        in_cut = k > ls.crotch && k <= seg.torso_top_slice;
        break;
      case Segment::kLeftArm:
        in_cut = k <= ls.left_armpit;
        break;
      case Segment::kRightArm:
        in_cut = k <= ls.right_armpit;
        break;
      case Segment::kHead:
        in_cut = k > seg.torso_top_slice;
        break;
    }
    if (!in_cut) ++off_cut;
  }
  EXPECT_EQ(off_slice, 0u) << "points outside their slice";
  EXPECT_EQ(off_range, 0u) << "points outside their segment's slice range";
  EXPECT_EQ(off_cut, 0u) << "points outside their segment's cuts";
  EXPECT_LE(static_cast<double>(wrong_side),
            kWrongSideShare * static_cast<double>(scan.cloud.size()));
  for (Segment g : kAllSegments) EXPECT_GT(count[index_of(g)], 100u) << to_string(g);
  EXPECT_EQ(seg.torso_top_slice,
            std::min(seg.landmark_slices.left_armpit, seg.landmark_slices.right_armpit));
  EXPECT_NEAR(seg.slice_mm, pl.step_mm, 1e-9);
}

void check_body(const std::string& name, const Placement& pl) {
  const Body* body = truth_body(name);
  ASSERT_NE(body, nullptr);
  const Scan scan = scan_body(*body, pl);
  const auto seg = segment_body(scan.cloud);
  ASSERT_TRUE(seg.ok()) << seg.error().message;
  expect_body_segmented(*body, pl, scan, *seg);
}

// ---- The four bodies as modelled, then placed and scanned in other ways --------------

class TruthBody : public ::testing::TestWithParam<std::string> {};

TEST_P(TruthBody, LandmarksMatchTheMeshAndLabelsLieWhereTheyShould) {
  REQUIRE_BODY(body, GetParam());
  check_body(GetParam(), {});
}

TEST_P(TruthBody, RotationsAboutTheVerticalGiveTheSameHeightsAndSides) {
  REQUIRE_BODY(body, GetParam());
  for (double deg : {45.0, 90.0, 170.0}) check_body(GetParam(), {.rotate_deg = deg, .step_mm = 10});
}

TEST_P(TruthBody, NoiseThreeMillimetres) {
  REQUIRE_BODY(body, GetParam());
  check_body(GetParam(), {.rotate_deg = 120, .noise_mm = 3, .seed = 7});
}

TEST_P(TruthBody, MissingBandAtTheFront) {
  REQUIRE_BODY(body, GetParam());
  check_body(GetParam(), {.rotate_deg = 70, .noise_mm = 2, .band_mm = 100, .seed = 3});
}

// With small inputs (tests/sanitized.h) the neutral body stands for all four: each takes
// the same code paths, and a scan and segmentation of one is some 25 s there.
INSTANTIATE_TEST_SUITE_P(Bodies, TruthBody,
                         ::testing::ValuesIn(test::small_inputs()
                                                 ? std::vector<std::string>{"neutral"}
                                                 : std::vector<std::string>{"raw", "neutral",
                                                                            "female", "male"}));

TEST(Segment, BodyOffTheScannerAxis) {
  REQUIRE_BODY(body, "neutral");
  check_body("neutral", {.rotate_deg = -30, .offset = {250, 0}, .step_mm = 10, .wide_booth = true});
  check_body("neutral", {.rotate_deg = 0, .offset = {0, 250}, .step_mm = 10});
}

// The narrowest gap across x between an arm's loop and the torso's, from the hands up to
// 40 mm below the armpit (the left arm; the body is symmetric).
double arm_gap(const TriMesh& mesh, const Truth& t) {
  double gap = 1e300;
  for (double z = t.left_hand + 50; z < t.left_armpit - 40; z += 2) {
    double arm = 1e300, torso = -1e300;
    for (const Loop& l : loops_at(mesh, z)) {
      if (l.length < kLimbLoopMm) continue;
      if (l.xmin > 0 && l.centroid.x() > 0.07 * t.top) arm = std::min(arm, l.xmin);
      if (l.xmin < 0 && l.xmax > 0) torso = std::max(torso, l.xmax);
    }
    if (arm < 1e300 && torso > -1e300) gap = std::min(gap, arm - torso);
  }
  return gap;
}

// Arms hanging 14 mm from the torso (the neutral body's arms swung 28 degrees in about the
// shoulders, simulate/pose.h; the armpit from the mesh's cross-sections): the tree
// merges each arm with the torso ~100 mm below the armpit, and the line's climb (at most
// 80 mm, ended by the arm's own surface near the line) put the armpits 43-83 mm low (the
// torso 18 % small on the whole pipeline). Each arm's points are followed now, up to where
// the arm and the torso are one outline: measured 2-17 mm high. Tolerance: kArmpitTolMm.
TEST(Segment, ArmsFourteenMillimetresFromTheTorsoAreSplitUpToTheArmpit) {
  REQUIRE_BODY(body, "neutral");
  Body swung{body->mesh, {}};
  swing_arms(swung.mesh, 28);
  swung.truth = mesh_truth(swung.mesh);
  const double gap = arm_gap(swung.mesh, swung.truth);
  std::cout << "[ arms     ] swung 28 deg: " << gap << " mm from the torso, armpits at "
            << swung.truth.left_armpit << " mm\n";
  ASSERT_GT(gap, 10);
  ASSERT_LT(gap, 20);
  for (const std::uint64_t seed : {1u, 2u}) {
    SCOPED_TRACE(seed);
    const Scan scan = scan_body(swung, {.noise_mm = 1, .seed = seed});
    const auto seg = segment_body(scan.cloud);
    ASSERT_TRUE(seg.ok()) << seg.error().message;
    std::cout << "[ arms     ] seed " << seed << ": armpits "
              << seg->landmarks.left_armpit.z() - swung.truth.left_armpit << ", "
              << seg->landmarks.right_armpit.z() - swung.truth.right_armpit << " mm\n";
    EXPECT_NEAR(seg->landmarks.left_armpit.z(), swung.truth.left_armpit, kArmpitTolMm);
    EXPECT_NEAR(seg->landmarks.right_armpit.z(), swung.truth.right_armpit, kArmpitTolMm);
  }
}

TEST(Segment, OneAndTwoMetresTall) {
  REQUIRE_BODY(body, "female");
  check_body("female", {.height_mm = 1000});
  check_body("male", {.height_mm = 2000, .step_mm = 10});
  check_body("neutral", {.height_mm = 1000, .noise_mm = 3, .step_mm = 10, .band_mm = 100});
}

TEST(Segment, SliceThicknessIsTheScannersSpacing) {
  REQUIRE_BODY(body, "neutral");
  const Scan scan = scan_body(*body, {.step_mm = 10});
  const auto seg = segment_body(scan.cloud);
  ASSERT_TRUE(seg.ok()) << seg.error().message;
  EXPECT_NEAR(seg->slice_mm, 10.0, 1e-9);
  EXPECT_NEAR(seg->slice_z(0), 5.0, 1e-9);  // the scanner's first slice, (0 + 0.5) * step
  // The option overrides it.
  const auto thick = segment_body(scan.cloud, {.slice_mm = 20});
  ASSERT_TRUE(thick.ok()) << thick.error().message;
  EXPECT_NEAR(thick->slice_mm, 20.0, 1e-9);
}

TEST(Segment, ContinuousHeightsAreBinned) {
  // Another scanner: z not on levels (jittered by up to +-2 mm): binned at 5 mm.
  REQUIRE_BODY(body, "male");
  Scan scan = scan_body(*body, {.rotate_deg = 20, .noise_mm = 1, .step_mm = 4});
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> jitter(-2, 2);
  for (auto& q : scan.cloud.positions) q.z() += jitter(rng);
  const auto seg = segment_body(scan.cloud);
  ASSERT_TRUE(seg.ok()) << seg.error().message;
  EXPECT_NEAR(seg->slice_mm, 5.0, 1e-9);
  EXPECT_NEAR(seg->landmarks.crotch.z(), body->truth.crotch, kCrotchTolMm + 5);
  EXPECT_NEAR(seg->landmarks.left_armpit.z(), body->truth.left_armpit, kArmpitTolMm + 5);
  EXPECT_NEAR(seg->landmarks.right_armpit.z(), body->truth.right_armpit, kArmpitTolMm + 5);
}

TEST(Segment, StrayPointsOfADenseScanDoNotJoinTheThighs) {
  // Issue 11 case 8: of a 49 M-point scan the cleaner keeps a share of the outliers, single
  // points scattered through the gap between the thighs, and they chained the legs into
  // one part below the crotch. Here a dense scan (0.5 mm levels, 128 rays a head; 0.8 M
  // points, binned at 5 mm as their heights are jittered) and in each 5 mm bin up to
  // 150 mm below the crotch a row of single points 8 mm apart (under the 10 mm linkage
  // gap) from one thigh's inner face to the other's: 173 points, 0.02 % of the scan.
  // Linked, they put the crotch at the lowest row (637 mm); a cell of a tenth of its
  // slice's mean or less links none, within its slice or to the one below.
  REQUIRE_BODY(body, "neutral");
  ScannerOptions o = clean_options({.step_mm = 0.5});
  o.leds = 128;
  PointCloud dense = simulate_scan(body->mesh, o).cloud;
  // Heights off the scanner's levels, as another scanner's: binned at 5 mm.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> jitter(-0.25, 0.25);
  for (auto& q : dense.positions) q.z() += jitter(rng);
  // Per 5 mm below the crotch: the thighs' inner faces (the points nearest x = 0 on
  // either side, within 30 mm of the legs' mean y).
  struct Gap {
    double y = 0, left = 1e9, right = -1e9, left_y = 0, right_y = 0;
    int n = 0;
  };
  std::map<int, Gap> gaps;
  const auto bin = [](double z) { return static_cast<int>(std::floor(z / 5)); };
  for (const auto& q : dense.positions) {
    if (q.z() > body->truth.crotch - 150 && q.z() < body->truth.crotch - 10 &&
        std::abs(q.x()) < 200) {
      gaps[bin(q.z())].y += q.y();
      ++gaps[bin(q.z())].n;
    }
  }
  for (auto& [k, g] : gaps) g.y /= g.n;
  for (const auto& q : dense.positions) {
    auto it = gaps.find(bin(q.z()));
    if (it == gaps.end() || std::abs(q.y() - it->second.y) > 30) continue;
    Gap& g = it->second;
    if (q.x() > 0 && q.x() < g.left) std::tie(g.left, g.left_y) = std::pair(q.x(), q.y());
    if (q.x() < 0 && q.x() > g.right) std::tie(g.right, g.right_y) = std::pair(q.x(), q.y());
  }
  std::size_t stray = 0;
  const std::size_t scanned = dense.size();
  for (const auto& [k, g] : gaps) {
    if (g.left > 1e8 || g.right < -1e8) continue;
    const Eigen::Vector2d a(g.right, g.right_y), b(g.left, g.left_y);
    const int n = static_cast<int>(std::ceil((b - a).norm() / 8));
    for (int i = 1; i < n; ++i, ++stray) {
      const Eigen::Vector2d p = a + (b - a) * i / n;
      dense.positions.emplace_back(p.x(), p.y(), 5 * k + 2.5);
    }
  }
  ASSERT_GT(stray, 20u);
  ASSERT_LT(stray, scanned / 1000);
  const auto seg = segment_body(dense);
  ASSERT_TRUE(seg.ok()) << seg.error().message;
  EXPECT_NEAR(seg->landmarks.crotch.z(), body->truth.crotch, kCrotchTolMm);
  EXPECT_GT(seg->landmarks.left_foot.x(), 0.0);
  EXPECT_LT(seg->landmarks.right_foot.x(), 0.0);
}

TEST(Segment, ThroughTheCleanStage) {
  // A scan with every artefact on (secondary reflections, outliers, walls, floor),
  // cleaned, then segmented; labels map back through `kept`.
  REQUIRE_BODY(body, "neutral");
  ScannerOptions o;  // defaults: noise 1 mm, 40% secondaries, outliers, walls, floor
  o.step_mm = 5;
  TriMesh mesh = body->mesh;
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (auto& v : mesh.vertices) v = r * v;
  const SimulatedScan raw = simulate_scan(mesh, o);
  const auto cleaned = clean_scan(raw.cloud);
  ASSERT_TRUE(cleaned.ok()) << cleaned.error().message;
  const auto seg = segment_body(cleaned->body);
  ASSERT_TRUE(seg.ok()) << seg.error().message;
  const Truth& tr = body->truth;
  const Landmarks& lm = seg->landmarks;
  EXPECT_NEAR(lm.crotch.z(), tr.crotch, kCrotchTolMm);
  EXPECT_NEAR(lm.left_armpit.z(), tr.left_armpit, kArmpitTolMm);
  EXPECT_NEAR(lm.right_armpit.z(), tr.right_armpit, kArmpitTolMm);
  EXPECT_NEAR(lm.head_top.z(), tr.top, o.step_mm + kTipSlackMm);
  EXPECT_LT(angle_deg(r.transpose() * lm.forward, Eigen::Vector3d(0, -1, 0)), kForwardTolDeg);
  std::size_t wrong = 0, limbs = 0;
  for (std::size_t i = 0; i < seg->label.size(); ++i) {
    const double x = (r.transpose() * cleaned->body.positions[i]).x();
    const Segment g = seg->label[i];
    if (g == Segment::kHead || g == Segment::kTorso) continue;
    ++limbs;
    const bool left = g == Segment::kLeftArm || g == Segment::kLeftLeg;
    if ((left && x < 0) || (!left && x > 0)) ++wrong;
  }
  EXPECT_LT(static_cast<double>(wrong), 0.005 * static_cast<double>(limbs));
}

// ---- Simple shapes: a mannequin of cylinders, a sphere, a box -------------------

// A closed cylinder from a to b, elliptic when rw > 0 (radius r along the first
// normal, axis x Z or axis x X, and rw along the second).
void add_cylinder(TriMesh& m, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r,
                  double rw = 0, int sides = 32) {
  if (rw <= 0) rw = r;
  const Eigen::Vector3d axis = (b - a).normalized();
  const Eigen::Vector3d u = (std::abs(axis.z()) < 0.9 ? axis.cross(Eigen::Vector3d::UnitZ())
                                                      : axis.cross(Eigen::Vector3d::UnitX()))
                                .normalized();
  const Eigen::Vector3d w = axis.cross(u);
  const int base = static_cast<int>(m.vertices.size());
  for (int i = 0; i < sides; ++i) {
    const double t = 2 * kPi * i / sides;
    const Eigen::Vector3d d = r * std::cos(t) * u + rw * std::sin(t) * w;
    m.vertices.push_back(a + d);
    m.vertices.push_back(b + d);
  }
  m.vertices.push_back(a);
  m.vertices.push_back(b);
  const int ca = base + 2 * sides, cb = ca + 1;
  for (int i = 0; i < sides; ++i) {
    const int j = (i + 1) % sides;
    const int a0 = base + 2 * i, b0 = a0 + 1, a1 = base + 2 * j, b1 = a1 + 1;
    m.triangles.push_back({a0, a1, b1});
    m.triangles.push_back({a0, b1, b0});
    m.triangles.push_back({ca, a1, a0});
    m.triangles.push_back({cb, b0, b1});
  }
}

void add_sphere(TriMesh& m, const Eigen::Vector3d& c, double r, int rings = 24, int sides = 32) {
  const int base = static_cast<int>(m.vertices.size());
  for (int i = 0; i <= rings; ++i) {
    const double phi = kPi * i / rings;
    for (int j = 0; j < sides; ++j) {
      const double th = 2 * kPi * j / sides;
      m.vertices.push_back(c + r * Eigen::Vector3d(std::sin(phi) * std::cos(th),
                                                   std::sin(phi) * std::sin(th), std::cos(phi)));
    }
  }
  for (int i = 0; i < rings; ++i) {
    for (int j = 0; j < sides; ++j) {
      const int j1 = (j + 1) % sides;
      const int a = base + i * sides + j, b = base + i * sides + j1;
      const int c0 = base + (i + 1) * sides + j, d = base + (i + 1) * sides + j1;
      m.triangles.push_back({a, c0, d});
      m.triangles.push_back({a, d, b});
    }
  }
}

void add_box(TriMesh& m, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const int base = static_cast<int>(m.vertices.size());
  for (int i = 0; i < 8; ++i) {
    m.vertices.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(),
                            i & 4 ? hi.z() : lo.z());
  }
  const int f[12][3] = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                        {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  for (const auto& t : f) m.triangles.push_back({base + t[0], base + t[1], base + t[2]});
}

// A 1.7 m mannequin facing -Y: legs (feet pointing -Y), torso, neck, head, and arms
// hanging `arm_deg` from the vertical from shoulders `shoulder_x` out.
struct Mannequin {
  double leg_x = 80;        // leg axes at x = -+leg_x at the top, 50 mm further out at the floor
                            // (radius 65: apart when > 65)
  double arm_deg = 25;      // 0: arms down along the torso
  double shoulder_x = 190;  // arm axis at the shoulder (torso radius 150, arm radius 40)
  double arm_length = 700;
  bool right_arm_down = false;  // the right arm (-X) down along the torso
  bool skirt = false;           // one column (a long skirt) instead of two legs
};
constexpr double kMannequinCrotchMm = 750;  // the torso's bottom
constexpr double kMannequinShoulderMm = 1350;

TriMesh mannequin(const Mannequin& q) {
  TriMesh m;
  for (double sx : {-1.0, 1.0}) {
    if (!q.skirt) add_cylinder(m, {sx * (q.leg_x + 50), 0, 0}, {sx * q.leg_x, 0, 800}, 65);
    add_cylinder(m, {sx * (q.leg_x + 50), 20, 25}, {sx * (q.leg_x + 50), -170, 25}, 25);  // foot
    const bool down = sx < 0 && q.right_arm_down;
    const double a = (down ? 0.0 : q.arm_deg) * kPi / 180;
    const Eigen::Vector3d shoulder(sx * (down ? 185.0 : q.shoulder_x), 0, kMannequinShoulderMm);
    add_cylinder(m, shoulder,
                 shoulder + q.arm_length * Eigen::Vector3d(sx * std::sin(a), 0, -std::cos(a)), 40);
  }
  if (q.skirt) add_cylinder(m, {0, 0, 0}, {0, 0, 800}, 110, 170);
  add_cylinder(m, {0, 0, kMannequinCrotchMm}, {0, 0, 1420}, 110,
               150);                 // 110 front-back, 150 across
  add_sphere(m, {0, 0, 1400}, 190);  // shoulders
  add_cylinder(m, {0, 0, 1400}, {0, 0, 1520}, 55);
  add_sphere(m, {0, 0, 1600}, 100);
  return m;
}

PointCloud scan_mesh(const TriMesh& mesh, double step = 5, double rotate_deg = 0) {
  TriMesh m = mesh;
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(rotate_deg * kPi / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (auto& v : m.vertices) v = r * v;
  ScannerOptions o = clean_options({.step_mm = step});
  o.noise_mm = 1;
  return simulate_scan(m, o).cloud;
}

TEST(Segment, HandsBelowTheCrotchAreArmsNotLegs) {
  // Arms 25 degrees from the vertical, 700 mm long: the hands end ~45 mm below the
  // crotch, so slices there hold four clusters (two legs, two hands).
  const Mannequin q;
  const double tip = kMannequinShoulderMm - q.arm_length * std::cos(q.arm_deg * kPi / 180) -
                     40 * std::sin(q.arm_deg * kPi / 180);
  ASSERT_LT(tip, kMannequinCrotchMm - 40);
  const PointCloud cloud = scan_mesh(mannequin(q), 5, 35);
  const auto seg = segment_body(cloud);
  ASSERT_TRUE(seg.ok()) << seg.error().message;
  const Landmarks& lm = seg->landmarks;
  EXPECT_NEAR(lm.crotch.z(), kMannequinCrotchMm, kCrotchTolMm);
  EXPECT_NEAR(lm.left_hand.z(), tip, 5 + kTipSlackMm);
  EXPECT_NEAR(lm.right_hand.z(), tip, 5 + kTipSlackMm);
  // A cylinder meets the torso at its top: the armpit is at the shoulder joint.
  EXPECT_NEAR(lm.left_armpit.z(), kMannequinShoulderMm - 40, 60);
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(35 * kPi / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_TRUE(lm.facing_found);
  EXPECT_LT(angle_deg(r.transpose() * lm.forward, Eigen::Vector3d(0, -1, 0)), kForwardTolDeg);
  // Every point below the crotch and far out to the side is a hand, not a leg.
  std::size_t hands = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d b = r.transpose() * cloud.positions[i];
    if (b.z() >= kMannequinCrotchMm) continue;
    const Segment g = seg->label[i];
    if (std::abs(b.x()) > 250) {
      ++hands;
      EXPECT_EQ(g, b.x() > 0 ? Segment::kLeftArm : Segment::kRightArm);
    } else {
      EXPECT_EQ(g, b.x() > 0 ? Segment::kLeftLeg : Segment::kRightLeg);
    }
  }
  EXPECT_GT(hands, 50u);
}

// ---- Broken assumptions: each its own message ----------------------------------

std::string error_of(const PointCloud& cloud) {
  const auto seg = segment_body(cloud);
  EXPECT_FALSE(seg.ok());
  if (seg.ok()) return "";
  EXPECT_EQ(seg.error().code, ExitCode::kReconstruct);
  EXPECT_EQ(seg.error().message.rfind("segment: ", 0), 0u) << seg.error().message;
  return seg.error().message;
}

// Message `msg` contains `part`.
#define EXPECT_HAS(msg, part) EXPECT_NE(std::string(msg).find(part), std::string::npos) << (msg)

TEST(SegmentFails, EmptyCloud) { EXPECT_HAS(error_of(PointCloud{}), "the cloud is empty"); }

TEST(SegmentFails, TinyCloud) {
  PointCloud c;
  for (int i = 0; i < 100; ++i) c.positions.emplace_back(i, 0, 10 * i);
  EXPECT_HAS(error_of(c), "only 100 points: too few");
}

TEST(SegmentFails, NonFinitePoint) {
  PointCloud c = scan_mesh(mannequin({}), 10);
  c.positions[c.size() / 2].x() = std::nan("");
  EXPECT_HAS(error_of(c), "not finite");
}

TEST(SegmentFails, Sphere) {
  TriMesh m;
  add_sphere(m, {0, 0, 450}, 450, 48, 64);
  EXPECT_HAS(error_of(scan_mesh(m)), "not a standing human: the scan never branches");
}

TEST(SegmentFails, Box) {
  TriMesh m;
  add_box(m, {-200, -120, 0}, {200, 120, 1700});
  EXPECT_HAS(error_of(scan_mesh(m, 5, 30)), "not a standing human: the scan never branches");
}

TEST(SegmentFails, WiderThanTall) {
  TriMesh m;
  add_box(m, {-400, -300, 0}, {400, 300, 550});
  EXPECT_HAS(error_of(scan_mesh(m)), "taller than it is wide");
}

TEST(SegmentFails, BodyLyingDown) {
  REQUIRE_BODY(body, "neutral");
  TriMesh m = body->mesh;
  for (auto& v : m.vertices) v = Eigen::Vector3d(v.x(), v.z() - 0.5 * body->truth.top, -v.y());
  const Bounds b = bounds_of(m.vertices);
  for (auto& v : m.vertices) v.z() -= b.min.z();
  EXPECT_HAS(error_of(scan_mesh(m, 10)), "lying down?");
}

TEST(SegmentFails, OnlyTheLegs) {
  // The scan cut above the knees (40% of the height).
  REQUIRE_BODY(body, "neutral");
  const Scan scan = scan_body(*body, {.rotate_deg = 15, .step_mm = 10});
  PointCloud legs;
  for (const auto& q : scan.cloud.positions) {
    if (q.z() < 0.4 * body->truth.top) legs.positions.push_back(q);
  }
  EXPECT_HAS(error_of(legs), "2 separate parts that never join");
  EXPECT_HAS(error_of(legs), "only the legs scanned?");
}

// Issue 11: a scan without one arm or one leg (an amputee, a limb out of the field of
// view) was reported as an arm touching the torso or legs not apart.
TEST(SegmentFails, OneArmOrOneLegMissingFromTheScan) {
  REQUIRE_BODY(body, "neutral");
  const Scan scan = scan_body(*body, {.step_mm = 10});
  const auto seg = segment_body(scan.cloud);
  ASSERT_TRUE(seg.ok()) << seg.error().message;
  const auto without = [&](Segment gone) {
    PointCloud c;
    for (std::size_t i = 0; i < scan.cloud.size(); ++i) {
      if (seg->label[i] != gone) c.positions.push_back(scan.cloud.positions[i]);
    }
    return error_of(c);
  };
  const std::string arm = without(Segment::kLeftArm);
  EXPECT_HAS(arm, "armpits not found: only one arm leaves the torso");
  EXPECT_HAS(arm, "an arm missing from the scan");
  const std::string leg = without(Segment::kRightLeg);
  EXPECT_HAS(leg, "crotch not found");
  EXPECT_HAS(leg, "a leg missing from the scan");
}

TEST(SegmentFails, LegsTogether) {
  // A long skirt: one column from the floor to the hips.
  EXPECT_HAS(error_of(scan_mesh(mannequin({.skirt = true}), 10)),
             "crotch not found: the legs are not apart");
}

TEST(SegmentFails, KneesTogether) {
  // Legs apart at the feet, touching from ~0.3 m up: the "crotch" is far too low.
  EXPECT_HAS(error_of(scan_mesh(mannequin({.leg_x = 45}), 10)),
             "crotch not found: the legs join at z");
}

TEST(SegmentFails, ArmsDownAgainstTheTorso) {
  EXPECT_HAS(error_of(scan_mesh(mannequin({.arm_deg = 0, .shoulder_x = 185}), 10)),
             "armpits not found: no arm leaves the torso");
}

// Where the underside of the mannequin's left arm (held `arm_deg` from the vertical) enters
// the torso or the shoulders' sphere: its armpit.
Eigen::Vector3d mannequin_armpit(const Mannequin& q) {
  const double a = q.arm_deg * kPi / 180;
  const Eigen::Vector3d d(std::sin(a), 0, -std::cos(a)), below(-std::cos(a), 0, -std::sin(a));
  const Eigen::Vector3d shoulder(q.shoulder_x, 0, kMannequinShoulderMm);
  const auto inside = [](const Eigen::Vector3d& p) {
    const bool torso = p.z() >= kMannequinCrotchMm && p.z() <= 1420 &&
                       std::pow(p.x() / 150, 2) + std::pow(p.y() / 110, 2) <= 1;
    return torso || (p - Eigen::Vector3d(0, 0, 1400)).norm() <= 190;
  };
  for (double t = q.arm_length; t > -200; t -= 0.5) {
    const Eigen::Vector3d p = shoulder + t * d + 40 * below;
    if (inside(p)) return p;
  }
  return shoulder;
}

TEST(Segment, ArmsHeldOutSidewaysAreCutAcrossTheirOwnAxes) {
  // Issue 13, point 3: a T-pose was "no arm leaves the torso (an arm missing from the
  // scan, ...)", then "the arms are held out sideways (a T-pose?)", refused. Now each arm
  // is what lies beyond the torso's side and the plane through its armpit across its own
  // axis: horizontal, tilted 10 degrees down or up (no branch in the tree), or 75 degrees
  // out (a branch, but a horizontal cut would leave the top of the arm to the shoulders).
  constexpr double kRotateDeg = 20;
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(kRotateDeg * kPi / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (const double arm_deg : {90.0, 80.0, 100.0, 75.0}) {
    SCOPED_TRACE(arm_deg);
    const Mannequin q{.arm_deg = arm_deg};
    const PointCloud cloud = scan_mesh(mannequin(q), 5, kRotateDeg);
    const auto seg = segment_body(cloud);
    ASSERT_TRUE(seg.ok()) << seg.error().message;
    const Landmarks& lm = seg->landmarks;
    EXPECT_TRUE(lm.arms_held_out);
    const double a = arm_deg * kPi / 180;
    const Eigen::Vector3d armpit_truth = mannequin_armpit(q);
    for (const double sx : {1.0, -1.0}) {
      const Eigen::Vector3d& axis = sx > 0 ? lm.left_arm_axis : lm.right_arm_axis;
      const Eigen::Vector3d truth(sx * std::sin(a), 0, -std::cos(a));
      const Eigen::Vector3d armpit = r.transpose() * (sx > 0 ? lm.left_armpit : lm.right_armpit);
      std::cout << "[ held out ] " << arm_deg << " deg, " << (sx > 0 ? "left" : "right")
                << ": axis " << angle_deg(r.transpose() * axis, truth) << " deg off, armpit "
                << armpit.z() - armpit_truth.z() << " mm in z, "
                << sx * armpit.x() - armpit_truth.x() << " mm out\n";
      EXPECT_LT(angle_deg(r.transpose() * axis, truth), 5.0);
      // Two slices for an arm horizontal or raised (found 0 and 5 mm off); under an arm tilted
      // down the wedge between it and the torso closes slowly (by 5-6 mm across per mm of
      // height at 80 degrees) and is taken as closed within two gaps of the point spacing,
      // found 9-13 mm low (at 75 and 80 degrees). Across, the torso's side as the scanner sees
      // it (grazing): within 10 mm.
      EXPECT_NEAR(armpit.z(), armpit_truth.z(), arm_deg < 90 ? 20 : 10);
      EXPECT_NEAR(sx * armpit.x(), armpit_truth.x(), 15);
      const Eigen::Vector3d tip =
          Eigen::Vector3d(sx * q.shoulder_x, 0, kMannequinShoulderMm) + q.arm_length * truth;
      const Eigen::Vector3d hand = r.transpose() * (sx > 0 ? lm.left_hand : lm.right_hand);
      EXPECT_LT((hand - tip).norm(), 40 + kTipSlackMm);
    }
    EXPECT_TRUE(lm.facing_found);
    EXPECT_LT(angle_deg(r.transpose() * lm.forward, Eigen::Vector3d(0, -1, 0)), kForwardTolDeg);
    // Far out is arm, by side; the torso, neck and head are not.
    std::size_t far_out = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const Eigen::Vector3d b = r.transpose() * cloud.positions[i];
      const Segment g = seg->label[i];
      if (std::abs(b.x()) > 300) {
        ++far_out;
        EXPECT_EQ(g, b.x() > 0 ? Segment::kLeftArm : Segment::kRightArm) << b.transpose();
      } else if (std::abs(b.x()) < 120) {
        EXPECT_NE(g, Segment::kLeftArm) << b.transpose();
        EXPECT_NE(g, Segment::kRightArm) << b.transpose();
      }
    }
    EXPECT_GT(far_out, 500u);
  }
}

TEST(SegmentFails, ArmsRaisedAboveTheHead) {
  // Arms raised 70 degrees above the horizontal were "no arm leaves the torso (an arm
  // missing from the scan, or held against the body ...)": the wrong cause.
  const std::string msg = error_of(scan_mesh(mannequin({.arm_deg = 160}), 10));
  EXPECT_HAS(msg, "armpits not found: the arms are raised above the head");
}

TEST(SegmentFails, OneArmAgainstTheTorso) {
  const std::string msg = error_of(scan_mesh(mannequin({.right_arm_down = true}), 10));
  // An arm against the torso from the shoulder down is no branch at all: the scan cannot
  // tell it from an arm that is missing, and the message names both.
  EXPECT_HAS(msg, "armpits not found: only one arm leaves the torso");
  EXPECT_HAS(msg, "held against the body");
}

TEST(SegmentFails, ArmsDownAndLegsTogether) {
  EXPECT_HAS(error_of(scan_mesh(mannequin({.arm_deg = 0, .shoulder_x = 185, .skirt = true}), 10)),
             "never branches");
}

TEST(Segment, MannequinAsABody) {
  // The mannequin itself is a body: crotch at the torso's bottom, arms apart.
  const PointCloud cloud = scan_mesh(mannequin({}), 10, -60);
  const auto seg = segment_body(cloud);
  ASSERT_TRUE(seg.ok()) << seg.error().message;
  EXPECT_NEAR(seg->landmarks.crotch.z(), kMannequinCrotchMm, kCrotchTolMm);
  EXPECT_TRUE(seg->landmarks.facing_found);
}

}  // namespace
}  // namespace bodyskin
