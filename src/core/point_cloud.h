// PointCloud: the scan as every stage after the readers sees it.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products
#include <array>
#include <cstddef>
#include <vector>

namespace bodyskin {

struct PointCloud {
  // Positions; in millimetres, Z up once the axes stage (axes.h) has run.
  std::vector<Eigen::Vector3d> positions;
  // Per-point intensity or confidence as the scanner wrote it (scale is the
  // scanner's own). Either empty or positions.size() long.
  std::vector<float> intensity;
  // The faces over the positions when the file has them (OBJ `f` lines, STL facets, a PLY
  // `face` element): indices into positions, polygons fan-triangulated, in the file's
  // order and orientation. Empty for a point cloud. The reconstruction samples the
  // surface they make (sample/surface_sample.h) instead of using the vertices alone.
  std::vector<std::array<int, 3>> triangles;

  std::size_t size() const { return positions.size(); }
  bool has_faces() const { return !triangles.empty(); }
  bool empty() const { return positions.empty(); }
  bool has_intensity() const { return !intensity.empty(); }
};

}  // namespace bodyskin
