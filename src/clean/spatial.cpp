// Stage 2 of the clean (paper section 3.3): "points that correspond to the scanner's
// internal structure are removed. This is a spatial thresholding operation that is
// also easy, since the locations of the scanner walls are known."
//
// We do not know them: scans come from other scanners, and the body may stand anywhere
// in the booth. What we know instead is what the structure looks like next to a body.
//
// The floor: a horizontal plane at the bottom, much wider than the feet. Its points
// have nothing above them, while a foot's points (a body-line scanner sees the foot
// only in horizontal slices, so the lowest slices are outlines just inside the outlines
// above them) mostly lie under more foot. So: take the points near the bottom that no
// point covers from above (within 15-30 mm horizontally, 25-125 mm higher up); their
// densest thin layer in z is the floor, its median the height, its MAD the noise. It
// must be thin (sigma <= 5 mm), hold most of the uncovered low points, be wide, and be
// the bottom of the scan (few points below it), or there is no floor: a scan without
// one has only a few uncovered toe tips and heels, spread over several slices.
// Removed: uncovered points within 4 sigmas of it, unless a point above that band lies
// within 20 mm (the toe tips of the lowest slices, which nothing covers but the toes
// next to them), and everything below it. The soles stay, whatever the noise; what the
// floor leaves next to the feet (a few per cent of its points) is tested again by the
// later stages.
//
// The walls: everything not connected to the body. With the floor gone, the body is
// one connected object and the booth's walls, posts and ceiling are apart from it by
// decimetres (the simulator's wall is a circle 0.8 m from the axis; a body must keep
// inside the 0.5 m working radius to be scanned). Points are binned in 40 mm voxels
// and the voxels joined into components (26-neighbourhood). Only "core" voxels, with
// 30 % of the point count of a typical body voxel (of the whole scan, or of the voxel's
// 80 mm height band or those next to it, where lower), join: sparse voxels (walls seen by a
// few rays, stray points, and the secondary reflections when there is no intensity to
// remove them by) must not bridge the gap. The body is the component with the most
// points per unit of horizontal area (N / (r + r0)^2, r the RMS horizontal distance of
// its points from their centroid): a booth wall encloses the body and has a far larger
// r, so it loses even when it has more points (it does at the simulator's defaults),
// and a small cluster loses on N. Components lying mostly within 80 mm of the body's
// voxels (in 3D: its columns would take in a strip of wall beside a hand over the whole
// height) are kept as body too (a hand the voxels cut off); then a side scanned sparsely,
// joined to the kept voxels within the body's reach (take_in_sparse_sides); and then the
// sparse voxels next to the kept ones (two voxels deep): the top of the head, the
// fingers, the edges of the fan. The rest is removed as walls. A body part within
// ~10 cm of a wall may be joined to it, and then the wall to the body: the body must
// stand clear of the booth (it must to be scanned at all).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <functional>
#include <limits>
#include <map>
#include <numbers>
#include <unordered_set>
#include <utility>
#include <vector>

#include "clean/cell_grid.h"
#include "clean/clean_stages.h"
#include "core/disjoint_set.h"
#include "core/weighted_quantile.h"

