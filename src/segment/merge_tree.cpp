// Step 4 of segment_body: the merge tree (a Reeb graph of the height). Sweeping from the
// floor up, a cluster linked to nothing below is the birth of a branch (a foot, a
// fingertip, a fragment); a cluster linked to two branches merges them, and the younger
// one (born higher) dies into the elder (the elder rule of persistent homology). A piece
// that never joins the body (a forearm whose slices lost their links to the elbow) is
// bridged to the nearest cluster at most kBridgeMm above its top, closer than
// kBridgeGaps * g, and the sweep is run again.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include "segment/segment_steps.h"

namespace bodyskin::segment_steps {
namespace {

// Bridging of pieces that never join the body.
constexpr double kBridgeMm = 30.0;
constexpr double kBridgeGaps = 3.0;
constexpr int kBridgeRounds = 3;

}  // namespace

// All merges of a slice are made before its clusters are given their branches, so that a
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

int find_main(const Tree& t) {
  const auto& br = t.branches;
  int m = -1;
  for (int b = 0; b < static_cast<int>(br.size()); ++b) {
    if (br[b].death < 0 && (m < 0 || br[b].points > br[m].points)) m = b;
  }
  return m;
}

bool bridge(Tree& t, int main_branch, double step) {
  const int reach = std::max(1, static_cast<int>(std::ceil(kBridgeMm / step)));
  std::vector<std::pair<int, int>> added;
  for (int b = 0; b < static_cast<int>(t.branches.size()); ++b) {
    if (b == main_branch || t.branches[b].death >= 0) continue;
    const int k = t.branches[b].top;
    const double limit2 = (kBridgeGaps * t.gap_at(k)) * (kBridgeGaps * t.gap_at(k));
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

Tree build_tree(const std::vector<Eigen::Vector3d>& p, const Slicing& s, double gap,
                const std::vector<double>& scales) {
  Tree t = build_clusters(p, s, gap, scales);
  sweep(t);
  for (int round = 0; round < kBridgeRounds && bridge(t, find_main(t), s.step); ++round) sweep(t);
  return t;
}

}  // namespace bodyskin::segment_steps
