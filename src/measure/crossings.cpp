#include "measure/crossings.h"

#include <algorithm>
#include <cstdio>
#include <map>

#include "tessellate/tessellate.h"

namespace bodyskin {

void summarize_pairs(SurfaceCrossings& c, const PatchSurface& surface) {
  std::sort(c.pairs.begin(), c.pairs.end());
  c.triangle_pairs = 0;
  std::vector<char> crossing(surface.patches.size(), 0);
  for (const PatchPair& p : c.pairs) {
    c.triangle_pairs += p.triangle_pairs;
    crossing[p.a] = crossing[p.b] = 1;
  }
  c.patches.clear();
  c.middles.clear();
  for (std::size_t p = 0; p < crossing.size(); ++p) {
    if (!crossing[p]) continue;
    c.patches.push_back(static_cast<int>(p));
    c.middles.push_back(patch_point(surface.patches[p].cp, 0.5, 0.5));
  }
}

SurfaceCrossings surface_crossings(const PatchSurface& surface, int n) {
  SurfaceCrossings out;
  out.segments_per_side = n;
  const Tessellation t = tessellate_uniform(surface, n);
  const SelfIntersections x = self_intersections(t.mesh);
  out.refused = x.refused;
  std::map<std::pair<int, int>, int> by_patch;
  for (const auto& [a, b] : x.pairs) {
    const int pa = t.triangle_patch[a], pb = t.triangle_patch[b];
    ++by_patch[{std::min(pa, pb), std::max(pa, pb)}];
  }
  for (const auto& [ab, count] : by_patch) out.pairs.push_back({ab.first, ab.second, count});
  summarize_pairs(out, surface);
  return out;
}

SurfaceCrossings surface_crossings(const PatchSurface& surface, const std::vector<int>& patches,
                                   int n) {
  std::vector<int> local(surface.patches.size(), -1);
  PatchSurface sub;
  for (const int p : patches) {
    if (local[p] >= 0) continue;
    local[p] = static_cast<int>(sub.patches.size());
    sub.patches.push_back(surface.patches[p]);
  }
  std::vector<int> global(sub.patches.size());
  for (std::size_t p = 0; p < local.size(); ++p)
    if (local[p] >= 0) global[local[p]] = static_cast<int>(p);
  sub.adjacency.resize(sub.patches.size());
  for (std::size_t q = 0; q < sub.patches.size(); ++q) {
    for (int s = 0; s < 4; ++s) {
      PatchSide side = surface.adjacency[global[q]][s];
      if (side.patch >= 0) side.patch = local[side.patch];
      if (side.patch < 0) side = PatchSide{};
      sub.adjacency[q][s] = side;
    }
  }
  SurfaceCrossings out = surface_crossings(sub, n);
  for (PatchPair& p : out.pairs) {
    const int a = global[p.a], b = global[p.b];
    p.a = std::min(a, b);
    p.b = std::max(a, b);
  }
  summarize_pairs(out, surface);
  return out;
}

std::vector<std::string> crossing_warnings(const SurfaceCrossings& c, const PatchSurface& surface) {
  if (c.patches.empty()) return {};
  const Eigen::Vector3d& at = c.middles.front();
  char where[96];
  std::snprintf(where, sizeof where, "%.0f, %.0f, %.0f mm", at.x(), at.y(), at.z());
  return {"the surface crosses itself in " + std::to_string(c.patches.size()) + " patches (" +
          std::to_string(c.triangle_pairs) + " crossing triangle pairs; the first in the " +
          to_string(surface.patches[c.patches.front()].segment) + " at " + where +
          "; all in the report's self_intersections): a CAD kernel may refuse booleans, "
          "offsets and shells of the solid"};
}

}  // namespace bodyskin