namespace bodyskin::clean_detail {
namespace {

// ---- Floor ----
// The search starts from a robust lowest point: the z of rank max(10, n / 5000), so
// that a few stray points below the floor do not move it.
constexpr std::size_t kLowRankMin = 10;
constexpr double kLowRankFraction = 1.0 / 5000.0;
// The floor is sought among the points at most this far above that lowest point.
constexpr double kFloorSearchMm = 60.0;
// Points cover the ground below them from this high above the lowest point (above the
// floor with its noise: 4 sigma of a 3 mm noise, plus the rank margin)...
constexpr double kCoverGapMm = 25.0;
// ...up to this much higher (the feet and ankles).
constexpr double kCoverHeightMm = 100.0;
// Columns of this side, one column of margin around each covered one: a point is
// covered when a point 15-30 mm away horizontally lies above it (the slack for the
// outline of a foot shrinking towards the sole, and for the spacing of the outline's
// points).
constexpr double kCoverCellMm = 15.0;
// The floor's layer: the densest window of this half-width in z among the uncovered
// low points, then the median and MAD of those within kFloorRefineMm of it.
constexpr double kFloorWindowMm = 5.0;
constexpr double kFloorRefineMm = 10.0;
// Removed: uncovered points within this many sigmas of the floor (4 sigma keeps the
// loss of floor points to 1e-4), and at least this far (a noiseless floor).
constexpr double kFloorSigmas = 4.0;
constexpr double kMinFloorBandMm = 1.5;
// A floor is thin, dense and wide: it has at least this many points, which are at
// least this share of the uncovered low points, with a noise sigma at most this
// (scanners: 1-3 mm) and spread at least this wide (bounding-box diagonal). Without a
// floor, the uncovered low points are a few toe tips and heels over several slices
// (in a body-line scan, slices are exact planes, but a few of them apart).
constexpr std::size_t kMinFloorPoints = 10;
constexpr double kMinFloorShare = 0.5;
constexpr double kMaxFloorSigmaMm = 5.0;
constexpr double kMinFloorSpanMm = 200.0;
// And it is the bottom of the scan: at most this many points per floor point lie below
// its band. (Without a floor, the toes of the second slice, which nothing covers,
// could pass for one, with the first slice below them.)
constexpr double kMaxBelowFloorShare = 0.25;
// An uncovered point in the floor's band stays when a point above the band lies within
// this distance: the 1-2 slices of toe tips inside a 5-13 mm band. What of the floor
// lies this close to a foot stays with it (~2 % of the floor's points).
constexpr double kAttachMm = 20.0;

// ---- Walls ----
// Voxel side: bridges the slice spacing (5-10 mm) and the widest spacing of points in
// a slice (~30 mm where a single camera sees the surface), while the body-wall gap is
// several voxels.
constexpr double kVoxelMm = 40.0;
// Core voxels: at least this share of the count of a typical body voxel (the 90th
// percentile of the voxel counts seen by the points: body surfaces are the densest
// part of a scan), and at least 2 points. At the simulator's defaults a body voxel
// holds 10-60 points, a wall voxel 3-6 and, without intensity, a voxel of secondary
// reflections 2-3 (Poisson): at 30 % of the typical count the secondaries' core voxels
// are too few to percolate through the booth, and walls fall apart, which is fine; at
// 10 % the secondaries join the body to the walls.
constexpr double kTypicalVoxelQuantile = 0.9;
constexpr double kCoreShareOfTypical = 0.3;
constexpr std::size_t kMinCoreCount = 2;
// The typical count is also taken per height band of this many voxels (80 mm), and the
// lowest of the whole scan's, the band's and its two neighbours' applies (issue 13: a scan
// sliced every 2.5 mm on the feet and coarser above had a typical count set by the feet,
// and every thigh voxel fell below 30 % of it; with 200 mm bands and no neighbours, a
// density stepping 10x at 500 mm still lost 63 % of the body, at 1000 mm 12 %, where the
// band of the step was set by its dense part and cut the body in two). The bands the body
// spans hold mostly body, so a band's typical count is the body's there (above the head,
// a booth's ceiling lowers the top band's threshold too: measured, its walls still go). A
// 10x step from side to side (front dense, back sparse) is not seen by bands, whose count
// is their dense side's: take_in_sparse_sides (kSparseMaxGain) takes that side in.
constexpr int kBandVoxels = 2;
// r0 of the body score N / (r + r0)^2: keeps tight clusters of a few points from
// winning on density alone.
constexpr double kCompactnessMm = 100.0;
// A body standing in a scanner's working volume (1 m across for the paper's) has a
// horizontal RMS radius of 100-300 mm (the MakeHuman neutral body in A-pose: 205 mm;
// scaled to 1.0 m, 124 mm; to 2.0 m, 247 mm; a 0.5 m body, the least axes.h accepts,
// ~60 mm); a component wider is a booth wall, a narrower one a post or a strip of wall.
constexpr double kMinBodyRadiusMm = 40.0;
constexpr double kMaxBodyRadiusMm = 450.0;
// And a body surrounds its vertical axis: seen from its centroid, its points fill at
// least 10 of 16 sectors of directions with 1 % of them or more each (a standing body
// scanned from around fills all 16; a scanner seeing only its front, 8). A piece of
// booth wall (in an empty booth the simulator's wall falls apart into pieces ~200 mm
// wide, RMS radius ~60 mm: body-sized) fills two opposite sectors or so.
constexpr std::size_t kSectors = 16;
constexpr double kMinSectorShare = 0.01;
constexpr std::size_t kMinSectorsSeen = 10;
// The few best-scoring components are tried in turn.
constexpr std::size_t kMaxCandidates = 8;
constexpr double kPi = std::numbers::pi;
// The body's footprint grown by this many voxels (80 mm) takes in other components.
constexpr int kFootprintDilation = 2;
constexpr double kTakeInShare = 0.5;
// Sparse voxels are added up to this many voxels from the kept ones.
constexpr int kGrowSteps = 2;
// A side scanned sparsely (a capture dense in front, one point in ten behind): its voxels
// are under the core threshold, set by the dense side, and the middle of a back lies
// further than kGrowSteps voxels from the dense sides (80 mm; a torso's back is ~150 mm
// from its sides; measured: no point within 40 mm of the spine kept, the torso 164 deg x
// 467 mm without data). So the voxels of at least kMinCoreCount points joined to the kept
// ones (26-neighbourhood) are taken in as well, where they lie within the body's reach
// (Reach: in a direction the kept voxels of their layer fill, no further out than those
// plus kOwnSlack voxels, the quantisation of the voxel centres; in one they leave empty, no
// further than one voxel beyond the furthest of them within a quarter turn), and when,
// together, they add at most kSparseMaxGain times the kept points and widen the kept
// points' horizontal RMS radius at most kSparseMaxWiden times (a booth wall or the
// secondary reflections they join through are a ring around the body, RMS radius 800 mm
// against the body's 100-300, with more points than it; a sparse back is a tenth of the
// body's). Without the reach, a 2.3 m body's hands 40 mm from the wall took in 10 % of the
// wall (Clean.WallNextToTheHandsStaysOut); kOwnSlack 0 left the sparse forearm of a capture
// dense behind (the hand hangs in front) cut off at the wrist, 0.75 a third of the hand.
constexpr double kSparseMaxGain = 0.5;
constexpr double kSparseMaxWiden = 1.25;
constexpr double kOwnSlack = 1.0;

// Voxel coordinates are within +-2^20 (cell_grid.h): 21 bits each.
std::uint64_t key3(int x, int y, int z) {
  const auto u = [](int v) { return static_cast<std::uint64_t>(v + (1 << 20)) & 0x1fffffu; };
  return (u(x) << 42) | (u(y) << 21) | u(z);
}

struct Floor {
  FloorFit fit;
  std::vector<bool> removed;  // per alive index
};

// find_floor's steps, over the heights of the alive points and the uncovered low ones.
struct FloorSearch {
  const std::vector<Eigen::Vector3d>& pos;
  const Ids& alive;
  std::vector<double> z = {};          // per alive index
  double z_low = 0;                    // the robust lowest point's (kLowRankMin, kLowRankFraction)
  std::vector<std::size_t> open = {};  // uncovered low points (alive indices)
  std::vector<bool> is_open = {};      // per alive index
  double floor_z = 0, sigma = 0, band = 0;  // of the densest layer of `open` (fit_layer)
};

// The heights and the robust lowest point.
void robust_low(FloorSearch& f) {
  const Ids& alive = f.alive;
  std::vector<double>& z = f.z;
  z.resize(alive.size());
  for (std::size_t k = 0; k < alive.size(); ++k) z[k] = f.pos[alive[k]].z();
  const std::size_t rank = std::min(
      alive.size() - 1,
      std::max(kLowRankMin, static_cast<std::size_t>(kLowRankFraction * double(alive.size()))));
  std::vector<double> zs = z;
  std::nth_element(zs.begin(), zs.begin() + static_cast<std::ptrdiff_t>(rank), zs.end());
  f.z_low = zs[rank];
}

// The low points that no point covers from above.
void find_open(FloorSearch& f) {
  const auto& pos = f.pos;
  const Ids& alive = f.alive;
  const std::vector<double>& z = f.z;
  const double z_low = f.z_low;
  Ids cover_ids;
  for (std::size_t k = 0; k < alive.size(); ++k) {
    if (z[k] > z_low + kCoverGapMm && z[k] <= z_low + kCoverGapMm + kCoverHeightMm) {
      cover_ids.push_back(alive[k]);
    }
  }
  const CellGrid cover(pos, cover_ids, kCoverCellMm, /*flat=*/true);
  const auto covered = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3i c = cover.coord_of(p);
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        if (cover.find({c.x() + dx, c.y() + dy, 0}) >= 0) return true;
      }
    }
    return false;
  };

  f.is_open.assign(alive.size(), false);
  for (std::size_t k = 0; k < alive.size(); ++k) {
    if (z[k] <= z_low + kFloorSearchMm && !covered(pos[alive[k]])) {
      f.open.push_back(k);
      f.is_open[k] = true;
    }
  }
}

