// PointCloud: the scan as every stage after the readers sees it.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products
#include <cstddef>
#include <vector>

namespace bodyskin {

struct PointCloud {
  // Positions; in millimetres, Z up once the axes stage (axes.h) has run.
  std::vector<Eigen::Vector3d> positions;
  // Per-point intensity or confidence as the scanner wrote it (scale is the
  // scanner's own). Either empty or positions.size() long.
  std::vector<float> intensity;

  std::size_t size() const { return positions.size(); }
  bool empty() const { return positions.empty(); }
  bool has_intensity() const { return !intensity.empty(); }
};

}  // namespace bodyskin
