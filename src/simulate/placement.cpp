#include "simulate/placement.h"

#include <cmath>
#include <numbers>

namespace bodyskin {

void stand_in_scanner(TriMesh& mesh, const Placement& o) {
  const Bounds b = bounds_of(mesh.vertices);
  const double s = o.height_mm > 0 ? o.height_mm / b.extent().z() : 1.0;
  const Eigen::Vector3d c(0.5 * (b.min.x() + b.max.x()), 0.5 * (b.min.y() + b.max.y()), b.min.z());
  const double a = o.rotate_deg * std::numbers::pi / 180.0;
  const double ca = std::cos(a), sa = std::sin(a);
  for (auto& v : mesh.vertices) {
    const Eigen::Vector3d p = (v - c) * s;
    v = Eigen::Vector3d(ca * p.x() - sa * p.y() + o.offset_x_mm,
                        sa * p.x() + ca * p.y() + o.offset_y_mm, p.z());
  }
}

}  // namespace bodyskin