// The densest thin layer of the uncovered low points: its median height, noise and band.
void fit_layer(FloorSearch& f) {
  std::vector<double> oz;
  for (const std::size_t k : f.open) oz.push_back(f.z[k]);
  std::sort(oz.begin(), oz.end());
  // Densest window [oz[i], oz[i] + 2w].
  std::size_t best_i = 0, best_n = 0;
  for (std::size_t i = 0, j = 0; i < oz.size(); ++i) {
    while (j < oz.size() && oz[j] <= oz[i] + 2.0 * kFloorWindowMm) ++j;
    if (j - i > best_n) {
      best_n = j - i;
      best_i = i;
    }
  }
  // The median of the heights within `half` of `centre`, and those heights (never none:
  // `centre` is one of them).
  const auto median_near = [&](double centre, double half) {
    std::vector<double> v;
    for (const double x : oz) {
      if (std::abs(x - centre) <= half) v.push_back(x);
    }
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return std::make_pair(v[v.size() / 2], v);
  };
  // The densest window's median, from its own points (oz is sorted). Selecting them again
  // by |x - (oz[i] + w)| <= w could lose them all to rounding when they sit at the
  // window's lower edge (a fuzzed scan of 26 points found it:
  // tests/fuzz/regressions/reconstruct).
  const double centre = oz[best_i + best_n / 2];
  auto [floor_z, near] = median_near(centre, kFloorRefineMm);
  for (double& x : near) x = std::abs(x - floor_z);
  std::nth_element(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(near.size() / 2),
                   near.end());
  f.floor_z = floor_z;
  f.sigma = kMadToSigma * near[near.size() / 2];
  f.band = std::max(kMinFloorBandMm, kFloorSigmas * f.sigma);
}

