// Landmarks and segments (paper section 3.3).
//
// The paper finds its landmarks on the slices of a body-line scan (its reference [2])
// and labels the points by them. We do the same with a merge tree of the slices (a
// Reeb graph of the height), which needs no assumption about where the body stands or
// which way it faces:
//
//  1. Slices. A body-line scanner measures in horizontal slices, so the z values of a
//     scan take a few discrete levels; their spacing is the slice thickness. A scan
//     whose z values are not discrete is binned into slices of kDefaultSliceMm
//     (SegmentOptions::slice_mm overrides both).
//  2. Clusters. In each slice the points are grouped by exact single linkage in 2D
//     with a gap g scaled to the scan's point spacing (kGapPerSpacing times the 90th
//     percentile of in-slice nearest-neighbour distances, at most kGapPerHeight of the
//     body height): a leg, an arm or the torso is one cluster, two limbs further apart
//     than g are two. A torso side hidden by an arm leaves holes in the contour; the
//     cluster may then come apart in that slice, which step 4 mends.
//  3. Links. A cluster is linked to the clusters of the slice below that have a point
//     closer than g to one of its points; a small cap with nothing close below (the top
//     of the head, whose slices shrink fast) is linked to the cluster below whose disc
//     holds its centroid.
//  4. Merge tree. Sweeping from the floor up, a cluster linked to nothing below is the
//     birth of a branch (a foot, a fingertip, a fragment); a cluster linked to two
//     branches merges them, and the younger one (born higher) dies into the elder (the
//     elder rule of persistent homology). A branch is significant when it lived at
//     least kMinBranchFraction of the body height; the others (fingers, occlusion
//     fragments, the chin) fold into the branch they died into. A standing human gives
//     exactly this tree: the two legs are born at the floor and the younger dies into
//     the elder at the crotch; the elder goes on as the torso, and each arm, born at
//     its hand tip, dies into it at its armpit; the head is the top of the elder.
//     Hands hanging below the crotch are their own branches, not legs: the tree follows
//     branches, it does not count clusters. A piece that never joins the body (a
//     forearm whose slices lost their links to the elbow) is bridged to the nearest
//     cluster at most kBridgeMm above its top, closer than kBridgeGaps * g, and the
//     sweep is run again.
//  5. Refinement of the crotch and the armpits. Two limbs merge in the tree as soon as
//     they come closer than g, some way below where their surfaces meet (the thighs
//     close at ~0.5 mm per mm of height). From the slice where the tree merged them we
//     go up while the merged cluster still shows nothing on the line that separated
//     the two (the perpendicular bisector of their closest pair, followed from slice
//     to slice): once the surfaces have met, the skin that bridges them (the perineum,
//     the armpit's web) is seen from the front and back heads right on that line. A
//     point within kMidlineFraction * g of the line ends the climb; the last slice
//     without one is the crotch (armpit), and the points of the climbed slices are
//     split between the two limbs by the line.
//  6. Facing. The arms give the lateral axis (their centroids), the feet its sign: in
//     the lowest kFootMm of each leg the foot reaches forward of the shin
//     kShinLowMm..kShinHighMm up (the heel is short, the toes long). When the feet do
//     not tell (their offset is under kMinFootOffsetMm), `facing_found` is false and
//     forward is the one of the two that points to -Y, the direction a MakeHuman body
//     faces after a Y-up to Z-up conversion (core/axes.h).
//  7. Labels and landmarks: see segment.h for the cuts.
#include "segment/segment.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numbers>
#include <numeric>
#include <optional>
#include <sstream>
#include <string>
#include <utility>

#include "core/axes.h"

namespace bodyskin {
namespace {

// ---- Tolerances, each with its reason ------------------------------------------------

// Fewer points than this cannot show a body's topology (a 1 m body scanned at 10 mm
// slices by the paper's 256-ray scanner still gives ~4000).
constexpr std::size_t kMinPoints = 500;
// Slice thickness when the data has no discrete levels (the paper's 5 mm).
constexpr double kDefaultSliceMm = 5.0;
// z values are "discrete levels" when a sample holds at most this share of distinct
// values (a body-line scan has one level per ~60..3000 points) ...
constexpr double kMaxDistinctShare = 0.25;
// ... and 99% of all points lie within this share of the spacing from a level.
constexpr double kLevelTolerance = 0.1;
constexpr double kMinLevelSpacingMm = 0.1, kMaxLevelSpacingMm = 50.0;
// Gap of the in-slice single linkage: a few point spacings, so that a contour seen by
// one head only (its rays ~30 mm apart) still links up through the slices, while
// limbs further apart than that stay apart. The virtual body-line scanner's p90
// spacing is 14 mm, so g = 24 mm. At most kGapPerHeight of the height, so that on a
// small body the gap stays small against the limbs (the thighs of a 1 m body are
// ~20 mm apart 30 mm below the crotch).
constexpr double kGapPerSpacing = 1.7;
constexpr double kGapPerHeight = 0.022;
constexpr double kMinGapMm = 10.0;  // below this sensor noise (up to 3 mm) splits contours
constexpr double kMaxGapMm = 60.0;  // above this the arms would join the torso early
// While the scan falls apart into big parts, the gap grows by this factor.
constexpr double kGapGrowth = 1.25;
// Slices sampled for the spacing estimate; neighbours looked at per point there.
constexpr int kSpacingSampleSlices = 32;
constexpr int kSpacingMaxScan = 64;
// Linkage across up to this many empty slices (a slice lost to cleaning).
constexpr int kMaxSliceGap = 3;
// Share of a slice's mean points per cell below which a cell links to no other (issue 11
// case 8: at 49 M points the kept outliers joined the thighs 25 mm below the crotch).
constexpr double kMinLinkShare = 0.1;
// Bridging of pieces that never join the body (step 4).
constexpr double kBridgeMm = 30.0;
constexpr double kBridgeGaps = 3.0;
constexpr int kBridgeRounds = 3;
// A standing human (core/axes.h: 0.5 .. 2.5 m) is taller than it is wide: in the
// A-pose the span is ~0.6-0.9 of the height (MakeHuman: 0.63).
constexpr double kMinHeightOverSpan = 0.8;
// The span is the largest robust extent over this many horizontal directions, on a
// sample of at most kSpanSample points.
constexpr int kSpanDirections = 8;
constexpr std::size_t kSpanSample = 50000;
// A solid whose slices' widths stay within this ratio over the middle of its height is
// described as a block or column, otherwise as a ball or blob (error messages only).
constexpr double kEvenWidthRatio = 0.85;
// A branch living less than this share of the body height is a detail (a finger is
// ~5%, an arm ~30%, a leg ~47%).
constexpr double kMinBranchFraction = 0.1;
// A branch that never joins the body is a separate part when it also holds this share
// of the points (each leg ~20%); smaller ones are loose fragments (an inner thigh seen
// through the gap between the legs only), labelled by their nearest neighbours.
constexpr double kMinPartShare = 0.05;
// A leg is born within this share of the height above the lowest slice.
constexpr double kFloorBandFraction = 0.08;
// The crotch of a standing adult is at ~0.45-0.5 of the height; outside this band the
// legs touch somewhere else (knees) or the branch is not a leg.
constexpr double kMinCrotchFraction = 0.3, kMaxCrotchFraction = 0.65;
// Armpits sit at ~0.72-0.78 of the height, the two within a few per cent of each
// other; an arm joining the torso lower down, or much lower than the other, touches
// the torso below its armpit.
constexpr double kMinArmpitFraction = 0.62, kMaxArmpitFraction = 0.83;
constexpr double kMaxArmpitDifference = 0.08;
// Refinement (step 5): a point this close to the separating line (times g) ends the
// climb; the climb looks at points within kRefineRadius limb radii (at least
// kRefineMinRadiusGaps * g) of the line, and along it within kRefineAlong times the
// younger limb's half-depth (plus g) of the gap (the skin that bridges two thighs
// lies within their depth, the flat bottom of a torso a little beyond), and goes at
// most kRefineMaxMm up.
constexpr double kMidlineFraction = 1.0 / 3.0;
// ... and so does a closest pair across the line shorter than this times g (the
// heads' rays straddle the body's midline, so the bridging skin may show as two
// points a little either side of the line rather than one on it).
constexpr double kClosedGap = 0.75;
constexpr double kRefineRadius = 1.5;
constexpr double kRefineMinRadiusGaps = 2.0;
constexpr double kRefineAlong = 3.0;
constexpr double kRefineMaxMm = 80.0;
// In the climbed slices of an armpit, the main branch's points on the arm's side of
// the line and within this many box half-sizes of the gap are arm.
constexpr double kArmSplitReach = 4.0;
// Foot cue (step 6), for a body kReferenceHeightMm tall; scaled with the height.
constexpr double kReferenceHeightMm = 1700.0;
constexpr double kFootMm = 60.0, kShinLowMm = 100.0, kShinHighMm = 150.0;
constexpr double kMinFootOffsetMm = 8.0;
// C7: the neck is the run of slices no wider (across the body) than this times its
// narrowest; the head's widest slice is looked for in this top share of the height.
constexpr double kNeckWidthSlack = 1.15;
constexpr double kHeadFraction = 0.1;
// C7 is the rearmost point within this share of the neck's width of its middle.
constexpr double kC7LateralShare = 0.25;
// Closest-pair searches look at no more than this many points per side.
constexpr std::size_t kMaxPairPoints = 2000;
// Limbs apart: somewhere below where it joins, a leg or an arm is further than this
// many gaps from the rest of the body (MakeHuman: knees ~100 mm apart, hands ~300 mm
// from the hips; the halves of a skirt ~30 mm, the rays' spacing). Looked at in this
// many slices of the limb, with at most kApartMaxPoints points a side.
constexpr double kMinApartGaps = 2.0;
constexpr int kApartSamples = 12;
constexpr std::size_t kApartMaxPoints = 150;

constexpr double kInf = std::numeric_limits<double>::infinity();

// ---- Small helpers ---------------------------------------------------------------

std::string mm(double v) { return std::to_string(std::lround(v)) + " mm"; }
std::string percent(double v) { return std::to_string(std::lround(100.0 * v)) + "%"; }
Error fail(const std::string& what) { return reconstruct_error("segment: " + what); }

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(std::size_t n = 0) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int a) {
    while (parent[a] != a) {
      parent[a] = parent[parent[a]];
      a = parent[a];
    }
    return a;
  }
  // b's root joins a's root.
  void unite_into(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[b] = a;
  }
};

