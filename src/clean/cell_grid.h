// CellGrid: a hashed uniform grid over a subset of a cloud's points, the one spatial
// index of the clean stage (private to src/clean).
//
// Cells are cubes of side `cell_mm` (or square columns when built `flat`, ignoring z),
// keyed by their integer coordinates in an open-addressing hash table, with the point
// ids of each cell stored contiguously (CSR). Building is O(n) expected, a lookup
// O(1): the 1M-point scans the clean stage is sized for (clean.h) are indexed in a few
// tens of ms, where a std::unordered_map of vectors takes several times longer.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "core/hash.h"

namespace bodyskin::clean_detail {

using bodyskin::splitmix64_mix;  // core/hash.h: the cell slots, thinned references

class CellGrid {
 public:
  // Index positions[ids[k]] for every k. Preconditions: cell_mm > 0; the positions
  // are finite. Coordinates beyond +-2^20 cells are clamped to the border cells.
  CellGrid(const std::vector<Eigen::Vector3d>& positions, std::span<const std::uint32_t> ids,
           double cell_mm, bool flat = false);

  double cell_mm() const { return cell_; }
  std::size_t cell_count() const { return coords_.size(); }

  // Integer coordinates of the cell holding p (z = 0 when flat).
  Eigen::Vector3i coord_of(const Eigen::Vector3d& p) const;
  // The cell with these coordinates, or -1 when no point fell in it.
  std::int32_t find(const Eigen::Vector3i& c) const;
  const Eigen::Vector3i& coord(std::int32_t cell) const { return coords_[idx(cell)]; }
  // Point ids (values of `ids`) in a cell.
  std::span<const std::uint32_t> points(std::int32_t cell) const {
    return {members_.data() + start_[idx(cell)], start_[idx(cell) + 1] - start_[idx(cell)]};
  }
  std::size_t size(std::int32_t cell) const { return start_[idx(cell) + 1] - start_[idx(cell)]; }
  // The cell of ids[k].
  std::int32_t cell_of_input(std::size_t k) const { return cell_of_input_[k]; }
  // Where ids[k] is in points(cell_of_input(k)). Within a cell the ids keep their input
  // order, so for a scan in acquisition order the points next to it in the cell are
  // mostly its neighbours along the slice.
  std::size_t rank_in_cell(std::size_t k) const { return rank_in_cell_[k]; }

 private:
  static std::size_t idx(std::int32_t cell) { return static_cast<std::size_t>(cell); }
  std::int32_t insert(const Eigen::Vector3i& c);
  void grow();

  double cell_, inv_cell_;
  bool flat_;
  std::vector<std::int32_t> slots_;  // hash table: cell index or -1
  std::vector<Eigen::Vector3i> coords_;
  std::vector<std::uint64_t> keys_;
  std::vector<std::size_t> start_;           // CSR offsets, cell_count() + 1
  std::vector<std::uint32_t> members_;       // point ids by cell
  std::vector<std::int32_t> cell_of_input_;  // per k
  std::vector<std::uint32_t> rank_in_cell_;  // per k
};

}  // namespace bodyskin::clean_detail
