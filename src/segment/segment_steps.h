// The steps of segment_body, one function each, over plain structs: segment.cpp runs them
// in order (its head describes the method); each step's .cpp has its details. Private to
// src/segment and its tests: not installed, not included by other modules.
//
//   step                 file            functions                     result
//   1. slices            slices.cpp      make_slices                   Slicing
//   2./3. clusters       clusters.cpp    initial_gap, build_clusters   Tree: cells, clusters, links
//   4. merge tree        merge_tree.cpp  sweep, bridge, build_tree     Tree::branches
//      limbs             limbs.cpp       find_limbs, resolve_parts     Limbs or a failure; Parts
//   5. refinement        refine.cpp      refine_split, refine_cuts     Split, Cuts
//      arms held out     held_out.cpp    find_held_out_arms            HeldOutArms
//   6. facing, landmarks landmarks.cpp   find_facing, lowest_end, ...  Facing, End
//   7. labels            labels.cpp      label_points                  Labels
//
// "An index into pts" below is a position in Tree::pts (points sorted by slice, then grid
// cell); Tree::pt_index maps it back to the input point.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/disjoint_set.h"
#include "core/segments.h"
#include "segment/segment.h"

namespace bodyskin::segment_steps {

// ---- Shared by several steps ---------------------------------------------------------

inline constexpr double kInf = std::numeric_limits<double>::infinity();
// A slice links to the previous non-empty slice when that is at most this many slices
// below: across up to kMaxSliceGap - 1 empty slices (a slice lost to cleaning). A loose
// fragment looks this many slices up and down for a labelled neighbour.
inline constexpr int kMaxSliceGap = 3;
// Closest-pair searches look at no more than this many points per side.
inline constexpr std::size_t kMaxPairPoints = 2000;

// For messages: "123 mm", "45%" (of a share).
std::string mm(double v);
std::string percent(double v);

using UnionFind = DisjointSet;

// v / |v|; (1, 0) for the zero vector.
inline Eigen::Vector2d unit2(const Eigen::Vector2d& v) {
  const double n = v.norm();
  return n > 0 ? Eigen::Vector2d(v / n) : Eigen::Vector2d(1, 0);
}

// The body's robust height (z) and its largest robust horizontal extent (mm).
struct Extent {
  double height = 0, span = 0;
};

// ---- 1. Slices (slices.cpp) ------------------------------------------------------------

struct Slicing {
  std::vector<int> index;   // per point: its slice, 0 = the one with the lowest point
  int count = 0;            // number of slices (the highest index + 1)
  double z0 = 0, step = 0;  // slice k is centred at z0 + k * step (mm)
  bool levels = false;      // the scan's own levels (else binned)
  double z(int k) const { return z0 + k * step; }
  // Share of the body's height (counted in slices) below slice k.
  double fraction(int k) const { return static_cast<double>(k) / count; }
};

// Slices of `slice_mm` when it is > 0; else the scan's own levels when its z values take
// discrete levels (their median spacing, slice k centred on the k-th level above the
// lowest point), else slices of kDefaultSliceMm from the lowest point up.
// Precondition: `p` not empty, finite.
Slicing make_slices(const std::vector<Eigen::Vector3d>& p, double slice_mm);

// ---- 2./3. Clusters and links (clusters.cpp) -------------------------------------------

using Key = std::int64_t;  // a grid cell's (ix, iy), ordered by ix, then iy

// A grid cell of side g / sqrt(2) in one slice, so that its points are all closer
// than g to each other and belong to one cluster; its points are [first, end) of
// Tree::pts. A pair closer than g lies in cells at most 2 apart.
struct Cell {
  Key key;
  std::int32_t ix, iy;
  int first, end;
  int cluster;
  bool sparse = false;  // fewer points than kMinLinkShare of its slice's mean: links none
};

struct Cluster {
  int slice = 0;
  int count = 0;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  double radius = 0;  // mean distance of its points from the centroid
  int branch = -1;    // the branch it belongs to when its slice is swept
};

struct Branch {
  int birth = 0;    // slice
  int death = -1;   // slice of the cluster where it joined an elder; -1: alive
  int parent = -1;  // the elder it died into
  int top = 0;      // highest slice of its own clusters
  std::int64_t points = 0;
};

struct Tree {
  double gap = 0;                 // the scan's in-slice linkage gap (mm)
  std::vector<double> slice_gap;  // each slice's, where spacing varies (spacing_scales); or none
  double gap_at(int k) const {
    return slice_gap.empty() ? gap : slice_gap[static_cast<std::size_t>(k)];
  }
  // Points sorted by slice, then cell key: position (2D; float halves the memory the
  // sweep touches, and 1e-4 mm is plenty to cluster with), input index, cluster.
  std::vector<Eigen::Vector2f> pts;
  std::vector<int> pt_index, pt_cluster;
  std::vector<int> slice_first_point;  // CSR into pts, by slice
  std::vector<Cell> cells;             // by slice, then key
  std::vector<int> slice_first_cell;
  std::vector<Cluster> clusters;  // by slice
  std::vector<int> slice_first_cluster;
  std::vector<int> cluster_first_point;  // CSR into pts (points of a cluster, via cluster_points)
  std::vector<int> cluster_points;
  std::vector<std::pair<int, int>> links;  // (cluster, cluster below), sorted
  std::vector<Branch> branches;

