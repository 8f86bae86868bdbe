// Disjoint sets over 0 .. n-1 (union-find, path halving): the one used by every stage
// (segment's clusters and merge tree, clean's voxel components, tessellate's and the B-rep
// builder's corner classes). Which root a union keeps is part of the contract: callers
// key data by root.
#pragma once

#include <algorithm>
#include <cstddef>
#include <numeric>
#include <vector>

namespace bodyskin {

class DisjointSet {
 public:
  explicit DisjointSet(std::size_t n = 0) : parent_(n) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }
  int find(int a) {
    while (parent_[static_cast<std::size_t>(a)] != a) {
      int& p = parent_[static_cast<std::size_t>(a)];
      p = parent_[static_cast<std::size_t>(p)];
      a = p;
    }
    return a;
  }
  // b's set joins a's: a's root stays the root.
  void unite_into(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent_[static_cast<std::size_t>(b)] = a;
  }
  // The two sets join under the smaller of their roots.
  void unite_smaller(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent_[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
  }

 private:
  std::vector<int> parent_;
};

}  // namespace bodyskin