Eigen::Vector2d unit2(const Eigen::Vector2d& v) {
  const double n = v.norm();
  return n > 0 ? Eigen::Vector2d(v / n) : Eigen::Vector2d(1, 0);
}

// ---- 1. Slices ---------------------------------------------------------------------

struct Slicing {
  std::vector<int> index;  // per point
  int count = 0;
  double z0 = 0, step = 0;  // slice k is centred at z0 + k * step
};

Slicing make_slices(const std::vector<Eigen::Vector3d>& p, double slice_mm) {
  Slicing s;
  double zmin = kInf;
  for (const auto& q : p) zmin = std::min(zmin, q.z());
  s.index.resize(p.size());
  const auto bin = [&](double step) {
    s.step = step;
    s.z0 = zmin + 0.5 * step;
    for (std::size_t i = 0; i < p.size(); ++i) {
      s.index[i] = static_cast<int>(std::floor((p[i].z() - zmin) / step));
    }
  };
  bool done = false;
  if (slice_mm > 0) {
    bin(slice_mm);
    done = true;
  } else {
    // Discrete levels? Look at a sample of the z values.
    const std::size_t stride = std::max<std::size_t>(1, p.size() / 65536);
    std::vector<double> z;
    for (std::size_t i = 0; i < p.size(); i += stride) z.push_back(p[i].z());
    std::sort(z.begin(), z.end());
    std::vector<double> levels;
    for (double v : z) {
      if (levels.empty() || v - levels.back() > 1e-9 * (1.0 + std::abs(v))) levels.push_back(v);
    }
    if (levels.size() >= 3 &&
        static_cast<double>(levels.size()) <= kMaxDistinctShare * static_cast<double>(z.size())) {
      std::vector<double> d;
      for (std::size_t i = 1; i < levels.size(); ++i) d.push_back(levels[i] - levels[i - 1]);
      const auto mid = d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2);
      std::nth_element(d.begin(), mid, d.end());
      const double step = *mid;
      if (step >= kMinLevelSpacingMm && step <= kMaxLevelSpacingMm) {
        std::size_t on_level = 0;
        for (std::size_t i = 0; i < p.size(); ++i) {
          const double k = std::round((p[i].z() - zmin) / step);
          s.index[i] = static_cast<int>(k);
          if (std::abs(p[i].z() - (zmin + k * step)) <= kLevelTolerance * step) ++on_level;
        }
        if (static_cast<double>(on_level) >= 0.99 * static_cast<double>(p.size())) {
          s.step = step;
          s.z0 = zmin;
          done = true;
        }
      }
    }
  }
  if (!done) bin(kDefaultSliceMm);
  s.count = 1 + *std::max_element(s.index.begin(), s.index.end());
  return s;
}

// ---- 2./3. Clusters and links ------------------------------------------------------

using Key = std::int64_t;
constexpr std::int64_t kKeyRow = 4294967296LL, kKeyBias = 2147483648LL;
Key make_key(std::int64_t ix, std::int64_t iy) { return ix * kKeyRow + (iy + kKeyBias); }
std::int32_t cell_coord(double v, double cell) {
  return static_cast<std::int32_t>(std::floor(std::clamp(v / cell, -1e9, 1e9)));
}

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
constexpr int kCellReach = 2;
// Cross-slice links keep a table of the cluster pairs found while it has at most this
// many entries.
constexpr std::int64_t kMaxLinkTable = 1 << 16;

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
  double gap = 0;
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

  int slices() const { return static_cast<int>(slice_first_cell.size()) - 1; }
  Eigen::Vector2d pt(int i) const { return pts[static_cast<std::size_t>(i)].cast<double>(); }
  // Positions (2D, indices into pts) of cluster c's points.
  auto points(int c) const {
    return std::pair(cluster_points.begin() + cluster_first_point[c],
                     cluster_points.begin() + cluster_first_point[c + 1]);
  }
};