// Whether the layer is a floor: thin, dense, wide and the bottom of the scan.
bool is_floor(const FloorSearch& f) {
  const double floor_z = f.floor_z, band = f.band;
  std::size_t in_band = 0;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Eigen::Vector2d lo(kInf, kInf), hi(-kInf, -kInf);
  for (const std::size_t k : f.open) {
    if (std::abs(f.z[k] - floor_z) > band) continue;
    ++in_band;
    lo = lo.cwiseMin(f.pos[f.alive[k]].head<2>());
    hi = hi.cwiseMax(f.pos[f.alive[k]].head<2>());
  }
  std::size_t below = 0;
  for (const double x : f.z) below += x < floor_z - band;
  return !(in_band < kMinFloorPoints || double(in_band) < kMinFloorShare * double(f.open.size()) ||
           f.sigma > kMaxFloorSigmaMm || (hi - lo).norm() < kMinFloorSpanMm ||
           double(below) > kMaxBelowFloorShare * double(in_band));
}

// What the floor removes: everything below its band, and the uncovered points in it.
void mark_floor(const FloorSearch& f, std::vector<bool>& removed) {
  const auto& pos = f.pos;
  const Ids& alive = f.alive;
  const std::vector<double>& z = f.z;
  const double floor_z = f.floor_z, band = f.band;
  // Uncovered points in the band next to something standing on the floor (a toe tip
  // beside the toes of the slice above the band) stay.
  Ids standing;
  for (std::size_t k = 0; k < alive.size(); ++k) {
    if (z[k] > floor_z + band && z[k] <= floor_z + band + kAttachMm) standing.push_back(alive[k]);
  }
  const CellGrid on_floor(pos, standing, kAttachMm);
  const auto attached = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3i c = on_floor.coord_of(p);
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const std::int32_t cell = on_floor.find({c.x() + dx, c.y() + dy, c.z() + dz});
          if (cell < 0) continue;
          for (const std::uint32_t j : on_floor.points(cell)) {
            if ((pos[j] - p).squaredNorm() <= kAttachMm * kAttachMm) return true;
          }
        }
      }
    }
    return false;
  };
  for (std::size_t k = 0; k < alive.size(); ++k) {
    removed[k] = z[k] < floor_z - band ||
                 (f.is_open[k] && z[k] <= floor_z + band && !attached(pos[alive[k]]));
  }
}

