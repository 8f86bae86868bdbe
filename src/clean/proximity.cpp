// Stage 3 of the clean (paper section 3.3): "a series of more complicated
// proximity-based operations follow in order to reject the remaining, high intensity
// outliers".
//
// What is left after stages 1 and 2 is the body plus outliers floating near it (the
// simulator's lie 5-40 mm off the skin, in their slice, mostly towards the camera). A
// nearest-neighbour distance alone does not separate them well: a body-line scan is
// anisotropic (points ~1-30 mm apart along a slice, slices 5-10 mm apart), so a body
// point where a single camera sees the skin, or at the top of a shoulder where the
// outline moves between slices, has its nearest neighbour 15-20 mm away, as far as an
// outlier 15 mm off the skin. What tells them apart is the distance to the surface
// the neighbours describe.
//
// So, in two passes (the defaults are ProximityParams' in clean_stages.h):
//   reference  the points are judged against the scan itself, or, when a typical
//              point has more than 2 x 80 others within R (a dense scan: ~700 at 5M
//              points, ~7000 at 50M), against one point in `thin` of it (picked by a
//              hash of the id), thin chosen so that ~80 remain within R. The outliers
//              are a fixed share of the points (the simulator's 0.3 %), so their own
//              density grows with the scan's: at 5M points an outlier has ~4 others
//              within 15 mm, enough to make a "surface" of their own and vouch for each
//              other (half of them stayed, area +4 %, one leg +18 %). Thinned, a dense
//              scan looks to both passes like one at the default density, and the
//              plane test costs the same per point (a 49M-point scan: clean 146 s ->
//              15 s).
//   suspects   points with fewer than max(1, 10 % of the typical count) reference
//              points within tau = max(6 mm, 1.5 x spacing), where spacing is the
//              scan's median nearest-neighbour distance (5 mm at the paper's 5 mm
//              step, 0.4-0.7 mm for 5-50M points). Most body points have them (the next
//              slice, the next LED): they are kept at the cost of a look into their
//              own cell. Everything farther than tau from the surface is a
//              suspect; so are 3 % of the body points at a 5 mm step, a third at
//              10 mm (where slices are farther apart than tau).
//   plane test a suspect's neighbours within R = max(15 mm, 5 x spacing), excluding
//              itself; least-squares plane (PCA), refitted without the neighbours more
//              than 3 robust sigmas off it (another outlier nearby). The suspect is an
//              outlier when its distance to the plane exceeds max(6 mm, 3.5 sigma),
//              sigma the RMS distance of the neighbours used to their plane (noise,
//              curvature, or both sides of a thin part such as a hand all widen it).
//              Neighbours on a line (a single slice) give the distance to the line.
//   too few    with fewer than max(5, 10 % of the typical count) neighbours within R (none:
//   isolated, an outlier) the
//              suspect is judged by its 8 nearest within 2R that are not suspects
//              themselves (all points if there are not 5 such): the last points of a
//              sparse edge, such as the lowest slice of a foot, find the surface they
//              belong to, and an outlier next to another outlier (common: outliers
//              are 1 % of the body points and each body point has ~80 others within
//              R) finds the skin rather than its partner.
// Why these numbers: R = 5 spacings holds ~20-80 neighbours (a plane well determined;
// at 3 spacings, 0.2-1 % of the body is lost at a 10 mm step); 3.5 sigma keeps 99.95 %
// of a Gaussian noise; 6 mm is 2-6 noise sigmas (1-3 mm): outliers closer to the skin
// than that stay, and are harmless to the later stages, which take medians per sector.
// Pairs of outliers within tau of each other are not suspects and stay.
//
// Cost: one hashed grid of the reference with cells of side R, so all neighbours within
// R of a point lie in its 27 cells; body points mostly stop at their own cell. O(n).
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "clean/cell_grid.h"
#include "clean/clean_stages.h"