// 90th percentile of in-slice nearest-neighbour distances on a sample of slices.
double spacing_p90(const std::vector<Eigen::Vector3d>& p, const Slicing& s) {
  const int stride = std::max(1, s.count / kSpacingSampleSlices);
  std::vector<std::vector<Eigen::Vector2d>> sample(static_cast<std::size_t>(s.count / stride + 1));
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (s.index[i] % stride == 0)
      sample[static_cast<std::size_t>(s.index[i] / stride)].push_back(p[i].head<2>());
  }
  std::vector<double> nn;
  for (auto& q : sample) {
    if (q.size() < 2) continue;
    std::sort(q.begin(), q.end(), [](const auto& a, const auto& b) { return a.x() < b.x(); });
    const auto m = static_cast<int>(q.size());
    for (int i = 0; i < m; ++i) {
      double best = kInf;
      for (int j = i + 1; j < m && j <= i + kSpacingMaxScan && q[j].x() - q[i].x() < best; ++j) {
        best = std::min(best, (q[j] - q[i]).norm());
      }
      for (int j = i - 1; j >= 0 && j >= i - kSpacingMaxScan && q[i].x() - q[j].x() < best; --j) {
        best = std::min(best, (q[j] - q[i]).norm());
      }
      if (std::isfinite(best)) nn.push_back(best);
    }
  }
  if (nn.empty()) return kMinGapMm / kGapPerSpacing;
  const auto at = static_cast<std::ptrdiff_t>(0.9 * static_cast<double>(nn.size() - 1));
  std::nth_element(nn.begin(), nn.begin() + at, nn.end());
  return nn[static_cast<std::size_t>(at)];
}

// Calls f(cell index) for each cell of slice k in the 5 x 5 block around (ix, iy).
template <class F>
void for_near_cells(const Tree& t, int k, std::int64_t ix, std::int64_t iy, F&& f) {
  const auto first = t.cells.begin() + t.slice_first_cell[k];
  const auto last = t.cells.begin() + t.slice_first_cell[k + 1];
  for (std::int64_t dx = -kCellReach; dx <= kCellReach; ++dx) {
    // The corner cells of the block are at least g away: cells are g / sqrt(2) wide.
    const std::int64_t reach = std::abs(dx) == kCellReach ? kCellReach - 1 : kCellReach;
    const Key lo = make_key(ix + dx, iy - reach), hi = make_key(ix + dx, iy + reach);
    auto it = std::lower_bound(first, last, lo, [](const Cell& c, Key v) { return c.key < v; });
    for (; it != last && it->key <= hi; ++it) f(static_cast<int>(it - t.cells.begin()));
  }
}

// Steps 2 and 3 with gap g (mm).
Tree build_clusters(const std::vector<Eigen::Vector3d>& p, const Slicing& s, double gap) {
  Tree t;
  const int slices = s.count;
  // Points by slice (counting sort).
  t.slice_first_point.assign(static_cast<std::size_t>(slices) + 1, 0);
  for (int k : s.index) ++t.slice_first_point[static_cast<std::size_t>(k) + 1];
  for (int k = 0; k < slices; ++k) t.slice_first_point[k + 1] += t.slice_first_point[k];
  t.pt_index.resize(p.size());  // by slice here; by slice, then cell below
  {
    std::vector<int> next(t.slice_first_point.begin(), t.slice_first_point.end() - 1);
    for (std::size_t i = 0; i < p.size(); ++i) t.pt_index[next[s.index[i]]++] = static_cast<int>(i);
  }
  t.gap = gap;
  const double g = t.gap, g2 = g * g;
  const double side = g / std::numbers::sqrt2 * (1.0 - 1e-9);

  // Each slice's points sorted by cell; the cells.
  t.pts.resize(p.size());
  t.pt_cluster.assign(p.size(), -1);
  t.slice_first_cell.assign(static_cast<std::size_t>(slices) + 1, 0);
  t.cells.reserve(p.size());  // at most one per point; only the pages used are touched
  std::vector<std::pair<Key, int>> keyed;
  for (int k = 0; k < slices; ++k) {
    const int f0 = t.slice_first_point[k], f1 = t.slice_first_point[k + 1];
    keyed.clear();
    for (int i = f0; i < f1; ++i) {
      const auto& q = p[t.pt_index[i]];
      keyed.emplace_back(make_key(cell_coord(q.x(), side), cell_coord(q.y(), side)), t.pt_index[i]);
    }
    std::sort(keyed.begin(), keyed.end());
    for (std::size_t a = 0; a < keyed.size(); ++a) {
      const auto at = static_cast<int>(static_cast<std::size_t>(f0) + a);
      t.pts[at] = p[keyed[a].second].head<2>().cast<float>();
      t.pt_index[at] = keyed[a].second;
      if (a == 0 || keyed[a].first != keyed[a - 1].first) {
        const Key key = keyed[a].first;
        t.cells.push_back(
            {key, cell_coord(t.pt(at).x(), side), cell_coord(t.pt(at).y(), side), at, at + 1, -1});
      } else {
        t.cells.back().end = at + 1;
      }
    }
    t.slice_first_cell[k + 1] = static_cast<int>(t.cells.size());
  }

  // Clusters: exact single linkage of each slice's points, on the cells: two cells
  // are linked by any pair of their points closer than g.
  t.slice_first_cluster.assign(static_cast<std::size_t>(slices) + 1, 0);
  const auto any_close = [&](const Cell& a, const Cell& b) {
    for (int i = a.first; i < a.end; ++i) {
      for (int j = b.first; j < b.end; ++j) {
        if ((t.pt(i) - t.pt(j)).squaredNorm() < g2) return true;
      }
    }
    return false;
  };
  UnionFind uf(t.cells.size());
  for (int k = 0; k < slices; ++k) {
    const int c0 = t.slice_first_cell[k], c1 = t.slice_first_cell[k + 1];
    // A cell holding fewer than kMinLinkShare of the slice's mean per cell (rounded up)
    // links nothing, here or to the slice below: the outliers a dense scan keeps (a share
    // of its points, one here and one there) would otherwise chain two limbs across their
    // gap. One point while the mean is ten or less (the default density), as before.
    const int points = t.slice_first_point[k + 1] - t.slice_first_point[k];
    const int min_points =
        std::max(1, static_cast<int>(std::ceil(kMinLinkShare * points / std::max(1, c1 - c0))));
    for (int c = c0; c < c1; ++c)
      t.cells[c].sparse = t.cells[c].end - t.cells[c].first < min_points;
    for (int c = c0; c < c1; ++c) {
      const Cell& a = t.cells[c];
      if (a.sparse) continue;
      for_near_cells(t, k, a.ix, a.iy, [&](int d) {
        if (d > c && !t.cells[d].sparse && uf.find(c) != uf.find(d) && any_close(a, t.cells[d]))
          uf.unite_into(c, d);
      });
    }
    const auto base = static_cast<int>(t.clusters.size());
    for (int c = c0; c < c1; ++c) {
      Cell& cell = t.cells[c];
      const int r = uf.find(c);
      if (t.cells[r].cluster < 0) {
        t.cells[r].cluster = static_cast<int>(t.clusters.size());
        t.clusters.emplace_back();
        t.clusters.back().slice = k;
      }
      cell.cluster = t.cells[r].cluster;
      Cluster& cl = t.clusters[cell.cluster];
      for (int i = cell.first; i < cell.end; ++i) {
        t.pt_cluster[i] = cell.cluster;
        ++cl.count;
        cl.centroid += t.pt(i);
      }
    }
    for (auto i = static_cast<std::size_t>(base); i < t.clusters.size(); ++i) {
      t.clusters[i].centroid /= t.clusters[i].count;
    }
    for (int i = t.slice_first_point[k]; i < t.slice_first_point[k + 1]; ++i) {
      Cluster& cl = t.clusters[t.pt_cluster[i]];
      cl.radius += (t.pt(i) - cl.centroid).norm();
    }
    for (auto i = static_cast<std::size_t>(base); i < t.clusters.size(); ++i) {
      t.clusters[i].radius /= t.clusters[i].count;
    }
    t.slice_first_cluster[k + 1] = static_cast<int>(t.clusters.size());
  }
  // Points of each cluster (CSR over positions in pts).
  const std::size_t nc = t.clusters.size();
  t.cluster_first_point.assign(nc + 1, 0);
  for (int c : t.pt_cluster) ++t.cluster_first_point[static_cast<std::size_t>(c) + 1];
  for (std::size_t c = 0; c < nc; ++c) t.cluster_first_point[c + 1] += t.cluster_first_point[c];
  t.cluster_points.resize(p.size());
  {
    std::vector<int> next(t.cluster_first_point.begin(), t.cluster_first_point.end() - 1);
    for (std::size_t i = 0; i < p.size(); ++i)
      t.cluster_points[next[t.pt_cluster[i]]++] = static_cast<int>(i);
  }

  // 3. Links to the previous non-empty slice.
  std::vector<std::pair<int, int>> here;
  std::vector<char> has_link, linked;
  int below = -1;
  for (int k = 0; k < slices; ++k) {
    const int c0 = t.slice_first_cell[k], c1 = t.slice_first_cell[k + 1];
    if (c0 == c1) continue;
    if (below >= 0 && k - below <= kMaxSliceGap) {
      here.clear();
      // Each pair of clusters needs one close pair of points: once linked, their
      // other cells are not compared (a table of the pairs found, or a sorted list
      // when the slices hold very many clusters).
      const int q0 = t.slice_first_cluster[k], nq = t.slice_first_cluster[k + 1] - q0;
      const int b0 = t.slice_first_cluster[below], nb = t.slice_first_cluster[below + 1] - b0;
      const bool table = static_cast<std::int64_t>(nq) * nb <= kMaxLinkTable;
      linked.assign(table ? static_cast<std::size_t>(nq) * static_cast<std::size_t>(nb) : 0, 0);
      for (int c = c0; c < c1; ++c) {
        const Cell& a = t.cells[c];
        if (a.sparse) continue;  // as within a slice: stray points chain parts diagonally too
        for_near_cells(t, below, a.ix, a.iy, [&](int d) {
          const Cell& b = t.cells[d];
          if (b.sparse) return;
          const std::pair<int, int> link(a.cluster, b.cluster);
          char* known = table ? &linked[static_cast<std::size_t>(a.cluster - q0) *
                                            static_cast<std::size_t>(nb) +
                                        static_cast<std::size_t>(b.cluster - b0)]
                              : nullptr;
          if (known ? *known : (!here.empty() && here.back() == link)) return;
          if (!any_close(a, b)) return;
          here.push_back(link);
          if (known) *known = 1;
        });
      }
      std::sort(here.begin(), here.end());
      here.erase(std::unique(here.begin(), here.end()), here.end());
      // Caps: inside the disc of a cluster below.
      const int q1 = q0 + nq;
      has_link.assign(static_cast<std::size_t>(q1 - q0), 0);
      for (const auto& l : here) has_link[l.first - q0] = 1;
      for (int c = q0; c < q1; ++c) {
        if (has_link[c - q0]) continue;
        for (int d = t.slice_first_cluster[below]; d < t.slice_first_cluster[below + 1]; ++d) {
          if ((t.clusters[c].centroid - t.clusters[d].centroid).norm() < t.clusters[d].radius) {
            here.emplace_back(c, d);
          }
        }
      }
      t.links.insert(t.links.end(), here.begin(), here.end());
    }
    below = k;
  }
  std::sort(t.links.begin(), t.links.end());
  t.links.erase(std::unique(t.links.begin(), t.links.end()), t.links.end());
  return t;
}