Floor find_floor(const std::vector<Eigen::Vector3d>& pos, const Ids& alive) {
  Floor out;
  out.removed.assign(alive.size(), false);
  if (alive.empty()) return out;
  FloorSearch f{pos, alive};
  robust_low(f);
  find_open(f);
  if (f.open.size() < kMinFloorPoints) return out;
  fit_layer(f);
  if (!is_floor(f)) return out;
  out.fit = {true, f.floor_z, f.band};
  mark_floor(f, out.removed);
  return out;
}

// Horizontal moments of a set of points.
struct Stats {
  double n = 0, sx = 0, sy = 0, sxx = 0, syy = 0;
  void add(const Eigen::Vector3d& p) {
    n += 1;
    sx += p.x();
    sy += p.y();
    sxx += p.x() * p.x();
    syy += p.y() * p.y();
  }
  double rms_radius() const {
    const double mx = sx / n, my = sy / n;
    return std::sqrt(std::max(0.0, sxx / n - mx * mx + syy / n - my * my));
  }
};

template <class F>
void for_neighbours(const CellGrid& grid, std::int32_t c, F&& f) {
  const Eigen::Vector3i& k = grid.coord(c);
  for (int dx = -1; dx <= 1; ++dx) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dz = -1; dz <= 1; ++dz) {
        if (dx == 0 && dy == 0 && dz == 0) continue;
        const std::int32_t n = grid.find({k.x() + dx, k.y() + dy, k.z() + dz});
        if (n >= 0) f(n);
      }
    }
  }
}

// How far the kept voxels reach from the middle of their layer (one voxel high), by
// direction (kSectors sectors about the middle of their horizontal extent).
class Reach {
 public:
  Reach(const CellGrid& grid, const std::vector<bool>& kept) : grid_(grid) {
    for (std::size_t c = 0; c < kept.size(); ++c) {
      if (!kept[c]) continue;
      const Eigen::Vector3i& k = grid.coord(static_cast<std::int32_t>(c));
      Layer& l = layers_[k.z()];
      l.lo = l.lo.cwiseMin(Eigen::Vector2d(k.x(), k.y()));
      l.hi = l.hi.cwiseMax(Eigen::Vector2d(k.x(), k.y()));
    }
    for (std::size_t c = 0; c < kept.size(); ++c) {
      if (kept[c]) extend(static_cast<std::int32_t>(c));
    }
  }
  // Voxel c (of a layer with kept voxels) reaches as far as it lies.
  void extend(std::int32_t c) {
    const Eigen::Vector3i& k = grid_.coord(c);
    const auto at = layers_.find(k.z());
    if (at == layers_.end()) return;
    const auto [j, d] = at->second.polar(k);
    at->second.reach[j] = std::max(at->second.reach[j], d);
  }
  // Whether voxel c lies within the reach: in a direction the kept voxels of its layer or
  // the next fill, no further than they do; in one they leave empty (a side not kept),
  // no further than one voxel beyond the furthest of them within a quarter turn.
  bool within(std::int32_t c) const {
    const Eigen::Vector3i& k = grid_.coord(c);
    const auto at = layers_.find(k.z());
    if (at == layers_.end()) return false;
    const auto [j, d] = at->second.polar(k);
    double own = -1, window = -1;
    for (int dz = -1; dz <= 1; ++dz) {
      const auto l = layers_.find(k.z() + dz);
      if (l == layers_.end()) continue;
      own = std::max(own, l->second.reach[j]);
      for (int dj = -kQuarter; dj <= kQuarter; ++dj)
        window = std::max(window, l->second.reach[(j + dj + kSectors) % kSectors]);
    }
    return own >= 0 ? d <= own + kOwnSlack : d <= window + 1.0;  // in voxels
  }

 private:
  static constexpr int kQuarter = static_cast<int>(kSectors / 4);
  struct Layer {
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::max());
    Eigen::Vector2d hi = Eigen::Vector2d::Constant(std::numeric_limits<double>::lowest());
    std::array<double, kSectors> reach = [] {
      std::array<double, kSectors> r{};
      r.fill(-1.0);
      return r;
    }();
    // Sector and distance (in voxels) of a voxel from the middle.
    std::pair<std::size_t, double> polar(const Eigen::Vector3i& k) const {
      const Eigen::Vector2d d = Eigen::Vector2d(k.x(), k.y()) - 0.5 * (lo + hi);
      const double a = std::atan2(d.y(), d.x());  // [-pi, pi]
      const auto j = static_cast<std::size_t>((a + kPi) / (2.0 * kPi) * kSectors);
      return {std::min(j, kSectors - 1), d.norm()};
    }
  };
  const CellGrid& grid_;
  std::map<int, Layer> layers_;
};

