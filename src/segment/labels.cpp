// Step 7 of segment_body: labels. Every cluster takes the segment of the limb its branch
// resolves to, cut by slice on the main branch (segment.h); a loose fragment takes that of
// the nearest labelled cluster, in its own slice first; then in the slices each split
// climbed, the main branch's points on the younger limb's side of the line go to it; then
// each point of a fragment takes the segment of the nearest point of a limb's own branch in
// its slice, as split (relabel_fragments); last, the torso's and head's points beyond a
// held-out arm's plane go to the arm.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "segment/segment_steps.h"

namespace bodyskin::segment_steps {
namespace {

// In the climbed slices of an armpit, the main branch's points on the arm's side of
// the line and within this many box half-sizes of the gap are arm.
constexpr double kArmSplitReach = 4.0;

// The segment of each cluster (index_of(Segment)).
std::vector<int> label_clusters(const Parts& parts, const Cuts& cuts) {
  const Tree& t = parts.tree;
  const int slices = parts.slicing.count;
  const std::size_t nc = t.clusters.size();
  std::vector<int> cl_seg(nc, -1);
  for (std::size_t c = 0; c < nc; ++c) {
    const int r = parts.of_cluster(static_cast<int>(c));
    const int k = t.clusters[c].slice;
    if (r < 0) continue;
    Segment s;
    if (r == cuts.left_arm)
      s = Segment::kLeftArm;
    else if (r == cuts.right_arm)
      s = Segment::kRightArm;
    else if (r == parts.limbs.leg)
      s = cuts.other_leg;
    else if (k <= cuts.crotch.slice)
      s = cuts.main_leg;
    else if (k <= cuts.torso_top)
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
          if (parts.of_cluster(d) < 0) continue;
          const double dist = (t.clusters[d].centroid - t.clusters[c].centroid).squaredNorm();
          if (dist < best) {
            best = dist;
            seg = cl_seg[d];
          }
        }
      }
    }
    if (seg < 0)
      seg = index_of(k <= cuts.crotch.slice ? cuts.main_leg
                     : k <= cuts.torso_top  ? Segment::kTorso
                                            : Segment::kHead);
    cl_seg[c] = seg;
  }
  return cl_seg;
}

// The climbed slices of split s: the main branch's points on the young side of the line
// (all of them, or those within kArmSplitReach box half-sizes of the line's point) are
// `young_seg`. pt_seg: per index into pts.
void apply_split(const Parts& parts, const Split& s, Segment young_seg, bool whole_slice,
                 std::vector<std::uint8_t>& pt_seg) {
  const Tree& t = parts.tree;
  if (!s.young_points.empty()) {
    for (const std::vector<int>& slice : s.young_points) {
      for (int i : slice) pt_seg[i] = static_cast<std::uint8_t>(index_of(young_seg));
    }
    return;
  }
  for (int k = s.slice0 + 1; k <= s.slice; ++k) {
    const Eigen::Vector2d& m = s.line_point[static_cast<std::size_t>(k - s.slice0 - 1)];
    for (int c = t.slice_first_cluster[k]; c < t.slice_first_cluster[k + 1]; ++c) {
      if (parts.of_cluster(c) != parts.limbs.main) continue;
      const auto [a0, a1] = t.points(c);
      for (auto it = a0; it != a1; ++it) {
        const Eigen::Vector2d d = t.pt(*it) - m;
        if (!whole_slice && d.norm() > kArmSplitReach * std::max(s.along, s.across)) continue;
        if (d.dot(s.axis) > 0) pt_seg[*it] = static_cast<std::uint8_t>(index_of(young_seg));
      }
    }
  }
}

// Each point of a fragment (a cluster off its limb's own branch: a side branch that folds
// into it, or a loose fragment) takes the segment of the nearest point of a limb's own
// branch in its slice, after the splits: where a scan is sparse on one side (a capture dense
// in front, one point in ten behind) the back's points fall apart into fragments; those
// behind a thigh below the crotch fold into the main branch above it, so they went with the
// main leg, whichever thigh they were on (+47 % on that leg's area). Slices without such a
// point keep the cluster's segment.
void relabel_fragments(const Parts& parts, std::vector<std::uint8_t>& pt_seg) {
  const Tree& t = parts.tree;
  const auto own = [&](int c) { return t.clusters[c].branch == parts.of_cluster(c); };
  std::vector<Labelled> limb;
  for (int k = 0; k < parts.slicing.count; ++k) {
    const int c0 = t.slice_first_cluster[k], c1 = t.slice_first_cluster[k + 1];
    bool fragments = false;
    for (int c = c0; c < c1 && !fragments; ++c) fragments = !own(c);
    if (!fragments) continue;
    limb.clear();
    for (int c = c0; c < c1; ++c) {
      if (!own(c)) continue;
      const auto [a0, a1] = t.points(c);
      for (auto it = a0; it != a1; ++it) limb.push_back({t.pt(*it), *it});
    }
    if (limb.empty()) continue;
    sort_by_x(limb);
    for (int c = c0; c < c1; ++c) {
      if (own(c)) continue;
      const auto [a0, a1] = t.points(c);
      for (auto it = a0; it != a1; ++it) pt_seg[*it] = pt_seg[nearest2(limb, t.pt(*it)).second];
    }
  }
}

}  // namespace

Labels label_points(const Parts& parts, const Cuts& cuts) {
  const Tree& t = parts.tree;
  const std::size_t n = t.pts.size();
  const std::vector<int> cl_seg = label_clusters(parts, cuts);
  std::vector<std::uint8_t> pt_seg(n);
  for (std::size_t i = 0; i < n; ++i)
    pt_seg[i] = static_cast<std::uint8_t>(cl_seg[t.pt_cluster[i]]);
  apply_split(parts, cuts.crotch, cuts.other_leg, true, pt_seg);
  apply_split(parts, cuts.left_armpit, Segment::kLeftArm, false, pt_seg);
  apply_split(parts, cuts.right_armpit, Segment::kRightArm, false, pt_seg);
  relabel_fragments(parts, pt_seg);
  if (cuts.arms_held_out) {
    for (std::size_t i = 0; i < n; ++i) {
      const Segment s = static_cast<Segment>(pt_seg[i]);
      if (s != Segment::kTorso && s != Segment::kHead) continue;
      const Eigen::Vector3d& p = parts.point(static_cast<int>(i));
      const int k = t.clusters[t.pt_cluster[i]].slice;
      if (held_out_arm_point(cuts.left_held, p, k))
        pt_seg[i] = static_cast<std::uint8_t>(index_of(Segment::kLeftArm));
      else if (held_out_arm_point(cuts.right_held, p, k))
        pt_seg[i] = static_cast<std::uint8_t>(index_of(Segment::kRightArm));
    }
  }

  Labels out;
  out.label.resize(n);
  for (auto& r : out.range) r = {std::numeric_limits<int>::max(), -1};
  for (std::size_t i = 0; i < n; ++i) {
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
  return out;
}

}  // namespace bodyskin::segment_steps