namespace bodyskin::clean_detail {
namespace {

// The spacing is the median over about this many points, evenly spread in scan order.
constexpr std::size_t kSpacingSamples = 1000;
constexpr std::size_t kMaxSpacingScan = 1024;
// The typical count of neighbours within tau is counted up to this (a 1M-point scan
// has ~30).
constexpr std::size_t kMaxTypicalCount = 1 << 14;
// Neighbours whose plane is a line: the middle eigenvalue below this share of the
// largest.
constexpr double kCollinearRatio = 0.01;
// The refit keeps the neighbours within this many robust sigmas of the first plane.
constexpr double kInlierSigmas = 3.0;
// A suspect with too few neighbours within R is judged by its nearest this many within
// 2R: enough for a plane, few enough to keep the patch small (a patch 2R wide on an arm
// is too curved to judge by).
constexpr std::size_t kWideNeighbours = 8;

// Nearest-neighbour distance of positions[id] among the points of `grid` in its 27
// cells (exact up to the cell size; larger distances come back as the cell size). For
// the spacing estimate only: at most kMaxSpacingScan points of a cell are looked at,
// so that a degenerate cloud (everything in a few cells) stays linear.
double nearest_distance(const CellGrid& grid, const std::vector<Eigen::Vector3d>& pos,
                        std::uint32_t id, std::int32_t cell) {
  const Eigen::Vector3d& p = pos[id];
  double best = grid.cell_mm() * grid.cell_mm();
  const Eigen::Vector3i& k = grid.coord(cell);
  for (int dx = -1; dx <= 1; ++dx) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dz = -1; dz <= 1; ++dz) {
        const std::int32_t c = grid.find({k.x() + dx, k.y() + dy, k.z() + dz});
        if (c < 0) continue;
        const std::span<const std::uint32_t> in_cell = grid.points(c);
        for (const std::uint32_t j : in_cell.first(std::min(in_cell.size(), kMaxSpacingScan))) {
          if (j != id) best = std::min(best, (pos[j] - p).squaredNorm());
        }
      }
    }
  }
  return std::sqrt(best);
}

// How many points of `grid` other than `id` lie within `radius` (at most the grid's
// cell) of p = positions[id], counting up to `cap`: p's own cell first (a body point
// mostly has its neighbours there), then the 26 around it.
std::size_t count_within(const CellGrid& grid, const std::vector<Eigen::Vector3d>& pos,
                         std::uint32_t id, double radius, std::size_t cap) {
  const Eigen::Vector3d& p = pos[id];
  const double r2 = radius * radius;
  std::size_t found = 0;
  const Eigen::Vector3i k = grid.coord_of(p);
  const auto count_cell = [&](const Eigen::Vector3i& c) {
    const std::int32_t cell = grid.find(c);
    if (cell < 0) return false;
    for (const std::uint32_t j : grid.points(cell)) {
      if (j != id && (pos[j] - p).squaredNorm() <= r2 && ++found >= cap) return true;
    }
    return false;
  };
  if (count_cell(k)) return found;
  for (int dx = -1; dx <= 1; ++dx) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dz = -1; dz <= 1; ++dz) {
        if ((dx != 0 || dy != 0 || dz != 0) && count_cell({k.x() + dx, k.y() + dy, k.z() + dz}))
          return found;
      }
    }
  }
  return found;
}

// Which points the thinned reference keeps (clean_stages.h).
std::uint64_t thinning_hash(std::uint64_t k) { return splitmix64_mix(k); }

struct PlaneFit {
  double offset;  // of the suspect (the origin) from the plane, or from the line
  double sigma;   // RMS distance of the points used from it
};

// Least-squares plane of the points d[i] for which use(i), relative to the suspect.
// Precondition: at least one point used.
template <class Use>
PlaneFit fit_plane(const std::vector<Eigen::Vector3d>& d, Use&& use, Eigen::Vector3d& normal,
                   Eigen::Vector3d& mean) {
  std::size_t n = 0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (!use(i)) continue;
    ++n;
    sum += d[i];
    outer += d[i] * d[i].transpose();
  }
  mean = sum / double(n);
  const Eigen::Matrix3d cov = outer / double(n) - mean * mean.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(cov);
  const Eigen::Vector3d lambda = eig.eigenvalues().cwiseMax(0.0);  // ascending
  normal = eig.eigenvectors().col(0);
  if (lambda(1) < kCollinearRatio * lambda(2)) {
    // Points on a line: the distance to the line, and no plane normal.
    const Eigen::Vector3d axis = eig.eigenvectors().col(2);
    normal.setZero();
    return {(mean - mean.dot(axis) * axis).norm(), std::sqrt(lambda(0) + lambda(1))};
  }
  return {std::abs(normal.dot(mean)), std::sqrt(lambda(0))};
}