// The voxels of kMinCoreCount points or more joined to the kept ones within their Reach,
// taken in (kept and on the frontier) when they pass kSparseMaxGain and kSparseMaxWiden
// (a side scanned sparsely; see there).
void take_in_sparse_sides(const std::vector<Eigen::Vector3d>& pos, const CellGrid& grid,
                          const std::vector<std::size_t>& sizes, std::vector<bool>& kept_cell,
                          std::vector<std::int32_t>& frontier) {
  Stats kept, both;
  std::vector<std::int32_t> added, queue(frontier);
  std::vector<bool> seen(kept_cell);
  for (std::size_t c = 0; c < kept_cell.size(); ++c) {
    if (!kept_cell[c]) continue;
    for (const std::uint32_t id : grid.points(static_cast<std::int32_t>(c))) kept.add(pos[id]);
  }
  if (kept.n == 0) return;
  Reach reach(grid, kept_cell);
  both = kept;
  for (std::size_t i = 0; i < queue.size(); ++i) {
    for_neighbours(grid, queue[i], [&](std::int32_t n) {
      const auto u = static_cast<std::size_t>(n);
      if (seen[u] || sizes[u] < kMinCoreCount) return;
      seen[u] = true;
      if (!reach.within(n)) return;
      reach.extend(n);
      queue.push_back(n);
      added.push_back(n);
      for (const std::uint32_t id : grid.points(n)) both.add(pos[id]);
    });
  }
  if (added.empty() || both.n > (1.0 + kSparseMaxGain) * kept.n ||
      both.rms_radius() > kSparseMaxWiden * kept.rms_radius())
    return;
  for (const std::int32_t c : added) kept_cell[static_cast<std::size_t>(c)] = true;
  frontier.insert(frontier.end(), added.begin(), added.end());
}

std::size_t cell_index(std::int32_t c) { return static_cast<std::size_t>(c); }

// connected_to_body's steps, over the voxels of its points and their components.
struct Voxels {
  Voxels(const std::vector<Eigen::Vector3d>& p, const Ids& ids)
      : pos(p), grid(p, ids, kVoxelMm), cells(grid.cell_count()), uf(cells) {}
  const std::vector<Eigen::Vector3d>& pos;
  const CellGrid grid;
  const std::size_t cells;
  std::vector<std::size_t> sizes;  // points per voxel
  std::vector<bool> core;          // the voxels that join (find_core)
  DisjointSet uf;                  // the components of the core voxels (join_core)
  std::vector<Stats> stats;        // per component (by root): points and horizontal moments
};

// Core threshold from the point-weighted distribution of voxel counts: of the whole
// scan, or of the voxels' height band where that is lower (density varying with height).
void find_core(Voxels& v) {
  const CellGrid& grid = v.grid;
  const std::size_t cells = v.cells;
  std::vector<std::size_t>& sizes = v.sizes;
  sizes.resize(cells);
  for (std::size_t c = 0; c < cells; ++c) sizes[c] = grid.size(static_cast<std::int32_t>(c));
  const auto typical_of = [](std::vector<std::size_t> s) {
    return point_weighted_quantile(std::move(s), kTypicalVoxelQuantile);
  };
  const std::size_t typical = typical_of(sizes);
  int zlo = std::numeric_limits<int>::max(), zhi = std::numeric_limits<int>::min();
  for (std::size_t c = 0; c < cells; ++c) {
    zlo = std::min(zlo, grid.coord(static_cast<std::int32_t>(c)).z());
    zhi = std::max(zhi, grid.coord(static_cast<std::int32_t>(c)).z());
  }
  const auto band_of = [&](std::size_t c) {
    return static_cast<std::size_t>((grid.coord(static_cast<std::int32_t>(c)).z() - zlo) /
                                    kBandVoxels);
  };
  const std::size_t bands =
      cells == 0 ? 0 : static_cast<std::size_t>((zhi - zlo) / kBandVoxels) + 1;
  std::vector<std::vector<std::size_t>> band_sizes(bands);
  for (std::size_t c = 0; c < cells; ++c) band_sizes[band_of(c)].push_back(sizes[c]);
  std::vector<std::size_t> band_typical(bands);
  for (std::size_t b = 0; b < bands; ++b) band_typical[b] = typical_of(band_sizes[b]);
  // A band's threshold is the lowest of its own and its neighbours' typical counts: where
  // the density steps (dense feet, sparse thighs), the sparser side's voxels in the band of
  // the step are core too, and the body stays one component across it.
  std::vector<std::size_t> band_min(bands);
  for (std::size_t b = 0; b < bands; ++b) {
    std::size_t t = std::min(typical, band_typical[b]);
    for (const std::size_t n : {b - 1, b + 1}) {
      if (n < bands && !band_sizes[n].empty()) t = std::min(t, band_typical[n]);
    }
    band_min[b] = std::max(kMinCoreCount,
                           static_cast<std::size_t>(std::ceil(kCoreShareOfTypical * double(t))));
  }
  v.core.resize(cells);
  for (std::size_t c = 0; c < cells; ++c) v.core[c] = sizes[c] >= band_min[band_of(c)];
}

