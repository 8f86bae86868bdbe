// Landmarks and segments (paper section 3.3).
//
// The paper finds its landmarks on the slices of a body-line scan (its reference [2])
// and labels the points by them. We do the same with a merge tree of the slices (a
// Reeb graph of the height), which needs no assumption about where the body stands or
// which way it faces. segment_body runs these steps in order, each a function of
// segment_steps.h in its own file, which has its details:
//
//  1. Slices (slices.cpp). A body-line scanner measures in horizontal slices, so the z
//     values of a scan take a few discrete levels; their spacing is the slice thickness.
//     A scan whose z values are not discrete is binned into slices of kDefaultSliceMm
//     (SegmentOptions::slice_mm overrides both).
//  2. Clusters (clusters.cpp). In each slice the points are grouped by exact single
//     linkage in 2D with a gap g scaled to the scan's point spacing (kGapPerSpacing times
//     the 90th percentile of in-slice nearest-neighbour distances, at most kGapPerHeight
//     of the body height): a leg, an arm or the torso is one cluster, two limbs further
//     apart than g are two. A torso side hidden by an arm leaves holes in the contour;
//     the cluster may then come apart in that slice, which step 4 mends.
//  3. Links (clusters.cpp). A cluster is linked to the clusters of the slice below that
//     have a point closer than g to one of its points; a small cap with nothing close
//     below (the top of the head, whose slices shrink fast) is linked to the cluster
//     below whose disc holds its centroid.
//  4. Merge tree (merge_tree.cpp, limbs.cpp). Sweeping from the floor up, a cluster
//     linked to nothing below is the birth of a branch (a foot, a fingertip, a fragment);
//     a cluster linked to two branches merges them, and the younger one (born higher)
//     dies into the elder (the elder rule of persistent homology). A branch is
//     significant when it lived at least kMinBranchFraction of the body height; the
//     others (fingers, occlusion fragments, the chin) fold into the branch they died
//     into. A standing human gives exactly this tree: the two legs are born at the floor
//     and the younger dies into the elder at the crotch; the elder goes on as the torso,
//     and each arm, born at its hand tip, dies into it at its armpit; the head is the top
//     of the elder. Hands hanging below the crotch are their own branches, not legs: the
//     tree follows branches, it does not count clusters. A piece that never joins the
//     body (a forearm whose slices lost their links to the elbow) is bridged to the
//     nearest cluster at most kBridgeMm above its top, closer than kBridgeGaps * g, and
//     the sweep is run again.
//  5. Refinement of the crotch and the armpits (refine.cpp). Two limbs merge in the tree
//     as soon as they come closer than g, some way below where their surfaces meet (the
//     thighs close at ~0.5 mm per mm of height). From the slice where the tree merged
//     them we go up while the merged cluster still shows nothing on the line that
//     separated the two (the perpendicular bisector of their closest pair, followed from
//     slice to slice): once the surfaces have met, the skin that bridges them (the
//     perineum, the armpit's web) is seen from the front and back heads right on that
//     line. A point within kMidlineFraction * g of the line ends the climb; the last
//     slice without one is the crotch (armpit), and the points of the climbed slices are
//     split between the two limbs by the line.
//  6. Facing (landmarks.cpp). The arms give the lateral axis (their centroids), the feet
//     its sign: in the lowest kFootMm of each leg the foot reaches forward of the shin
//     kShinLowMm..kShinHighMm up (the heel is short, the toes long). When the feet do
//     not tell (their offset is under kMinFootOffsetMm), `facing_found` is false and
//     forward is the one of the two that points to -Y, the direction a MakeHuman body
//     faces after a Y-up to Z-up conversion (core/axes.h).
//  7. Labels (labels.cpp) and landmarks (landmarks.cpp): see segment.h for the cuts.
#include "segment/segment.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/axes.h"
#include "segment/segment_steps.h"

