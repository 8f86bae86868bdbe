#include "core/quad_mesh.h"

#include <algorithm>

namespace bodyskin {

std::vector<std::vector<int>> vertex_neighbours(const QuadMesh& m) {
  std::vector<std::vector<int>> nb(m.vertices.size());
  for (const auto& q : m.quads) {
    for (int k = 0; k < 4; ++k) {
      const int a = q[k], b = q[(k + 1) % 4];
      if (a == b) continue;
      nb[a].push_back(b);
      nb[b].push_back(a);
    }
  }
  for (auto& v : nb) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  }
  return nb;
}

}  // namespace bodyskin