// The components of the core voxels (26-neighbourhood), and their points' moments.
void join_core(Voxels& v) {
  const std::size_t cells = v.cells;
  for (std::size_t c = 0; c < cells; ++c) {
    if (!v.core[c]) continue;
    for_neighbours(v.grid, static_cast<std::int32_t>(c), [&](std::int32_t n) {
      if (v.core[cell_index(n)]) v.uf.unite_smaller(static_cast<std::int32_t>(c), n);
    });
  }

  // Per component (by root): points and horizontal moments.
  v.stats.resize(cells);
  for (std::size_t c = 0; c < cells; ++c) {
    if (!v.core[c]) continue;
    Stats& s = v.stats[cell_index(v.uf.find(static_cast<std::int32_t>(c)))];
    for (const std::uint32_t id : v.grid.points(static_cast<std::int32_t>(c))) s.add(v.pos[id]);
  }
}

// Whether the points of component `root` fill kMinSectorsSeen sectors about their centroid.
bool surrounds_its_axis(Voxels& v, std::int32_t root) {
  const auto& pos = v.pos;
  const Stats& s = v.stats[cell_index(root)];
  const double mx = s.sx / s.n, my = s.sy / s.n;
  std::array<double, kSectors> in_sector{};
  for (std::size_t c = 0; c < v.cells; ++c) {
    if (!v.core[c] || v.uf.find(static_cast<std::int32_t>(c)) != root) continue;
    for (const std::uint32_t id : v.grid.points(static_cast<std::int32_t>(c))) {
      const double a = std::atan2(pos[id].y() - my, pos[id].x() - mx);  // [-pi, pi]
      const auto k = static_cast<std::size_t>((a + kPi) / (2.0 * kPi) * kSectors);
      in_sector[std::min(k, kSectors - 1)] += 1.0;
    }
  }
  std::size_t filled = 0;
  for (const double n : in_sector) filled += n >= kMinSectorShare * s.n;
  return filled >= kMinSectorsSeen;
}

// The body's component (its root), or -1.
std::int32_t find_body(Voxels& v) {
  // Candidates by score, best first; the body is the first that surrounds its axis.
  std::vector<std::pair<double, std::int32_t>> candidates;
  for (std::size_t c = 0; c < v.cells; ++c) {
    const Stats& s = v.stats[c];
    if (s.n == 0) continue;
    const double r = s.rms_radius();
    if (r < kMinBodyRadiusMm || r > kMaxBodyRadiusMm) continue;
    candidates.emplace_back(s.n / ((r + kCompactnessMm) * (r + kCompactnessMm)),
                            static_cast<std::int32_t>(c));
  }
  std::sort(candidates.begin(), candidates.end(), std::greater<>());
  std::int32_t body = -1;
  for (std::size_t i = 0; i < std::min(candidates.size(), kMaxCandidates) && body < 0; ++i) {
    if (surrounds_its_axis(v, candidates[i].second)) body = candidates[i].second;
  }
  return body;
}