namespace bodyskin {

namespace segment_steps {

std::string mm(double v) { return std::to_string(std::lround(v)) + " mm"; }
std::string percent(double v) { return std::to_string(std::lround(100.0 * v)) + "%"; }

}  // namespace segment_steps

namespace {

using segment_steps::mm;

// Fewer points than this cannot show a body's topology (a 1 m body scanned at 10 mm
// slices by the paper's 256-ray scanner still gives ~4000).
constexpr std::size_t kMinPoints = 500;
// A standing human (core/axes.h: 0.5 .. 2.5 m) is taller than it is wide: in the
// A-pose the span is ~0.6-0.9 of the height (MakeHuman: 0.63).
constexpr double kMinHeightOverSpan = 0.8;
// The span is the largest robust extent over this many horizontal directions, on a
// sample of at most kSpanSample points.
constexpr int kSpanDirections = 8;
constexpr std::size_t kSpanSample = 50000;
// Binned data that fails in 5 mm slices is tried again in these (segment_body): a depth
// camera's captures of 2-6 views reconstruct in 8, 10, 12 or 15 mm slices alike (area
// within 0.8 % of the mesh's, volume 1.7 %); in 5 mm slices every one failed.
constexpr double kThickerSlicesMm[] = {10.0, 15.0};

Error fail(const std::string& what) { return reconstruct_error("segment: " + what); }

// Enough points, all finite.
Status check_points(const std::vector<Eigen::Vector3d>& p) {
  if (p.empty()) return fail("the cloud is empty: no body points to find landmarks on");
  if (p.size() < kMinPoints) {
    return fail("only " + std::to_string(p.size()) +
                " points: too few to find a body's landmarks (need " + std::to_string(kMinPoints) +
                ")");
  }
  for (const auto& q : p) {
    if (!q.allFinite()) return fail("a point is not finite (NaN or infinite coordinate)");
  }
  return ok_status();
}

// Height and span (robust extents, the span on a sample).
segment_steps::Extent measure_extent(const std::vector<Eigen::Vector3d>& p) {
  segment_steps::Extent e;
  e.height = robust_extent(p, 2);
  const std::size_t stride = std::max<std::size_t>(1, p.size() / kSpanSample);
  std::vector<Eigen::Vector3d> proj;
  for (int a = 0; a < kSpanDirections; ++a) {
    const double th = a * std::numbers::pi / kSpanDirections;
    const double c = std::cos(th), s = std::sin(th);
    proj.clear();
    for (std::size_t i = 0; i < p.size(); i += stride)
      proj.emplace_back(c * p[i].x() + s * p[i].y(), 0, 0);
    e.span = std::max(e.span, robust_extent(proj, 0));
  }
  return e;
}

// Is this a standing human at all?
Status check_standing(const segment_steps::Extent& e) {
  const double height = e.height, span = e.span;
  if (height < kMinBodyHeightMm) {
    std::string msg = "not a standing human: the cloud is only " + mm(height) +
                      " tall (a standing body is " + mm(kMinBodyHeightMm) + " to " +
                      mm(kMaxBodyHeightMm) + ")";
    if (span > 2 * height) msg += " but " + mm(span) + " long: a body lying down?";
    return fail(msg);
  }
  if (height > kMaxBodyHeightMm) {
    return fail("not a standing human: the cloud is " + mm(height) + " tall (a standing body is " +
                mm(kMinBodyHeightMm) + " to " + mm(kMaxBodyHeightMm) + ")");
  }
  if (height < kMinHeightOverSpan * span) {
    return fail("not a standing human: the cloud is " + mm(span) + " wide but only " + mm(height) +
                " tall (a standing body in the A-pose is taller than it is wide)");
  }
  return ok_status();
}

// The landmarks and their slices, from the splits, the facing and the main branch.
void put_landmarks(const segment_steps::Parts& parts, const segment_steps::Facing& facing,
                   const segment_steps::Cuts& cuts, Landmarks& lm, LandmarkSlices& ls) {
  using namespace segment_steps;
  lm.facing_found = facing.found;
  lm.forward = Eigen::Vector3d(facing.forward.x(), facing.forward.y(), 0.0);
  lm.left = Eigen::Vector3d(-facing.forward.y(), facing.forward.x(), 0.0);  // up x forward
  ls.crotch = cuts.crotch.slice;
  lm.crotch = cuts.crotch.point;
  ls.left_armpit = cuts.left_armpit.slice;
  lm.left_armpit = cuts.left_armpit.point;
  ls.right_armpit = cuts.right_armpit.slice;
  lm.right_armpit = cuts.right_armpit.point;
  const End left_hand = cuts.arms_held_out ? cuts.left_held.hand : lowest_end(parts, cuts.left_arm);
  const End right_hand =
      cuts.arms_held_out ? cuts.right_held.hand : lowest_end(parts, cuts.right_arm);
  lm.arms_held_out = cuts.arms_held_out;
  if (cuts.arms_held_out) {
    lm.left_arm_axis = cuts.left_held.axis;
    lm.right_arm_axis = cuts.right_held.axis;
  }
  lm.left_hand = left_hand.point;
  ls.left_hand = left_hand.slice;
  lm.right_hand = right_hand.point;
  ls.right_hand = right_hand.slice;
  const End& left_foot = facing.main_left ? facing.main_foot : facing.leg_foot;
  const End& right_foot = facing.main_left ? facing.leg_foot : facing.main_foot;
  lm.left_foot = left_foot.point;
  ls.left_foot = left_foot.slice;
  lm.right_foot = right_foot.point;
  ls.right_foot = right_foot.slice;
  const End top = head_top(parts);
  lm.head_top = top.point;
  ls.head_top = top.slice;
  const End c7 = find_c7(parts, facing.forward, cuts.torso_top, top.slice);
  lm.c7 = c7.point;
  ls.c7 = c7.slice;
}

// Steps 2.-4. on `slicing`: clusters, links and the merge tree, then the limbs in the
// tree; while big parts stay apart, with a wider gap (the points of this scan are further
// apart than their nearest-neighbour spacing tells: a flat face seen by one head at a
// time). The failure, or nothing with `tree` and `limbs` set. `fig` gets the slicing's and
// the last clustering's figures.
std::optional<segment_steps::LimbFailure> grow_tree(const std::vector<Eigen::Vector3d>& p,
                                                    const segment_steps::Slicing& slicing,
                                                    const segment_steps::Extent& extent,
                                                    const SegmentOptions& options,
                                                    SegmentFigures& fig, segment_steps::Tree& tree,
                                                    segment_steps::Limbs& limbs) {
  using namespace segment_steps;
  fig.slices = slicing.count;
  fig.slice_mm = slicing.step;
  fig.clusterings = 0;
  // A gap given is used everywhere; else the scan's spacing sets it, and each slice's its.
  double gap = options.gap_mm;
  std::vector<double> scales;
  if (gap <= 0) {
    const double spacing = spacing_p90(p, slicing);
    gap = initial_gap(spacing, extent.height);
    scales = spacing_scales(p, slicing, spacing, extent.height);
  }
  for (;;) {
    tree = build_tree(p, slicing, gap, scales);
    const LimbSearch found = find_limbs(tree, slicing, p.size(), extent);
    fig.gap_mm = tree.gap;
    ++fig.clusterings;
    fig.clusters = tree.clusters.size();
    fig.branches = tree.branches.size();
    fig.long_branches = count_long_branches(tree, slicing);
    if (!found.failure) {
      limbs = found.limbs;
      return std::nullopt;
    }
    const std::optional<double> wider = wider_gap(gap);
    if (!found.failure->retry || options.gap_mm > 0 || !wider) return found.failure;
    gap = *wider;
  }
}

}  // namespace

Result<Segmentation> segment_body(const PointCloud& body, const SegmentOptions& options,
                                  SegmentFigures* figures) {
  using namespace segment_steps;
  SegmentFigures unused;
  SegmentFigures& fig = figures ? *figures : unused;  // filled as far as it gets
  fig = {};
  const auto& p = body.positions;
  BODYSKIN_RETURN_IF_ERROR(check_points(p));
  const Extent extent = measure_extent(p);
  fig.height_mm = extent.height;
  fig.span_mm = extent.span;
  BODYSKIN_RETURN_IF_ERROR(check_standing(extent));

  // 1. Slices; 2.-4. clusters, links and the merge tree, then the limbs in the tree.
  Slicing slicing = make_slices(p, options.slice_mm);
  Tree tree;
  Limbs limbs;
  std::optional<LimbFailure> failed = grow_tree(p, slicing, extent, options, fig, tree, limbs);
  // Data without levels of its own (a depth camera's, a mesh's samples) is binned in 5 mm
  // slices; where its rows lie farther apart than that (a depth camera's pixel rows, 7-9 mm
  // apart on a body 2.3 m away), a slice holds a row of some views and none of others, the
  // outlines break up, and the tree falls apart into parts that never join: thicker slices
  // then (only for that failure: one that found the body whole, say an arm against the
  // torso, stands).
  if (failed && failed->retry && !slicing.levels && options.slice_mm <= 0) {
    const SegmentFigures first = fig;
    for (const double thicker : kThickerSlicesMm) {
      Slicing retry = make_slices(p, thicker);
      if (!grow_tree(p, retry, extent, options, fig, tree, limbs)) {
        slicing = std::move(retry);
        failed.reset();
        break;
      }
    }
    if (failed) fig = first;  // the figures of the failure reported
  }
  if (failed) return fail(failed->message);
  if (arms_steep(tree, p, limbs)) limbs.arms_held_out = true;  // cut across their own axes

  // 5.-7. On the tree seen through its limbs: facing (which arm and leg is left), the
  // refined crotch and armpits, labels and landmarks.
  const Parts parts = resolve_parts(p, slicing, tree, limbs);
  const Facing facing = find_facing(parts, extent.height);
  Cuts cuts = refine_cuts(parts, facing, extent.height);
  if (parts.limbs.arms_held_out) {
    HeldOutArms held = find_held_out_arms(parts, facing, cuts);
    if (!held.failure.empty()) return fail(held.failure);
    cuts.arms_held_out = true;
    cuts.left_armpit = held.left.armpit;
    cuts.right_armpit = held.right.armpit;
    cuts.torso_top = std::min(cuts.left_armpit.slice, cuts.right_armpit.slice);
    cuts.left_held = std::move(held.left);
    cuts.right_held = std::move(held.right);
  }
  Labels labels = label_points(parts, cuts);

  Segmentation out;
  out.label = std::move(labels.label);
  out.range = labels.range;
  put_landmarks(parts, facing, cuts, out.landmarks, out.landmark_slices);
  out.torso_top_slice = cuts.torso_top;
  out.slice_mm = slicing.step;
  out.slices = slicing.count;
  out.slice_z0 = slicing.z0;
  out.gap_mm = tree.gap;
  out.slice = std::move(slicing.index);  // the last use of `parts`' slicing is above
  return out;
}

}  // namespace bodyskin