  int slices() const { return static_cast<int>(slice_first_cluster.size()) - 1; }
  Eigen::Vector2d pt(int i) const { return pts[static_cast<std::size_t>(i)].cast<double>(); }
  // Positions (2D, indices into pts) of cluster c's points.
  auto points(int c) const {
    return std::pair(cluster_points.begin() + cluster_first_point[c],
                     cluster_points.begin() + cluster_first_point[c + 1]);
  }
};

// 90th percentile of in-slice nearest-neighbour distances (mm) on a sample of slices.
double spacing_p90(const std::vector<Eigen::Vector3d>& p, const Slicing& s);
// Per slice, the factor from initial_gap to the gap its neighbourhood's point spacing
// calls for, where that spacing is much wider or narrower than the scan's (density 10x
// higher on the feet than above, say: the thighs' outlines would break up at the feet's
// gap); 1 elsewhere.
// `scan`: the scan's spacing (spacing_p90).
std::vector<double> spacing_scales(const std::vector<Eigen::Vector3d>& p, const Slicing& s,
                                   double scan, double height);
// The in-slice gap to start from (mm): a few point spacings, at most a share of the height;
// for points `spacing` (p90) apart, or for the scan's (spacing_p90).
double initial_gap(double spacing, double height);
double initial_gap(const std::vector<Eigen::Vector3d>& p, const Slicing& s, double height);
// The next, wider gap to try when the scan falls apart at `gap`; none once at the widest.
std::optional<double> wider_gap(double gap);

// Steps 2 and 3 with gap `gap` (mm): the points by slice and cell, the clusters of each
// slice (exact single linkage) and the links between clusters of neighbouring slices.
// No branches yet (sweep).
// `scales` (spacing_scales, or none: the gap everywhere) widen or narrow it by slice,
// within kMinGapMm-kMaxGapMm.
Tree build_clusters(const std::vector<Eigen::Vector3d>& p, const Slicing& s, double gap,
                    const std::vector<double>& scales = {});

// ---- 4. The merge tree (merge_tree.cpp) ------------------------------------------------

// The merge tree of t.clusters along t.links, from the floor up: t.branches and each
// cluster's branch. Needs clusters (slice, count), slice_first_cluster and links only.
void sweep(Tree& t);
// The alive branch with the most points; -1 when there is none.
int find_main(const Tree& t);
// Links each top cluster of a branch that never joins `main_branch` to the nearest cluster
// a little above it (kBridgeMm, closer than kBridgeGaps * gap). Returns whether it added
// one; sweep again then. `step`: slice thickness, mm.
bool bridge(Tree& t, int main_branch, double step);
// Steps 2-4 at `gap`: build_clusters, sweep, and up to kBridgeRounds of bridge and sweep.
Tree build_tree(const std::vector<Eigen::Vector3d>& p, const Slicing& s, double gap,
                const std::vector<double>& scales = {});

// Closest pair (squared 2D distance) between two sets of indices into pts.
struct Pair {
  double d2 = kInf;
  int a = -1, b = -1;
};
// Each side is thinned to at most about `max_points` (every n-th point) first.
template <class ItA, class ItB>
Pair closest_pair(const Tree& t, ItA a0, ItA a1, ItB b0, ItB b1,
                  std::size_t max_points = kMaxPairPoints) {
  Pair best;
  const auto na = static_cast<std::size_t>(a1 - a0), nb = static_cast<std::size_t>(b1 - b0);
  const auto sa = static_cast<std::ptrdiff_t>(std::max<std::size_t>(1, na / max_points));
  const auto sb = static_cast<std::ptrdiff_t>(std::max<std::size_t>(1, nb / max_points));
  for (auto i = a0; i < a1; i += std::min(sa, a1 - i)) {
    for (auto j = b0; j < b1; j += std::min(sb, b1 - j)) {
      const double d2 = (t.pt(*i) - t.pt(*j)).squaredNorm();
      if (d2 < best.d2) best = {d2, *i, *j};
    }
  }
  return best;
}

// The centroid (2D) of a set of indices into pts; zero for none.
Eigen::Vector2d centroid2(const Tree& t, const std::vector<int>& v);

// Points of a slice with their index into pts, sorted by x for nearest-point lookups.
struct Labelled {
  Eigen::Vector2d q;
  int i;
};
void sort_by_x(std::vector<Labelled>& v);
// The squared distance from q to the nearest of `set` (sorted by x), and which; infinity
// and -1 for none.
std::pair<double, int> nearest2(const std::vector<Labelled>& set, const Eigen::Vector2d& q);

// ---- The limbs in the tree (limbs.cpp) -------------------------------------------------

// Branches of the tree: the elder one goes on from its leg as the torso and the head.
struct Limbs {
  int main = -1;
  int leg = -1;                        // the other leg: dies into main at the crotch
  std::array<int, 2> arms = {-1, -1};  // die into main at the armpits; the longer-lived first
  // Or no arm branches: the arms are held out sideways (a T-pose), part of the torso's
  // slices at the shoulders (held_out.cpp finds them).
  bool arms_held_out = false;
};

// Why the tree is not a standing human's, and whether a wider gap may mend it (a body
// whose slices fell apart).
struct LimbFailure {
  std::string message;  // without the "segment: " prefix
  bool retry = false;
};

// `limbs` is valid when `failure` is empty.
struct LimbSearch {
  Limbs limbs;
  std::optional<LimbFailure> failure;
};

// Finds the legs and arms among t.branches (after sweep). `points`: the body's point count.
LimbSearch find_limbs(const Tree& t, const Slicing& s, std::size_t points, const Extent& extent);
// The branches long enough to be a limb, a torso or a part (SegmentFigures::long_branches).
std::size_t count_long_branches(const Tree& t, const Slicing& s);

// Steps 5-7 see the tree through its limbs: each branch resolved to the limb it folds into.
struct Parts {
  const std::vector<Eigen::Vector3d>& p;  // the body's points, mm
  const Slicing& slicing;
  const Tree& tree;
  Limbs limbs;
  std::vector<int> of_branch;  // per branch: limbs.main, .leg, .arms[i], or -1 (a loose fragment)