// 4. The merge tree: sweep the clusters from the floor up along t.links. All merges
// of a slice are made before its clusters are given their branches, so that a
// branch has no cluster in the slice where it dies.
void sweep(Tree& t) {
  t.branches.clear();
  UnionFind uf(t.clusters.size());
  std::vector<int> branch_of_root(t.clusters.size(), -1);
  std::vector<int> roots;
  std::size_t li = 0;
  for (int k = 0; k < t.slices(); ++k) {
    const int q0 = t.slice_first_cluster[k], q1 = t.slice_first_cluster[k + 1];
    for (int c = q0; c < q1; ++c) {
      roots.clear();
      for (; li < t.links.size() && t.links[li].first == c; ++li)
        roots.push_back(uf.find(t.links[li].second));
      std::sort(roots.begin(), roots.end());
      roots.erase(std::unique(roots.begin(), roots.end()), roots.end());
      if (roots.empty()) {
        branch_of_root[c] = static_cast<int>(t.branches.size());
        t.branches.push_back({k, -1, -1, k, 0});
        continue;
      }
      // The elder (born lowest; then the bigger) survives, the others die into it.
      std::sort(roots.begin(), roots.end(), [&](int a, int b) {
        const Branch& ba = t.branches[branch_of_root[a]];
        const Branch& bb = t.branches[branch_of_root[b]];
        if (ba.birth != bb.birth) return ba.birth < bb.birth;
        if (ba.points != bb.points) return ba.points > bb.points;
        return a < b;
      });
      const int elder = branch_of_root[roots[0]];
      for (std::size_t r = 1; r < roots.size(); ++r) {
        Branch& dying = t.branches[branch_of_root[roots[r]]];
        dying.death = k;
        dying.parent = elder;
        uf.unite_into(roots[0], roots[r]);
      }
      uf.unite_into(roots[0], c);
      branch_of_root[uf.find(c)] = elder;
    }
    for (int c = q0; c < q1; ++c) {
      const int branch = branch_of_root[uf.find(c)];
      t.clusters[c].branch = branch;
      t.branches[branch].points += t.clusters[c].count;
      t.branches[branch].top = k;
    }
  }
}

// Closest pair (squared 2D distance) between two sets of indices into pts.
struct Pair {
  double d2 = kInf;
  int a = -1, b = -1;
};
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