// The offset a suspect may have from its neighbours' plane and still be skin.
double allowed_offset(const PlaneFit& fit, const ProximityParams& params) {
  return std::max(params.min_offset_mm, params.offset_sigmas * fit.sigma);
}

// The points of `grid` other than `id` within `radius` (at most `span` cells away) of
// positions[id], relative to it (no cancellation in the fit), into d.
void gather(const CellGrid& grid, const std::vector<Eigen::Vector3d>& pos, std::uint32_t id,
            double radius, int span, std::vector<Eigen::Vector3d>& d,
            const std::vector<bool>* skip = nullptr) {
  const Eigen::Vector3d& p = pos[id];
  const double r2 = radius * radius;
  d.clear();
  const Eigen::Vector3i k = grid.coord_of(p);
  for (int dx = -span; dx <= span; ++dx) {
    for (int dy = -span; dy <= span; ++dy) {
      for (int dz = -span; dz <= span; ++dz) {
        const std::int32_t c = grid.find({k.x() + dx, k.y() + dy, k.z() + dz});
        if (c < 0) continue;
        for (const std::uint32_t j : grid.points(c)) {
          const Eigen::Vector3d v = pos[j] - p;
          if (j != id && v.squaredNorm() <= r2 && !(skip && (*skip)[j])) d.push_back(v);
        }
      }
    }
  }
}

// The plane test of a suspect (see the top of the file): true when it is an outlier.
// The grid's cells are `radius` wide. `d` is scratch space.
bool off_the_surface(const CellGrid& grid, const std::vector<Eigen::Vector3d>& pos,
                     std::uint32_t id, double radius, const ProximityParams& params,
                     const std::vector<bool>& suspect, std::vector<Eigen::Vector3d>& d) {
  gather(grid, pos, id, radius, 1, d);
  if (d.size() < params.min_neighbours) {
    // Too few for a plane: an outlier near the edge of the sphere (or next to another
    // outlier), or the last points of a sparse edge (the lowest slice of a foot, seen
    // by one or two LEDs). Twice as far there is surface enough for either: the points
    // that are not suspects themselves (so that a second outlier cannot vouch for the
    // first), or all when there are too few of those; none, and it is isolated.
    if (d.empty()) return true;
    gather(grid, pos, id, 2.0 * radius, 2, d, &suspect);
    if (d.size() < params.min_neighbours) gather(grid, pos, id, 2.0 * radius, 2, d);
    if (d.size() < params.min_neighbours) return true;
    const std::size_t keep = std::min(d.size(), kWideNeighbours);
    std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(keep - 1), d.end(),
                     [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
                       return a.squaredNorm() < b.squaredNorm();
                     });
    d.resize(keep);
  }
  Eigen::Vector3d normal, mean;
  PlaneFit fit = fit_plane(
      d, [](std::size_t) { return true; }, normal, mean);
  if (normal.isZero()) return fit.offset > allowed_offset(fit, params);

  // Refit without the neighbours far off the first plane (other outliers nearby pull
  // the plane and widen sigma, hiding the suspect): at most kInlierSigmas robust sigmas
  // (MAD) away, and never closer than min_offset_mm.
  std::vector<double> residual(d.size());
  for (std::size_t i = 0; i < d.size(); ++i) residual[i] = std::abs(normal.dot(d[i] - mean));
  std::vector<double> sorted = residual;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2),
                   sorted.end());
  const double keep_within =
      std::max(params.min_offset_mm, kInlierSigmas * kMadToSigma * sorted[sorted.size() / 2]);
  std::size_t inliers = 0;
  for (const double r : residual) inliers += r <= keep_within;
  if (inliers >= params.min_neighbours && inliers < d.size()) {
    fit = fit_plane(
        d, [&](std::size_t i) { return residual[i] <= keep_within; }, normal, mean);
  }
  return fit.offset > allowed_offset(fit, params);
}

}  // namespace