  int of_cluster(int c) const { return of_branch[tree.clusters[c].branch]; }
  // Indices into pts of slice k's points whose cluster resolves to `part`.
  std::vector<int> slice_points(int k, int part) const;
  // The input point (3D) of an index into pts.
  const Eigen::Vector3d& point(int i) const { return p[tree.pt_index[i]]; }
};

// Precondition: every one of `limbs` is a branch of `t` (find_limbs succeeded).
Parts resolve_parts(const std::vector<Eigen::Vector3d>& p, const Slicing& s, const Tree& t,
                    const Limbs& limbs);

// ---- 5. Refinement (refine.cpp) --------------------------------------------------------

struct Split {
  int slice = 0;          // highest slice where the two limbs are apart
  Eigen::Vector3d point;  // midpoint of their closest pair there
  Eigen::Vector2d axis;   // unit, from the elder's side to the younger's
  std::vector<Eigen::Vector2d>
      line_point;  // per climbed slice slice0+1..slice: a point of the line
  // Or, where the climb followed each limb's points (refine.cpp, follow_labels): per climbed
  // slice, the young limb's points (indices into pts).
  std::vector<std::vector<int>> young_points;
  int slice0 = 0;                // where the tree had them merge, minus one
  double along = 0, across = 0;  // half-sizes of the box around the gap that is looked at
};

// Where the branch `young` (the leg or, with `arm`, an arm) really leaves the main branch:
// where the scan resolves the limbs for the body's `height` (> 0), by following each
// limb's points up to where they are one outline; else (or with `height` 0) by the line
// between them, climbing at most `max_mm` above where the tree merged them, by tests
// relative to a gap narrower than the tree's only below `narrow_below_z`.
Split refine_split(const Parts& parts, int young, double max_mm, double narrow_below_z,
                   double height, bool arm = false);

// ---- 6. Facing and 7. landmarks (landmarks.cpp) ----------------------------------------

// A limb's end: its lowest slice and the centroid of its points there, z the lowest (the
// top of the head: the highest slice, z the highest).
struct End {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  int slice = 0;
};

struct Facing {
  Eigen::Vector2d forward = {0, -1};  // unit, horizontal: the way the subject faces
  bool found = false;                 // false: forward is the -Y convention (segment.cpp)
  bool arm0_left = false;             // limbs.arms[0] is the subject's left arm
  bool main_left = false;             // the main branch's leg is the left leg
  End main_foot, leg_foot;            // of the main branch's leg and of limbs.leg
};

// The lowest end of `part`.
End lowest_end(const Parts& parts, int part);
// Lateral axis from the arms, its sign from the feet (kReferenceHeightMm scaled to `height`).
Facing find_facing(const Parts& parts, double height);
// The highest slice of the main branch, the centroid of its points there, z the highest.
End head_top(const Parts& parts);
// C7: the base of the neck between torso_top and head_top_slice, its rearmost point near
// the middle.
End find_c7(const Parts& parts, const Eigen::Vector2d& forward, int torso_top, int head_top_slice);

// ---- 5b. Arms held out sideways (held_out.cpp) -----------------------------------------

// An arm held out: above the armpit's slice, the points beyond the torso's side (`side_mm`
// from `centre` along `lateral`) and beyond the plane through the armpit across `axis`;
// in the slices from first_slice up to the armpit's, those apart beyond the torso's reach,
// or when the tree found the arm (arms_steep), its branch's.
struct HeldOutArm {
  int branch = -1;  // the tree's arm branch, or -1
  Split armpit;     // slice: the highest below the arm; point: the armpit; no climbed slices
  Eigen::Vector3d axis = {0, 0, -1};  // unit, from the armpit toward the hand
  Eigen::Vector2d centre = Eigen::Vector2d::Zero(), lateral = {1, 0};
  double side_mm = 0;
  double apart_mm = 0;  // below the armpit, arm lies this much beyond the torso
  int first_slice = 0;
  std::vector<double> torso_reach;  // per slice first_slice..armpit.slice, mm along lateral
  End hand;
};
struct HeldOutArms {
  HeldOutArm left, right;
  std::string failure;  // without the "segment: " prefix; empty when both were found
};

// The lateral axis of a body whose arms are held out: the upper body's main direction.
Eigen::Vector2d held_out_lateral(const Parts& parts);
// p: a body point in slice k.
bool held_out_arm_point(const HeldOutArm& arm, const Eigen::Vector3d& p, int k);
// Whether both arms the tree found (limbs.arms) lie so far from the vertical that they are
// better cut and gridded as held out.
bool arms_steep(const Tree& t, const std::vector<Eigen::Vector3d>& p, const Limbs& limbs);

// ---- 7. Labels (labels.cpp) ------------------------------------------------------------

// Where the limbs leave the main branch, by the subject's sides.
struct Cuts {
  Split crotch, left_armpit, right_armpit;
  int left_arm = -1, right_arm = -1;                                     // branches
  Segment main_leg = Segment::kLeftLeg, other_leg = Segment::kRightLeg;  // of main, of limbs.leg
  int torso_top = 0;  // min(left_armpit.slice, right_armpit.slice)
  // Arms held out sideways (no arm branches): left_armpit, right_armpit are theirs.
  bool arms_held_out = false;
  HeldOutArm left_held, right_held;
};

// The three splits (refine_split), the arms and legs by side (refine.cpp).
Cuts refine_cuts(const Parts& parts, const Facing& facing, double height);
// Precondition: parts.limbs.arms_held_out; `facing` from find_facing; `cuts` from
// refine_cuts (the crotch, and the arms' branches by side when the tree found them).
HeldOutArms find_held_out_arms(const Parts& parts, const Facing& facing, const Cuts& cuts);

struct Labels {
  std::vector<Segment> label;                        // per input point
  std::array<SliceRange, kSegmentCount> range = {};  // by index_of(Segment)
};

// The cuts of segment.h: by cluster, loose fragments by their nearest labelled neighbour,
// and the climbed slices of each split point by point; arms held out by held_out_arm_point.
Labels label_points(const Parts& parts, const Cuts& cuts);

}  // namespace bodyskin::segment_steps
