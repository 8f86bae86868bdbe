#include "clean/cell_grid.h"

#include <algorithm>
#include <cmath>

namespace bodyskin::clean_detail {
namespace {

constexpr double kMaxCoord = double(1 << 20) - 1.0;  // 21 bits per coordinate in the key

std::uint64_t pack(const Eigen::Vector3i& c) {
  const auto u = [](int v) { return static_cast<std::uint64_t>(v + (1 << 20)) & 0x1fffffu; };
  return (u(c.x()) << 42) | (u(c.y()) << 21) | u(c.z());
}

// Neighbouring cells land in unrelated slots.
std::uint64_t mix(std::uint64_t k) { return splitmix64_mix(k); }

// floor(v * inv_cell), clamped (without a libm call: this is the hot loop of every
// grid build).
int to_cell(double v, double inv_cell) {
  const double t = std::clamp(v * inv_cell, -kMaxCoord, kMaxCoord);
  const int i = static_cast<int>(t);  // towards zero
  return i - (t < double(i));
}

}  // namespace

CellGrid::CellGrid(const std::vector<Eigen::Vector3d>& positions,
                   std::span<const std::uint32_t> ids, double cell_mm, bool flat)
    : cell_(cell_mm), inv_cell_(1.0 / cell_mm), flat_(flat) {
  slots_.assign(1024, -1);
  cell_of_input_.resize(ids.size());
  rank_in_cell_.resize(ids.size());
  std::vector<std::uint32_t> count;
  Eigen::Vector3i last(0, 0, 0);
  std::int32_t last_cell = -1;
  for (std::size_t k = 0; k < ids.size(); ++k) {
    // Points in acquisition order often share the cell of the one before: no hashing.
    const Eigen::Vector3i c = coord_of(positions[ids[k]]);
    if (last_cell < 0 || c != last) {
      last_cell = insert(c);
      last = c;
    }
    cell_of_input_[k] = last_cell;
    if (static_cast<std::size_t>(last_cell) == count.size()) count.push_back(0);
    rank_in_cell_[k] = count[idx(last_cell)]++;
  }
  start_.assign(coords_.size() + 1, 0);
  for (std::size_t c = 0; c < coords_.size(); ++c) start_[c + 1] = start_[c] + count[c];
  members_.resize(ids.size());
  for (std::size_t k = 0; k < ids.size(); ++k) {
    members_[start_[idx(cell_of_input_[k])] + rank_in_cell_[k]] = ids[k];
  }
}

Eigen::Vector3i CellGrid::coord_of(const Eigen::Vector3d& p) const {
  return {to_cell(p.x(), inv_cell_), to_cell(p.y(), inv_cell_),
          flat_ ? 0 : to_cell(p.z(), inv_cell_)};
}

std::int32_t CellGrid::find(const Eigen::Vector3i& c) const {
  const std::uint64_t key = pack(c);
  const std::size_t mask = slots_.size() - 1;
  for (std::size_t s = mix(key) & mask;; s = (s + 1) & mask) {
    const std::int32_t cell = slots_[s];
    if (cell < 0) return -1;
    if (keys_[idx(cell)] == key) return cell;
  }
}

std::int32_t CellGrid::insert(const Eigen::Vector3i& c) {
  const std::uint64_t key = pack(c);
  std::size_t mask = slots_.size() - 1;
  for (std::size_t s = mix(key) & mask;; s = (s + 1) & mask) {
    const std::int32_t cell = slots_[s];
    if (cell >= 0) {
      if (keys_[idx(cell)] == key) return cell;
      continue;
    }
    const auto created = static_cast<std::int32_t>(coords_.size());
    coords_.push_back(c);
    keys_.push_back(key);
    slots_[s] = created;
    if (2 * coords_.size() > slots_.size()) grow();  // load factor at most 1/2
    return created;
  }
}

void CellGrid::grow() {
  slots_.assign(2 * slots_.size(), -1);
  const std::size_t mask = slots_.size() - 1;
  for (std::size_t c = 0; c < keys_.size(); ++c) {
    std::size_t s = mix(keys_[c]) & mask;
    while (slots_[s] >= 0) s = (s + 1) & mask;
    slots_[s] = static_cast<std::int32_t>(c);
  }
}

}  // namespace bodyskin::clean_detail
