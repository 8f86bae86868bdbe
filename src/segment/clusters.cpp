// Steps 2 and 3 of segment_body: the clusters of each slice and the links between slices.
//
// Clusters: in each slice the points are grouped by exact single linkage in 2D with a gap
// g scaled to the scan's point spacing (initial_gap): a leg, an arm or the torso is one
// cluster, two limbs further apart than g are two. The points are binned into grid cells
// of side g / sqrt(2), so that a cell's points are one cluster and a pair closer than g
// lies in cells at most kCellReach apart; cells are linked by any pair of their points
// closer than g.
//
// Links: a cluster is linked to the clusters of the slice below that have a point closer
// than g to one of its points; a small cap with nothing close below (the top of the head,
// whose slices shrink fast) is linked to the cluster below whose disc holds its centroid.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <optional>
#include <utility>
#include <vector>

#include "segment/segment_steps.h"

namespace bodyskin::segment_steps {
namespace {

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
// Local spacing (spacing_scales): kLocalSamplesPerSample slices sampled in the stride of
// the scan's estimate, each with its own p90; a slice's neighbourhood's is the widest of
// those within kLocalWindowMm (a sampled slice with fewer distances than kLocalMinPoints
// tells none). Where that is over kLocalWiden times the scan's, the slice's gap is widened
// to suit it; under 1 / kLocalNarrow times, narrowed; between, the scan's holds (measured on
// uniform body-line scans of the four bodies: 0.83-1.57 times the scan's, the highest at
// the calves and the soles, where a wider gap joins nothing).
constexpr int kLocalSamplesPerSample = 3;
constexpr double kLocalWindowMm = 30.0;
constexpr int kLocalMinPoints = 8;
constexpr double kLocalWiden = 1.5;
constexpr double kLocalNarrow = 2.0;
// Share of a slice's mean points per cell below which a cell links to no other (issue 11
// case 8: at 49 M points the kept outliers joined the thighs 25 mm below the crotch).
constexpr double kMinLinkShare = 0.1;
// Fragments (join_fragments): where one side of a slice is sampled ten times more sparsely
// than the other (a capture dense in front), the slice's gap is its dense side's and the
// sparse side's points, further apart than that, fall apart into clusters of a point or
// two; they chained into branches of their own (1038 on a capture dense behind, 83 on the
// dense scan), one of which was taken for an arm ("an arm joins the torso at 50 % of the
// height"). A cluster of fewer than kFragmentShare of the slice's largest's points joins the
// nearest within kFragmentReach gaps.
constexpr double kFragmentShare = 0.05;
constexpr double kFragmentReach = 3.0;

constexpr std::int64_t kKeyRow = 4294967296LL, kKeyBias = 2147483648LL;
Key make_key(std::int64_t ix, std::int64_t iy) { return ix * kKeyRow + (iy + kKeyBias); }
std::int32_t cell_coord(double v, double cell) {
  return static_cast<std::int32_t>(std::floor(std::clamp(v / cell, -1e9, 1e9)));
}
// Cross-slice links keep a table of the cluster pairs found while it has at most this
// many entries.
constexpr std::int64_t kMaxLinkTable = 1 << 16;

// Calls f(cell index) for each cell of slice k that may hold a point closer than `gap` to
// one in cell (ix, iy), cells being `side` wide: the 5 x 5 block less its corners when the
// gap is the cells' diagonal (the corner cells are at least that far), wider for a wider gap.
template <class F>
void for_near_cells(const Tree& t, int k, std::int64_t ix, std::int64_t iy, double side, double gap,
                    F&& f) {
  const auto first = t.cells.begin() + t.slice_first_cell[k];
  const auto last = t.cells.begin() + t.slice_first_cell[k + 1];
  const double limit = gap / side;  // in cells
  const auto reach = static_cast<std::int64_t>(std::floor(limit)) + 1;
  for (std::int64_t dx = -reach; dx <= reach; ++dx) {
    // Two points in cells dx apart are more than (|dx| - 1) cells apart in x.
    const double across = static_cast<double>(std::max<std::int64_t>(0, std::abs(dx) - 1));
    const double rest2 = limit * limit * (1.0 - 1e-6) - across * across;
    if (rest2 <= 0) continue;
    const auto ry = static_cast<std::int64_t>(std::floor(std::sqrt(rest2))) + 1;
    const Key lo = make_key(ix + dx, iy - ry), hi = make_key(ix + dx, iy + ry);
    auto it = std::lower_bound(first, last, lo, [](const Cell& c, Key v) { return c.key < v; });
    for (; it != last && it->key <= hi; ++it) f(static_cast<int>(it - t.cells.begin()));
  }
}

}  // namespace

namespace {

// In-slice nearest-neighbour distances of q's points (sorted by x here), appended to nn.
void nearest_distances(std::vector<Eigen::Vector2d>& q, std::vector<double>& nn) {
  if (q.size() < 2) return;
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

double p90(std::vector<double>& v) {
  const auto at = static_cast<std::ptrdiff_t>(0.9 * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + at, v.end());
  return v[static_cast<std::size_t>(at)];
}

// The points of every stride-th slice (2D), by sampled slice.
std::vector<std::vector<Eigen::Vector2d>> sample_slices(const std::vector<Eigen::Vector3d>& p,
                                                        const Slicing& s, int stride) {
  std::vector<std::vector<Eigen::Vector2d>> sample(static_cast<std::size_t>(s.count / stride + 1));
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (s.index[i] % stride == 0)
      sample[static_cast<std::size_t>(s.index[i] / stride)].push_back(p[i].head<2>());
  }
  return sample;
}

}  // namespace

double spacing_p90(const std::vector<Eigen::Vector3d>& p, const Slicing& s) {
  const int stride = std::max(1, s.count / kSpacingSampleSlices);
  auto sample = sample_slices(p, s, stride);
  std::vector<double> nn;
  for (auto& q : sample) nearest_distances(q, nn);
  if (nn.empty()) return kMinGapMm / kGapPerSpacing;
  return p90(nn);
}

std::vector<double> spacing_scales(const std::vector<Eigen::Vector3d>& p, const Slicing& s,
                                   double scan, double height) {
  std::vector<double> scale(static_cast<std::size_t>(s.count), 1.0);
  const int stride = std::max(1, s.count / (kSpacingSampleSlices * kLocalSamplesPerSample));
  auto sample = sample_slices(p, s, stride);
  std::vector<std::vector<double>> own(sample.size());
  for (std::size_t j = 0; j < sample.size(); ++j) nearest_distances(sample[j], own[j]);
  // Each sampled slice's own p90; its neighbourhood's, the widest within the window (where
  // a sparse region meets a dense one, the sparse one's reaches a little into the other).
  const auto n = static_cast<int>(sample.size());
  std::vector<double> mine(sample.size(), -1.0), local(sample.size(), -1.0);
  for (int j = 0; j < n; ++j) {
    if (static_cast<int>(own[j].size()) >= kLocalMinPoints) mine[j] = p90(own[j]);
  }
  const int reach = std::max(1, static_cast<int>(std::lround(kLocalWindowMm / (s.step * stride))));
  for (int j = 0; j < n; ++j) {
    for (int i = std::max(0, j - reach); i <= std::min(n - 1, j + reach); ++i)
      local[j] = std::max(local[j], mine[i]);
  }
  const double gap = initial_gap(scan, height);
  for (int k = 0; k < s.count; ++k) {
    const int j = std::min(n - 1, (k + stride / 2) / stride);
    if (local[j] < 0) continue;
    const double r = local[j] / scan, own_gap = initial_gap(local[j], height) / gap;
    if (r > kLocalWiden) scale[static_cast<std::size_t>(k)] = std::max(1.0, own_gap);
    if (r < 1.0 / kLocalNarrow) scale[static_cast<std::size_t>(k)] = std::min(1.0, own_gap);
  }
  return scale;
}

double initial_gap(double spacing, double height) {
  return std::clamp(std::min(kGapPerSpacing * spacing, kGapPerHeight * height), kMinGapMm,
                    kMaxGapMm);
}

double initial_gap(const std::vector<Eigen::Vector3d>& p, const Slicing& s, double height) {
  return initial_gap(spacing_p90(p, s), height);
}

std::optional<double> wider_gap(double gap) {
  if (gap >= kMaxGapMm) return std::nullopt;
  return std::min(kMaxGapMm, kGapGrowth * gap);
}

namespace {

// Each fragment of slice k (a cluster of fewer than kFragmentShare of the slice's largest's
// points) joins the cluster of the nearest point outside it within kFragmentReach gaps (at
// most kMaxGapMm), if any. One pick per fragment, so two clusters that are not fragments
// never join through them (the picks form trees, each ending at one cluster or at two
// fragments that pick each other).
void join_fragments(const Tree& t, int k, double side, double gap, UnionFind& uf) {
  const int c0 = t.slice_first_cell[k], c1 = t.slice_first_cell[k + 1];
  std::vector<int> count(static_cast<std::size_t>(c1 - c0), 0);
  int largest = 0;
  for (int c = c0; c < c1; ++c) {
    int& n = count[static_cast<std::size_t>(uf.find(c) - c0)];
    n += t.cells[c].end - t.cells[c].first;
    largest = std::max(largest, n);
  }
  const double fragment = kFragmentShare * largest;
  const double reach = std::min(kMaxGapMm, kFragmentReach * gap);
  std::vector<double> best(count.size(), reach * reach);
  std::vector<int> pick(count.size(), -1);
  for (int c = c0; c < c1; ++c) {
    const int r = uf.find(c);
    if (count[static_cast<std::size_t>(r - c0)] >= fragment) continue;
    const Cell& a = t.cells[c];
    double& b = best[static_cast<std::size_t>(r - c0)];
    for_near_cells(t, k, a.ix, a.iy, side, reach, [&](int d) {
      if (uf.find(d) == r) return;
      const Cell& o = t.cells[d];
      for (int i = a.first; i < a.end; ++i) {
        for (int j = o.first; j < o.end; ++j) {
          const double d2 = (t.pt(i) - t.pt(j)).squaredNorm();
          if (d2 < b) b = d2, pick[static_cast<std::size_t>(r - c0)] = d;
        }
      }
    });
  }
  for (std::size_t r = 0; r < pick.size(); ++r) {
    if (pick[r] >= 0) uf.unite_into(pick[r], c0 + static_cast<int>(r));
  }
}

// build_clusters' steps, over the tree they build and the grid's cell side.
struct ClusterBuild {
  const std::vector<Eigen::Vector3d>& p;
  const Slicing& s;
  Tree& t;
  double side = 0;  // of the grid cells (mm), set by set_gaps
};

// Whether a point of cell a and one of cell b are closer than sqrt(g2).
bool any_close(const Tree& t, const Cell& a, const Cell& b, double g2) {
  for (int i = a.first; i < a.end; ++i) {
    for (int j = b.first; j < b.end; ++j) {
      if ((t.pt(i) - t.pt(j)).squaredNorm() < g2) return true;
    }
  }
  return false;
}

// Points by slice (counting sort).
void sort_by_slice(ClusterBuild& b) {
  Tree& t = b.t;
  const int slices = b.s.count;
  t.slice_first_point.assign(static_cast<std::size_t>(slices) + 1, 0);
  for (int k : b.s.index) ++t.slice_first_point[static_cast<std::size_t>(k) + 1];
  for (int k = 0; k < slices; ++k) t.slice_first_point[k + 1] += t.slice_first_point[k];
  t.pt_index.resize(b.p.size());  // by slice here; by slice, then cell below
  std::vector<int> next(t.slice_first_point.begin(), t.slice_first_point.end() - 1);
  for (std::size_t i = 0; i < b.p.size(); ++i)
    t.pt_index[next[b.s.index[i]]++] = static_cast<int>(i);
}

// The gap, each slice's where `scales` has them, and the cells' side.
void set_gaps(ClusterBuild& b, double gap, const std::vector<double>& scales) {
  Tree& t = b.t;
  const int slices = b.s.count;
  t.gap = gap;
  if (!scales.empty()) {
    t.slice_gap.resize(static_cast<std::size_t>(slices));
    for (int k = 0; k < slices; ++k) {
      t.slice_gap[k] =
          std::clamp(gap * scales[k], std::min(gap, kMinGapMm), std::max(gap, kMaxGapMm));
    }
  }
  // Cells as wide as the narrowest gap's diagonal allows.
  double narrowest = gap;
  for (double v : t.slice_gap) narrowest = std::min(narrowest, v);
  b.side = narrowest / std::numbers::sqrt2 * (1.0 - 1e-9);
}

// Each slice's points sorted by cell; the cells.
void make_cells(ClusterBuild& b) {
  Tree& t = b.t;
  const auto& p = b.p;
  const double side = b.side;
  const int slices = b.s.count;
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
}

// Slice k's cells united in `uf` where any pair of their points is closer than the slice's
// gap, its fragments joined (join_fragments); its sparse cells marked, linking none.
void unite_cells(ClusterBuild& b, int k, UnionFind& uf) {
  Tree& t = b.t;
  const int c0 = t.slice_first_cell[k], c1 = t.slice_first_cell[k + 1];
  // A cell holding fewer than kMinLinkShare of the slice's mean per cell (rounded up)
  // links nothing, here or to the slice below: the outliers a dense scan keeps (a share
  // of its points, one here and one there) would otherwise chain two limbs across their
  // gap. One point while the mean is ten or less (the default density), as before.
  const int points = t.slice_first_point[k + 1] - t.slice_first_point[k];
  const int min_points =
      std::max(1, static_cast<int>(std::ceil(kMinLinkShare * points / std::max(1, c1 - c0))));
  for (int c = c0; c < c1; ++c) t.cells[c].sparse = t.cells[c].end - t.cells[c].first < min_points;
  const double g = t.gap_at(k), g2 = g * g;
  for (int c = c0; c < c1; ++c) {
    const Cell& a = t.cells[c];
    if (a.sparse) continue;
    for_near_cells(t, k, a.ix, a.iy, b.side, g, [&](int d) {
      if (d > c && !t.cells[d].sparse && uf.find(c) != uf.find(d) &&
          any_close(t, a, t.cells[d], g2))
        uf.unite_into(c, d);
    });
  }
  join_fragments(t, k, b.side, g, uf);
}

// Slice k's clusters, one per set of `uf`: each cell's and point's cluster, each cluster's
// count, centroid and radius.
void make_clusters(ClusterBuild& b, int k, UnionFind& uf) {
  Tree& t = b.t;
  const int c0 = t.slice_first_cell[k], c1 = t.slice_first_cell[k + 1];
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

// Clusters: exact single linkage of each slice's points, on the cells: two cells
// are linked by any pair of their points closer than g.
void cluster_slices(ClusterBuild& b) {
  Tree& t = b.t;
  const int slices = b.s.count;
  t.slice_first_cluster.assign(static_cast<std::size_t>(slices) + 1, 0);
  UnionFind uf(t.cells.size());
  for (int k = 0; k < slices; ++k) {
    unite_cells(b, k, uf);
    make_clusters(b, k, uf);
  }
}

// Points of each cluster (CSR over positions in pts).
void list_cluster_points(ClusterBuild& b) {
  Tree& t = b.t;
  const std::size_t nc = t.clusters.size();
  t.cluster_first_point.assign(nc + 1, 0);
  for (int c : t.pt_cluster) ++t.cluster_first_point[static_cast<std::size_t>(c) + 1];
  for (std::size_t c = 0; c < nc; ++c) t.cluster_first_point[c + 1] += t.cluster_first_point[c];
  t.cluster_points.resize(b.p.size());
  std::vector<int> next(t.cluster_first_point.begin(), t.cluster_first_point.end() - 1);
  for (std::size_t i = 0; i < b.p.size(); ++i)
    t.cluster_points[next[t.pt_cluster[i]]++] = static_cast<int>(i);
}

// link_slices' lists, kept from one slice to the next.
struct LinkLists {
  std::vector<std::pair<int, int>> here;  // the links of the slice being linked
  std::vector<char> has_link, linked;
};

// The links of slice k's clusters to those of slice `below` with a point closer than the
// wider of their gaps, into l.here (sorted, each once).
void link_close(const ClusterBuild& b, int k, int below, LinkLists& l) {
  const Tree& t = b.t;
  const int c0 = t.slice_first_cell[k], c1 = t.slice_first_cell[k + 1];
  auto& here = l.here;
  here.clear();
  // Each pair of clusters needs one close pair of points: once linked, their
  // other cells are not compared (a table of the pairs found, or a sorted list
  // when the slices hold very many clusters).
  const int q0 = t.slice_first_cluster[k], nq = t.slice_first_cluster[k + 1] - q0;
  const int b0 = t.slice_first_cluster[below], nb = t.slice_first_cluster[below + 1] - b0;
  const bool table = static_cast<std::int64_t>(nq) * nb <= kMaxLinkTable;
  l.linked.assign(table ? static_cast<std::size_t>(nq) * static_cast<std::size_t>(nb) : 0, 0);
  // Across two slices, the wider of their gaps.
  const double g = std::max(t.gap_at(k), t.gap_at(below)), g2 = g * g;
  for (int c = c0; c < c1; ++c) {
    const Cell& a = t.cells[c];
    if (a.sparse) continue;  // as within a slice: stray points chain parts diagonally too
    for_near_cells(t, below, a.ix, a.iy, b.side, g, [&](int d) {
      const Cell& o = t.cells[d];
      if (o.sparse) return;
      const std::pair<int, int> link(a.cluster, o.cluster);
      char* known =
          table
              ? &l.linked[static_cast<std::size_t>(a.cluster - q0) * static_cast<std::size_t>(nb) +
                          static_cast<std::size_t>(o.cluster - b0)]
              : nullptr;
      if (known ? *known : (!here.empty() && here.back() == link)) return;
      if (!any_close(t, a, o, g2)) return;
      here.push_back(link);
      if (known) *known = 1;
    });
  }
  std::sort(here.begin(), here.end());
  here.erase(std::unique(here.begin(), here.end()), here.end());
}

// Caps: each of slice k's clusters without a link in l.here, linked to the clusters of
// slice `below` whose disc holds its centroid.
void link_caps(const ClusterBuild& b, int k, int below, LinkLists& l) {
  const Tree& t = b.t;
  const int q0 = t.slice_first_cluster[k], q1 = t.slice_first_cluster[k + 1];
  l.has_link.assign(static_cast<std::size_t>(q1 - q0), 0);
  for (const auto& link : l.here) l.has_link[link.first - q0] = 1;
  for (int c = q0; c < q1; ++c) {
    if (l.has_link[c - q0]) continue;
    for (int d = t.slice_first_cluster[below]; d < t.slice_first_cluster[below + 1]; ++d) {
      if ((t.clusters[c].centroid - t.clusters[d].centroid).norm() < t.clusters[d].radius) {
        l.here.emplace_back(c, d);
      }
    }
  }
}

// 3. Links to the previous non-empty slice.
void link_slices(ClusterBuild& b) {
  Tree& t = b.t;
  LinkLists l;
  int below = -1;
  for (int k = 0; k < b.s.count; ++k) {
    if (t.slice_first_cell[k] == t.slice_first_cell[k + 1]) continue;
    if (below >= 0 && k - below <= kMaxSliceGap) {
      link_close(b, k, below, l);
      link_caps(b, k, below, l);
      t.links.insert(t.links.end(), l.here.begin(), l.here.end());
    }
    below = k;
  }
  std::sort(t.links.begin(), t.links.end());
  t.links.erase(std::unique(t.links.begin(), t.links.end()), t.links.end());
}

}  // namespace

// Its parts in sequence (cells, clusters, links), each a step over ClusterBuild.
Tree build_clusters(const std::vector<Eigen::Vector3d>& p, const Slicing& s, double gap,
                    const std::vector<double>& scales) {
  Tree t;
  ClusterBuild b{p, s, t};
  sort_by_slice(b);
  set_gaps(b, gap, scales);
  make_cells(b);
  cluster_slices(b);
  list_cluster_points(b);
  link_slices(b);
  return t;
}

}  // namespace bodyskin::segment_steps