// Step 4, bridging: a branch that never joins the main one gets a link from the
// nearest cluster a little above its top. Returns whether a link was added.
bool bridge(Tree& t, int main_branch, double step) {
  const int reach = std::max(1, static_cast<int>(std::ceil(kBridgeMm / step)));
  const double limit2 = (kBridgeGaps * t.gap) * (kBridgeGaps * t.gap);
  std::vector<std::pair<int, int>> added;
  for (int b = 0; b < static_cast<int>(t.branches.size()); ++b) {
    if (b == main_branch || t.branches[b].death >= 0) continue;
    const int k = t.branches[b].top;
    for (int c = t.slice_first_cluster[k]; c < t.slice_first_cluster[k + 1]; ++c) {
      if (t.clusters[c].branch != b) continue;
      const auto [a0, a1] = t.points(c);
      Pair best;
      int to = -1;
      for (int kk = k + 1; kk <= std::min(k + reach, t.slices() - 1) && to < 0; ++kk) {
        for (int d = t.slice_first_cluster[kk]; d < t.slice_first_cluster[kk + 1]; ++d) {
          const auto [b0, b1] = t.points(d);
          const Pair pr = closest_pair(t, a0, a1, b0, b1);
          if (pr.d2 < best.d2 && pr.d2 <= limit2) {
            best = pr;
            to = d;
          }
        }
      }
      if (to >= 0) added.emplace_back(to, c);
    }
  }
  if (added.empty()) return false;
  t.links.insert(t.links.end(), added.begin(), added.end());
  std::sort(t.links.begin(), t.links.end());
  t.links.erase(std::unique(t.links.begin(), t.links.end()), t.links.end());
  return true;
}

// ---- 5. Refinement -----------------------------------------------------------------

struct Split {
  int slice = 0;          // highest slice where the two limbs are apart
  Eigen::Vector3d point;  // midpoint of their closest pair there
  Eigen::Vector2d axis;   // unit, from the elder's side to the younger's
  std::vector<Eigen::Vector2d>
      line_point;                // per climbed slice slice0+1..slice: a point of the line
  int slice0 = 0;                // where the tree had them merge, minus one
  double along = 0, across = 0;  // half-sizes of the box around the gap that is looked at
};

}  // namespace