// The body's neighbourhood: its voxels grown by kFootprintDilation in every direction;
// components mostly inside it are taken in (kept and on the frontier). Not its columns: a
// strip of booth wall within the columns of a hand stands there over the whole height, above
// the head too (issue 11, case 9: a 2.3 m body's hands 40 mm from the wall kept 915 wall
// points).
void take_in_near_body(Voxels& v, std::int32_t body, std::vector<bool>& kept_cell,
                       std::vector<std::int32_t>& frontier) {
  const CellGrid& grid = v.grid;
  const std::size_t cells = v.cells;
  std::unordered_set<std::uint64_t> near_body;
  for (std::size_t c = 0; c < cells; ++c) {
    if (!v.core[c] || v.uf.find(static_cast<std::int32_t>(c)) != body) continue;
    const Eigen::Vector3i& k = grid.coord(static_cast<std::int32_t>(c));
    for (int dx = -kFootprintDilation; dx <= kFootprintDilation; ++dx) {
      for (int dy = -kFootprintDilation; dy <= kFootprintDilation; ++dy) {
        for (int dz = -kFootprintDilation; dz <= kFootprintDilation; ++dz) {
          near_body.insert(key3(k.x() + dx, k.y() + dy, k.z() + dz));
        }
      }
    }
  }
  std::vector<double> inside(cells, 0.0);
  for (std::size_t c = 0; c < cells; ++c) {
    if (!v.core[c]) continue;
    const Eigen::Vector3i& k = grid.coord(static_cast<std::int32_t>(c));
    if (near_body.count(key3(k.x(), k.y(), k.z()))) {
      inside[cell_index(v.uf.find(static_cast<std::int32_t>(c)))] += double(v.sizes[c]);
    }
  }
  for (std::size_t c = 0; c < cells; ++c) {
    if (!v.core[c]) continue;
    const std::size_t r = cell_index(v.uf.find(static_cast<std::int32_t>(c)));
    if (inside[r] >= kTakeInShare * v.stats[r].n) {
      kept_cell[c] = true;
      frontier.push_back(static_cast<std::int32_t>(c));
    }
  }
}

// Grow into sparse voxels: kGrowSteps voxels from the frontier.
void grow_into_sparse(const Voxels& v, std::vector<bool>& kept_cell,
                      std::vector<std::int32_t>& frontier) {
  for (int step = 0; step < kGrowSteps && !frontier.empty(); ++step) {
    std::vector<std::int32_t> next;
    for (const std::int32_t c : frontier) {
      for_neighbours(v.grid, c, [&](std::int32_t n) {
        if (!v.core[cell_index(n)] && !kept_cell[cell_index(n)]) {
          kept_cell[cell_index(n)] = true;
          next.push_back(n);
        }
      });
    }
    frontier.swap(next);
  }
}

// Which of `ids` are connected to the body (see the top of the file).
std::vector<bool> connected_to_body(const std::vector<Eigen::Vector3d>& pos, const Ids& ids) {
  std::vector<bool> keep(ids.size(), false);
  if (ids.empty()) return keep;
  Voxels v(pos, ids);
  find_core(v);
  join_core(v);
  const std::int32_t body = find_body(v);

  std::vector<bool> kept_cell(v.cells, false);
  if (body < 0) {
    // No core voxel at all (a handful of points): nothing to tell apart here. Core
    // voxels but none of them body-like (an empty booth): nothing is kept.
    if (std::none_of(v.core.begin(), v.core.end(), [](bool c) { return c; })) {
      std::fill(keep.begin(), keep.end(), true);
    }
    return keep;
  }

  std::vector<std::int32_t> frontier;
  take_in_near_body(v, body, kept_cell, frontier);
  take_in_sparse_sides(pos, v.grid, v.sizes, kept_cell, frontier);
  grow_into_sparse(v, kept_cell, frontier);

  for (std::size_t k = 0; k < ids.size(); ++k)
    keep[k] = kept_cell[cell_index(v.grid.cell_of_input(k))];
  return keep;
}

}  // namespace

SpatialResult remove_walls_and_floor(const std::vector<Eigen::Vector3d>& positions,
                                     const Ids& alive) {
  SpatialResult out;
  const Floor floor = find_floor(positions, alive);
  out.floor_fit = floor.fit;
  Ids rest;
  rest.reserve(alive.size());
  for (std::size_t k = 0; k < alive.size(); ++k) {
    if (floor.removed[k]) {
      ++out.floor;
    } else {
      rest.push_back(alive[k]);
    }
  }
  const std::vector<bool> keep = connected_to_body(positions, rest);
  out.kept.reserve(rest.size());
  for (std::size_t k = 0; k < rest.size(); ++k) {
    if (keep[k]) {
      out.kept.push_back(rest[k]);
    } else {
      ++out.walls;
    }
  }
  return out;
}

}  // namespace bodyskin::clean_detail