ProximityResult remove_outliers(const std::vector<Eigen::Vector3d>& positions, const Ids& alive,
                                const ProximityParams& params) {
  ProximityResult out;
  if (alive.size() < 2) {
    out.kept = alive;
    return out;
  }

  // The scan's spacing, on a grid of the smallest radius.
  double radius = params.min_radius_mm;
  CellGrid grid(positions, alive, radius);
  std::vector<double> nn;
  const std::size_t stride = std::max<std::size_t>(1, alive.size() / kSpacingSamples);
  for (std::size_t k = 0; k < alive.size(); k += stride) {
    nn.push_back(nearest_distance(grid, positions, alive[k], grid.cell_of_input(k)));
  }
  std::nth_element(nn.begin(), nn.begin() + static_cast<std::ptrdiff_t>(nn.size() / 2), nn.end());
  const double spacing = nn[nn.size() / 2];
  if (params.radius_spacings * spacing > radius) {
    radius = params.radius_spacings * spacing;
    grid = CellGrid(positions, alive, radius);
  }
  const double suspect =
      std::min(radius, std::max(params.min_suspect_mm, params.suspect_spacings * spacing));
  out.spacing_mm = spacing;
  out.radius_mm = radius;

  // The median count of `grid`'s points within `within` of the sampled points.
  const auto typical_count = [&](const CellGrid& g, double within) {
    std::vector<std::size_t> counts;
    for (std::size_t k = 0; k < alive.size(); k += stride) {
      counts.push_back(count_within(g, positions, alive[k], within, kMaxTypicalCount));
    }
    std::nth_element(counts.begin(),
                     counts.begin() + static_cast<std::ptrdiff_t>(counts.size() / 2), counts.end());
    return counts[counts.size() / 2];
  };

  // The reference the points are judged against: every point, or in a dense scan one in
  // `thin` of them (chosen by a hash of the id, so without a pattern of the scan's
  // order), to keep about kPlaneNeighbours within R.
  const std::size_t thin =
      std::max<std::size_t>(1, typical_count(grid, radius) / params.plane_neighbours);
  out.thinning = thin;
  if (thin > 1) {
    Ids reference;
    reference.reserve(alive.size() / thin + 1);
    for (const std::uint32_t id : alive) {
      if (thinning_hash(id) % thin == 0) reference.push_back(id);
    }
    grid = CellGrid(positions, reference, radius);
  }

  // The counts a point needs (clean_stages.h): within tau not to be a suspect, within R
  // for a plane; shares of the typical counts in the reference.
  out.typical_neighbours = typical_count(grid, suspect);
  out.typical_plane_neighbours = typical_count(grid, radius);
  const std::size_t wanted = std::max<std::size_t>(
      1, static_cast<std::size_t>(params.suspect_count_share * double(out.typical_neighbours)));
  out.suspect_neighbours = wanted;
  ProximityParams scaled = params;
  scaled.min_neighbours = std::max(
      params.min_neighbours,
      static_cast<std::size_t>(params.plane_count_share * double(out.typical_plane_neighbours)));
  out.min_plane_neighbours = scaled.min_neighbours;

  // Pass 1: the suspects (by point id too, for the neighbour lookups of pass 2).
  std::vector<bool> suspect_id(positions.size(), false), suspect_k(alive.size(), false);
  for (std::size_t k = 0; k < alive.size(); ++k) {
    if (count_within(grid, positions, alive[k], suspect, wanted) < wanted) {
      suspect_id[alive[k]] = suspect_k[k] = true;
      ++out.suspects;
    }
  }
  // Pass 2: the plane test.
  out.kept.reserve(alive.size());
  std::vector<Eigen::Vector3d> scratch;
  for (std::size_t k = 0; k < alive.size(); ++k) {
    const std::uint32_t id = alive[k];
    const bool outlier =
        suspect_k[k] && off_the_surface(grid, positions, id, radius, scaled, suspect_id, scratch);
    if (outlier) {
      ++out.outliers;
    } else {
      out.kept.push_back(id);
    }
  }
  return out;
}

}  // namespace bodyskin::clean_detail