Result<Segmentation> segment_body(const PointCloud& body, const SegmentOptions& options,
                                  SegmentFigures* figures) {
  SegmentFigures unused;
  SegmentFigures& fig = figures ? *figures : unused;
  fig = {};
  const auto& p = body.positions;
  if (p.empty()) return fail("the cloud is empty: no body points to find landmarks on");
  if (p.size() < kMinPoints) {
    return fail("only " + std::to_string(p.size()) +
                " points: too few to find a body's landmarks (need " + std::to_string(kMinPoints) +
                ")");
  }
  for (const auto& q : p) {
    if (!q.allFinite()) return fail("a point is not finite (NaN or infinite coordinate)");
  }

  // Is this a standing human at all? Height and span (robust extents, on a sample).
  const double height = robust_extent(p, 2);
  double span = 0;
  {
    const std::size_t stride = std::max<std::size_t>(1, p.size() / kSpanSample);
    std::vector<Eigen::Vector3d> proj;
    for (int a = 0; a < kSpanDirections; ++a) {
      const double th = a * std::numbers::pi / kSpanDirections;
      const double c = std::cos(th), s = std::sin(th);
      proj.clear();
      for (std::size_t i = 0; i < p.size(); i += stride)
        proj.emplace_back(c * p[i].x() + s * p[i].y(), 0, 0);
      span = std::max(span, robust_extent(proj, 0));
    }
  }
  fig.height_mm = height;
  fig.span_mm = span;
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

  Slicing slicing = make_slices(p, options.slice_mm);
  const int slices = slicing.count;
  const double step = slicing.step;
  fig.slices = slices;
  fig.slice_mm = step;
  const int bottom = 0;  // slice 0 holds the lowest point
  const int top = slices - 1;
  const int h_slices = top - bottom + 1;
  const int min_life = std::max(3, static_cast<int>(std::ceil(kMinBranchFraction * h_slices)));
  const int floor_band = std::max(2, static_cast<int>(std::ceil(kFloorBandFraction * h_slices)));
  const auto frac = [&](int k) { return static_cast<double>(k - bottom) / h_slices; };
  const auto z_of = [&](int k) { return slicing.z0 + k * step; };

  Tree t;
  auto& br = t.branches;
  const auto life = [&](int b) {
    return (br[b].death < 0 ? br[b].top + 1 : br[b].death) - br[b].birth;
  };
  const auto significant = [&](int b) { return life(b) >= min_life; };
  const auto find_main = [&] {
    int m = -1;
    for (int b = 0; b < static_cast<int>(br.size()); ++b) {
      if (br[b].death < 0 && (m < 0 || br[b].points > br[m].points)) m = b;
    }
    return m;
  };
  // Steps 2-4; while big parts stay apart, with a wider gap (the points of this scan
  // are further apart than their nearest-neighbour spacing tells: a flat face seen by
  // one head at a time).
  double gap =
      options.gap_mm > 0
          ? options.gap_mm
          : std::clamp(std::min(kGapPerSpacing * spacing_p90(p, slicing), kGapPerHeight * height),
                       kMinGapMm, kMaxGapMm);
  int main_branch = -1, leg_b = -1;
  std::vector<int> arms;
  // Finds the branches of the legs and arms in the tree; a message when it cannot,
  // and whether a wider gap may mend it (a body whose slices fell apart).
  struct Failure {
    std::string message;
    bool retry = false;
  };
  const auto classify = [&]() -> std::optional<Failure> {
    main_branch = find_main();
    // Other big alive branches are separate parts that never join the main one
    // (small ones are loose fragments: an inner thigh seen through the gap).
    std::vector<int> big_roots;
    for (int b = 0; b < static_cast<int>(br.size()); ++b) {
      if (br[b].death < 0 && significant(b) &&
          static_cast<double>(br[b].points) >= kMinPartShare * static_cast<double>(p.size())) {
        big_roots.push_back(b);
      }
    }
    if (big_roots.size() > 1) {
      std::string parts;
      for (int b : big_roots) {
        if (!parts.empty()) parts += ", ";
        parts += "z " + mm(z_of(br[b].birth)) + " to " + mm(z_of(br[b].top));
      }
      const bool from_floor = std::all_of(big_roots.begin(), big_roots.end(), [&](int b) {
        return br[b].birth - bottom <= floor_band;
      });
      return Failure{"not a standing human: " + std::to_string(big_roots.size()) +
                         " separate parts that never join (" + parts + ")" +
                         (from_floor ? ": only the legs scanned?" : ""),
                     true};
    }
    // The crotch: a leg (born at the floor) dying into the main branch.
    leg_b = -1;
    for (int b = 0; b < static_cast<int>(br.size()); ++b) {
      if (b == main_branch || br[b].parent != main_branch || !significant(b)) continue;
      if (br[b].birth - bottom > floor_band) continue;
      if (leg_b < 0 || life(b) > life(leg_b)) leg_b = b;
    }
    // The arms: other branches dying into the main one above the crotch.
    arms.clear();
    for (int b = 0; b < static_cast<int>(br.size()); ++b) {
      if (b == main_branch || b == leg_b || br[b].parent != main_branch || !significant(b))
        continue;
      if (br[b].birth - bottom <= floor_band) continue;
      if (leg_b >= 0 && br[b].death <= br[leg_b].death) continue;
      arms.push_back(b);
    }
    std::sort(arms.begin(), arms.end(), [&](int a, int b) { return life(a) > life(b); });
    if (arms.size() > 2) arms.resize(2);
    // Limbs must be seen apart somewhere: two halves of one column (a long skirt, an
    // arm pressed to the torso) may come apart in the slices only because the heads'
    // rays miss the fold between them, never by much more than the rays' spacing.
    const auto resolve = [&](int b) {
      while (b >= 0 && b != main_branch && b != leg_b && (arms.empty() || b != arms[0]) &&
             (arms.size() < 2 || b != arms[1])) {
        b = br[b].parent;
      }
      return b;
    };
    const auto apart = [&](int young) {
      double widest = 0;
      const int stride = std::max(1, (br[young].death - br[young].birth) / kApartSamples);
      for (int k = br[young].birth; k < br[young].death; k += stride) {
        std::vector<int> mine, others;
        for (int c = t.slice_first_cluster[k]; c < t.slice_first_cluster[k + 1]; ++c) {
          const int r = resolve(t.clusters[c].branch);
          if (r < 0) continue;
          const auto [a0, a1] = t.points(c);
          (r == young ? mine : others).insert((r == young ? mine : others).end(), a0, a1);
        }
        if (mine.empty() || others.empty()) continue;
        widest =
            std::max(widest, std::sqrt(closest_pair(t, mine.begin(), mine.end(), others.begin(),
                                                    others.end(), kApartMaxPoints)
                                           .d2));
      }
      return widest;
    };
    const double min_apart = kMinApartGaps * t.gap;
    const bool legs_fused = leg_b >= 0 && apart(leg_b) < min_apart;
    std::vector<int> clear;
    for (int a : arms) {
      if (apart(a) >= min_apart) clear.push_back(a);
    }
    const bool arm_against = clear.size() < arms.size();
    if (legs_fused) leg_b = -1;
    arms = clear;
    if (leg_b < 0 && arms.empty()) {
      // Say what the solid looks like: a block or column keeps its width over its height,
      // a ball swells and narrows (widths over the middle 80 % of the height).
      double wmin = 1e300, wmax = 0;
      for (int k = bottom + h_slices / 10; k < bottom + h_slices * 9 / 10 && k < t.slices(); ++k) {
        Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
        for (int i = t.slice_first_point[k]; i < t.slice_first_point[k + 1]; ++i) {
          lo = lo.cwiseMin(t.pt(i));
          hi = hi.cwiseMax(t.pt(i));
        }
        if (hi.x() < lo.x()) continue;
        const double w = (hi - lo).maxCoeff();
        wmin = std::min(wmin, w), wmax = std::max(wmax, w);
      }
      const bool even = wmax > 0 && wmin / wmax >= kEvenWidthRatio;
      return Failure{
          "not a standing human: the scan never branches (no legs apart, no arms clear of the "
          "torso in any slice): one solid, " +
          mm(span) + " wide, " + mm(height) + " tall, " +
          (even ? "of even width from bottom to top (a block or a column)"
                : "swelling and narrowing with height (a ball or a blob)")};
    }
    if (leg_b < 0) {
      return Failure{std::string("crotch not found: the legs are not apart (") +
                     (legs_fused ? "never more than " + mm(min_apart) +
                                       " apart: legs together, or a long skirt"
                                 : std::string("a single branch rises from the floor: a leg "
                                               "missing from the scan, or the legs together "
                                               "(a long skirt)")) +
                     "; paper section 3.2 assumes the legs apart below the crotch)"};
    }
    const int kc = br[leg_b].death - 1;
    if (frac(kc) < kMinCrotchFraction || frac(kc) > kMaxCrotchFraction) {
      return Failure{"crotch not found: the legs join at z " + mm(z_of(kc)) + ", " +
                         percent(frac(kc)) + " of the height (a crotch is at " +
                         percent(kMinCrotchFraction) + "-" + percent(kMaxCrotchFraction) +
                         "): the legs are not apart up to the crotch",
                     frac(kc) > kMaxCrotchFraction};
    }
    if (arms.size() < 2 && !arm_against) {
      // Nothing lies against the torso: the missing branch is not in the scan at all.
      return Failure{std::string("armpits not found: ") +
                     (arms.empty() ? "no arm leaves" : "only one arm leaves") +
                     " the torso (an arm missing from the scan, or held against the body "
                     "from the shoulder down; paper section 3.2 assumes both arms clear of "
                     "the torso below the armpits)"};
    }
    if (arms.size() < 2) {
      return Failure{
          std::string("armpits not found: ") +
          (arms.empty() ? "the arms touch" : "one arm touches") + " the torso (" +
          (arm_against ? "an arm lies against it, never more than " + mm(min_apart) + " from it; "
                       : std::string()) +
          "paper section 3.2 assumes the arms clear of the torso below the armpits)"};
    }
    for (int a : arms) {
      const int k = br[a].death - 1;
      if (frac(k) < kMinArmpitFraction || frac(k) > kMaxArmpitFraction) {
        return Failure{"armpits not found: an arm joins the torso at z " + mm(z_of(k)) + ", " +
                           percent(frac(k)) + " of the height (armpits are at " +
                           percent(kMinArmpitFraction) + "-" + percent(kMaxArmpitFraction) +
                           "): the arm touches the torso below the armpit",
                       frac(k) > kMaxArmpitFraction};
      }
    }
    const int ka = br[arms[0]].death - 1, kb = br[arms[1]].death - 1;
    if (std::abs(frac(ka) - frac(kb)) > kMaxArmpitDifference) {
      return Failure{"armpits not found: the arms join the torso at z " +
                     mm(z_of(std::min(ka, kb))) + " and " + mm(z_of(std::max(ka, kb))) + ", " +
                     percent(std::abs(frac(ka) - frac(kb))) +
                     " of the height apart: one arm touches the torso below its armpit"};
    }
    return std::nullopt;
  };
  for (;;) {
    t = build_clusters(p, slicing, gap);
    sweep(t);
    main_branch = find_main();
    for (int round = 0; round < kBridgeRounds && bridge(t, main_branch, step); ++round) {
      sweep(t);
      main_branch = find_main();
    }
    const std::optional<Failure> failure = classify();
    fig.gap_mm = t.gap;
    ++fig.clusterings;
    fig.clusters = t.clusters.size();
    fig.branches = br.size();
    fig.long_branches = 0;
    for (int b = 0; b < static_cast<int>(br.size()); ++b) {
      if (significant(b)) ++fig.long_branches;
    }
    if (!failure) break;
    if (!failure->retry || options.gap_mm > 0 || gap >= kMaxGapMm) return fail(failure->message);
    gap = std::min(kMaxGapMm, kGapGrowth * gap);
  }
  const double g = t.gap;

  // Resolve every branch to main, leg_b, arms[0], arms[1] or -1 (a loose fragment).
  std::vector<int> resolved(br.size(), -1);
  for (int b = 0; b < static_cast<int>(br.size()); ++b) {
    int r = b;
    while (r >= 0 && r != main_branch && r != leg_b && r != arms[0] && r != arms[1])
      r = br[r].parent;
    resolved[b] = r;
  }
  const auto res = [&](int c) { return resolved[t.clusters[c].branch]; };
  // Indices into t.pts of slice k's points whose cluster resolves to b.
  const auto slice_points = [&](int k, int b) {
    std::vector<int> v;
    for (int c = t.slice_first_cluster[k]; c < t.slice_first_cluster[k + 1]; ++c) {
      if (res(c) != b) continue;
      const auto [a0, a1] = t.points(c);
      v.insert(v.end(), a0, a1);
    }
    return v;
  };
  const auto centroid2 = [&](const std::vector<int>& v) {
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (int i : v) c += t.pt(i);
    return v.empty() ? c : Eigen::Vector2d(c / static_cast<double>(v.size()));
  };
  const auto mid3 = [&](const Pair& pr) {
    return Eigen::Vector3d(0.5 * (p[t.pt_index[pr.a]] + p[t.pt_index[pr.b]]));
  };

  // 5. Refine the split of `young` from the main branch.
  const int refine_slices = std::max(1, static_cast<int>(std::ceil(kRefineMaxMm / step)));
  const auto refine = [&](int young) {
    Split s;
    s.slice0 = s.slice = br[young].death - 1;
    // The tree may have skipped empty slices: start from the last slice with both.
    std::vector<int> a = slice_points(s.slice, young), b = slice_points(s.slice, main_branch);
    while ((a.empty() || b.empty()) && s.slice > bottom) {
      --s.slice;
      a = slice_points(s.slice, young);
      b = slice_points(s.slice, main_branch);
    }
    s.slice0 = s.slice;
    const Pair pr = closest_pair(t, a.begin(), a.end(), b.begin(), b.end());
    if (pr.a < 0) {
      s.axis = {1, 0};
      s.point = Eigen::Vector3d(0, 0, z_of(s.slice));
      return s;
    }
    const Eigen::Vector2d ca = centroid2(a);
    s.axis = unit2(ca - centroid2(b));
    const Eigen::Vector2d along(-s.axis.y(), s.axis.x());
    double depth = 0, radius = 0;
    for (int i : a) {
      depth = std::max(depth, std::abs((t.pt(i) - ca).dot(along)));
      radius += (t.pt(i) - ca).norm();
    }
    radius /= static_cast<double>(a.size());
    s.along = kRefineAlong * depth + g;
    s.across = std::max(kRefineRadius * radius, kRefineMinRadiusGaps * g);
    s.point = mid3(pr);
    Eigen::Vector2d m = s.point.head<2>();
    const double eps = kMidlineFraction * g;
    for (int k = s.slice + 1; k <= std::min(top, s.slice0 + refine_slices); ++k) {
      std::vector<int> pos, neg;
      bool on_line = false;
      for (int i : slice_points(k, main_branch)) {
        const Eigen::Vector2d d = t.pt(i) - m;
        const double side = d.dot(s.axis);
        if (std::abs(d.dot(along)) > s.along || std::abs(side) > s.across) continue;
        if (std::abs(side) < eps) on_line = true;
        (side > 0 ? pos : neg).push_back(i);
      }
      if (on_line || pos.empty() || neg.empty()) break;
      const Pair q = closest_pair(t, pos.begin(), pos.end(), neg.begin(), neg.end());
      if (q.d2 < kClosedGap * kClosedGap * g * g) break;
      s.line_point.push_back(m);  // the line that split slice k
      // Follow the gap sideways only: along the line it stays where the limbs met.
      m += (0.5 * (t.pt(q.a) + t.pt(q.b)) - m).dot(s.axis) * s.axis;
      s.point = Eigen::Vector3d(m.x(), m.y(), z_of(k));
      s.slice = k;
    }
    return s;
  };
  const Split crotch = refine(leg_b);
  const Split split0 = refine(arms[0]);
  const Split split1 = refine(arms[1]);

  Segmentation out;
  out.slice_mm = step;
  out.slice = std::move(slicing.index);  // not used below
  out.slices = slices;
  out.slice_z0 = slicing.z0;
  out.gap_mm = g;
  Landmarks& lm = out.landmarks;
  LandmarkSlices& ls = out.landmark_slices;

  // Centroid (2D, by cluster centroids weighted by their points) of branch b's
  // clusters in slices [k0, k1]; the number of points in w.
  const auto branch_centroid = [&](int b, int k0, int k1, double& w) {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    w = 0;
    for (int c = t.slice_first_cluster[std::clamp(k0, 0, slices)];
         c < t.slice_first_cluster[std::clamp(k1 + 1, 0, slices)]; ++c) {
      if (res(c) != b) continue;
      sum += t.clusters[c].count * t.clusters[c].centroid;
      w += t.clusters[c].count;
    }
    return w > 0 ? Eigen::Vector2d(sum / w) : sum;
  };
  const auto centroid3 = [&](const std::vector<int>& v) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int i : v) c += p[t.pt_index[i]];
    return v.empty() ? c : Eigen::Vector3d(c / static_cast<double>(v.size()));
  };
  // The lowest slice of a branch and the centroid of its points there (z: the lowest).
  const auto lowest = [&](int b, int& k) {
    k = top;
    for (int c = 0; c < static_cast<int>(t.clusters.size()); ++c) {
      if (res(c) == b) {
        k = t.clusters[c].slice;  // clusters are sorted by slice: the first is the lowest
        break;
      }
    }
    const auto v = slice_points(k, b);
    Eigen::Vector3d c = centroid3(v);
    for (int i : v) c.z() = std::min(c.z(), p[t.pt_index[i]].z());
    return c;
  };

  // 6. Facing: lateral axis from the arms, its sign from the feet.
  double w = 0;
  const Eigen::Vector2d arm0 = branch_centroid(arms[0], bottom, top, w);
  const Eigen::Vector2d arm1 = branch_centroid(arms[1], bottom, top, w);
  const Eigen::Vector2d lateral = unit2(arm0 - arm1);
  const Eigen::Vector2d perp(-lateral.y(), lateral.x());  // up x lateral
  const double scale = height / kReferenceHeightMm;
  Eigen::Vector2d foot_cue = Eigen::Vector2d::Zero();
  int foot_k_main = 0, foot_k_b = 0;
  const Eigen::Vector3d foot_main = lowest(main_branch, foot_k_main);
  const Eigen::Vector3d foot_b = lowest(leg_b, foot_k_b);
  for (const auto& [leg, kf] : {std::pair(main_branch, foot_k_main), std::pair(leg_b, foot_k_b)}) {
    // kf passed in: clang before 16 cannot capture a structured binding.
    const auto up = [&, foot_k = kf](double mm_up) {
      return foot_k + static_cast<int>(std::floor(mm_up * scale / step));
    };
    double nf = 0, ns = 0;
    const Eigen::Vector2d foot = branch_centroid(leg, kf, up(kFootMm), nf);
    const Eigen::Vector2d shin = branch_centroid(leg, up(kShinLowMm), up(kShinHighMm), ns);
    if (nf > 0 && ns > 0) foot_cue += foot - shin;
  }
  const double cue = foot_cue.dot(perp);
  lm.facing_found = std::abs(cue) >= kMinFootOffsetMm * scale;
  Eigen::Vector2d fwd = cue > 0 ? perp : Eigen::Vector2d(-perp);
  if (!lm.facing_found)
    fwd = (perp.y() < 0 || (perp.y() == 0 && perp.x() > 0)) ? perp : Eigen::Vector2d(-perp);
  lm.forward = Eigen::Vector3d(fwd.x(), fwd.y(), 0.0);
  lm.left = Eigen::Vector3d(-fwd.y(), fwd.x(), 0.0);  // up x forward

  const bool arm0_left = (arm0 - arm1).dot(lm.left.head<2>()) > 0;
  const int left_arm = arm0_left ? arms[0] : arms[1];
  const int right_arm = arm0_left ? arms[1] : arms[0];
  const Split& left_split = arm0_left ? split0 : split1;
  const Split& right_split = arm0_left ? split1 : split0;
  const bool main_left = (foot_main - foot_b).dot(lm.left) > 0;
  const Segment main_leg = main_left ? Segment::kLeftLeg : Segment::kRightLeg;
  const Segment other_leg = main_left ? Segment::kRightLeg : Segment::kLeftLeg;

  // 7. Labels, by cluster, then the climbed slices point by point.
  const int torso_top = std::min(left_split.slice, right_split.slice);
  out.torso_top_slice = torso_top;
  const std::size_t nc = t.clusters.size();
  std::vector<int> cl_seg(nc, -1);
  for (std::size_t c = 0; c < nc; ++c) {
    const int r = res(static_cast<int>(c));
    const int k = t.clusters[c].slice;
    if (r < 0) continue;
    Segment s;
    if (r == left_arm)
      s = Segment::kLeftArm;
    else if (r == right_arm)
      s = Segment::kRightArm;
    else if (r == leg_b)
      s = other_leg;
    else if (k <= crotch.slice)
      s = main_leg;
    else if (k <= torso_top)
      s = Segment::kTorso;
    else
      s = Segment::kHead;
    cl_seg[c] = index_of(s);
  }
  // Loose fragments: the segment of the nearest labelled cluster, same slice first.
  for (std::size_t c = 0; c < nc; ++c) {
    if (cl_seg[c] >= 0) continue;
    const int k = t.clusters[c].slice;
    double best = kInf;
    int seg = -1;
    for (int dk = 0; dk <= kMaxSliceGap && seg < 0; ++dk) {
      for (int kk : {k - dk, k + dk}) {
        if (kk < 0 || kk >= slices) continue;
        for (int d = t.slice_first_cluster[kk]; d < t.slice_first_cluster[kk + 1]; ++d) {
          if (res(d) < 0) continue;
          const double dist = (t.clusters[d].centroid - t.clusters[c].centroid).squaredNorm();
          if (dist < best) {
            best = dist;
            seg = cl_seg[d];
          }
        }
      }
    }
    if (seg < 0)
      seg = index_of(k <= crotch.slice ? main_leg
                     : k <= torso_top  ? Segment::kTorso
                                       : Segment::kHead);
    cl_seg[c] = seg;
  }
  std::vector<std::uint8_t> pt_seg(p.size());
  for (std::size_t i = 0; i < p.size(); ++i)
    pt_seg[i] = static_cast<std::uint8_t>(cl_seg[t.pt_cluster[i]]);
  // The climbed slices: the main branch's points on the young side of the line.
  const auto apply_split = [&](const Split& s, Segment young_seg, bool whole_slice) {
    for (int k = s.slice0 + 1; k <= s.slice; ++k) {
      const Eigen::Vector2d& m = s.line_point[static_cast<std::size_t>(k - s.slice0 - 1)];
      for (int c = t.slice_first_cluster[k]; c < t.slice_first_cluster[k + 1]; ++c) {
        if (res(c) != main_branch) continue;
        const auto [a0, a1] = t.points(c);
        for (auto it = a0; it != a1; ++it) {
          const Eigen::Vector2d d = t.pt(*it) - m;
          if (!whole_slice && d.norm() > kArmSplitReach * std::max(s.along, s.across)) continue;
          if (d.dot(s.axis) > 0) pt_seg[*it] = static_cast<std::uint8_t>(index_of(young_seg));
        }
      }
    }
  };
  apply_split(crotch, other_leg, true);
  apply_split(left_split, Segment::kLeftArm, false);
  apply_split(right_split, Segment::kRightArm, false);

  out.label.resize(p.size());
  for (auto& r : out.range) r = {std::numeric_limits<int>::max(), -1};
  for (std::size_t i = 0; i < p.size(); ++i) {
    const int s = pt_seg[i];
    out.label[static_cast<std::size_t>(t.pt_index[i])] = static_cast<Segment>(s);
    const int k = t.clusters[t.pt_cluster[i]].slice;
    SliceRange& r = out.range[s];
    r.first = std::min(r.first, k);
    r.last = std::max(r.last, k);
  }
  for (auto& r : out.range) {
    if (r.last < 0) r = {};
  }

  // Landmarks.
  ls.crotch = crotch.slice;
  lm.crotch = crotch.point;
  ls.left_armpit = left_split.slice;
  lm.left_armpit = left_split.point;
  ls.right_armpit = right_split.slice;
  lm.right_armpit = right_split.point;
  lm.left_hand = lowest(left_arm, ls.left_hand);
  lm.right_hand = lowest(right_arm, ls.right_hand);
  lm.left_foot = main_left ? foot_main : foot_b;
  lm.right_foot = main_left ? foot_b : foot_main;
  ls.left_foot = main_left ? foot_k_main : foot_k_b;
  ls.right_foot = main_left ? foot_k_b : foot_k_main;
  {
    int k = top;
    while (k > bottom && slice_points(k, main_branch).empty()) --k;
    const auto v = slice_points(k, main_branch);
    lm.head_top = centroid3(v);
    for (int i : v) lm.head_top.z() = std::max(lm.head_top.z(), p[t.pt_index[i]].z());
    ls.head_top = k;
  }
  // C7: the base of the neck, the narrowest stretch (across the body) between the
  // shoulders and the head; its rearmost point near the middle.
  {
    const Eigen::Vector2d left2 = lm.left.head<2>();
    std::vector<double> width(static_cast<std::size_t>(slices), kInf);
    std::vector<Eigen::Vector2d> middle(static_cast<std::size_t>(slices), Eigen::Vector2d::Zero());
    for (int k = torso_top + 1; k <= ls.head_top; ++k) {
      const auto v = slice_points(k, main_branch);
      if (v.empty()) continue;
      double lo = kInf, hi = -kInf;
      for (int i : v) {
        lo = std::min(lo, t.pt(i).dot(left2));
        hi = std::max(hi, t.pt(i).dot(left2));
      }
      width[k] = hi - lo;
      middle[k] = centroid2(v);
    }
    const int head_low = std::max(
        torso_top + 1, ls.head_top - static_cast<int>(std::ceil(kHeadFraction * h_slices)));
    int widest = ls.head_top;
    for (int k = head_low; k <= ls.head_top; ++k) {
      if (std::isfinite(width[k]) && (!std::isfinite(width[widest]) || width[k] > width[widest]))
        widest = k;
    }
    int neck = widest;
    for (int k = torso_top + 1; k <= widest; ++k) {
      if (width[k] < width[neck]) neck = k;
    }
    int base = neck;
    while (base - 1 > torso_top && width[base - 1] <= kNeckWidthSlack * width[neck]) --base;
    const Eigen::Vector2d mid = middle[base];
    lm.c7 = Eigen::Vector3d(mid.x(), mid.y(), z_of(base));
    double best = kInf;
    for (int i : slice_points(base, main_branch)) {
      const Eigen::Vector2d d = t.pt(i) - mid;
      if (std::abs(d.dot(left2)) > kC7LateralShare * width[base]) continue;
      const double f = d.dot(fwd);
      if (f < best) {
        best = f;
        lm.c7 = p[t.pt_index[i]];
      }
    }
    ls.c7 = base;
  }
  return out;
}

}  // namespace bodyskin
