// Independent geometry for the scanner tests: analytic test meshes, an exact
// point-triangle distance, a brute-force 3D ray cast (Moller-Trumbore) and a grid
// that finds the triangles near a point. Nothing here shares code with the scanner,
// which works in 2D slices.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <unordered_map>
#include <vector>

#include "core/closest_point.h"
#include "core/tri_mesh.h"

namespace bodyskin::test {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kInf = std::numeric_limits<double>::infinity();

// Closed prism approximating a vertical cylinder: `rings` bands of `sides` side quads
// (two triangles each) between z0 and z1, and fan caps; faces outwards. Vertex i of
// each ring at angle 2*pi*i/sides plus `phase`.
inline TriMesh make_cylinder(const Eigen::Vector2d& centre, double radius, double z0, double z1,
                             int sides, double phase = 0.0, int rings = 1) {
  TriMesh m;
  for (int r = 0; r <= rings; ++r) {
    const double z = r == rings ? z1 : z0 + (z1 - z0) * r / rings;
    for (int i = 0; i < sides; ++i) {
      const double a = phase + 2.0 * kPi * i / sides;
      m.vertices.emplace_back(centre.x() + radius * std::cos(a), centre.y() + radius * std::sin(a),
                              z);
    }
  }
  const int bottom = static_cast<int>(m.vertices.size()), top = bottom + 1;
  m.vertices.emplace_back(centre.x(), centre.y(), z0);
  m.vertices.emplace_back(centre.x(), centre.y(), z1);
  for (int i = 0; i < sides; ++i) {
    const int i1 = (i + 1) % sides;
    for (int r = 0; r < rings; ++r) {
      const int lo = r * sides, hi = (r + 1) * sides;
      m.triangles.push_back({lo + i, lo + i1, hi + i1});
      m.triangles.push_back({lo + i, hi + i1, hi + i});
    }
    m.triangles.push_back({bottom, i1, i});
    m.triangles.push_back({top, rings * sides + i, rings * sides + i1});
  }
  return m;
}

// Volume of that prism (a regular polygon of `sides` inscribed in the circle).
inline double cylinder_prism_volume(double radius, double height, int sides) {
  return 0.5 * sides * radius * radius * std::sin(2.0 * kPi / sides) * height;
}

// Closed latitude-longitude triangulation of an axis-aligned ellipsoid, faces
// outwards: `rings` rings of `segments` vertices between the two poles.
inline TriMesh make_ellipsoid(const Eigen::Vector3d& centre, const Eigen::Vector3d& radii,
                              int rings, int segments) {
  TriMesh m;
  m.vertices.push_back(centre + Eigen::Vector3d(0, 0, radii.z()));  // north pole, index 0
  for (int r = 1; r <= rings; ++r) {
    const double polar = kPi * r / (rings + 1);
    for (int s = 0; s < segments; ++s) {
      const double a = 2.0 * kPi * s / segments;
      m.vertices.push_back(centre + Eigen::Vector3d(radii.x() * std::sin(polar) * std::cos(a),
                                                    radii.y() * std::sin(polar) * std::sin(a),
                                                    radii.z() * std::cos(polar)));
    }
  }
  const int south = static_cast<int>(m.vertices.size());
  m.vertices.push_back(centre - Eigen::Vector3d(0, 0, radii.z()));
  const auto at = [&](int r, int s) { return 1 + (r - 1) * segments + (s % segments); };
  for (int s = 0; s < segments; ++s) {
    m.triangles.push_back({0, at(1, s), at(1, s + 1)});
    m.triangles.push_back({south, at(rings, s + 1), at(rings, s)});
    for (int r = 1; r < rings; ++r) {
      m.triangles.push_back({at(r, s), at(r + 1, s), at(r + 1, s + 1)});
      m.triangles.push_back({at(r, s), at(r + 1, s + 1), at(r, s + 1)});
    }
  }
  return m;
}

inline TriMesh merge(const TriMesh& a, const TriMesh& b) {
  TriMesh m = a;
  const int offset = static_cast<int>(a.vertices.size());
  m.vertices.insert(m.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (auto t : b.triangles) m.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  return m;
}

inline double point_triangle_distance(const Eigen::Vector3d& p, const TriMesh& m, int t) {
  const auto& tri = m.triangles[static_cast<std::size_t>(t)];
  return (p -
          closest_point_on_triangle(p, m.vertices[tri[0]], m.vertices[tri[1]], m.vertices[tri[2]]))
      .norm();
}

// Distance from p to the mesh, by brute force over every triangle.
inline double mesh_distance(const Eigen::Vector3d& p, const TriMesh& m) {
  double best = kInf;
  for (int t = 0; t < static_cast<int>(m.triangles.size()); ++t) {
    best = std::min(best, point_triangle_distance(p, m, t));
  }
  return best;
}

// Moller-Trumbore, two-sided: t > 0 of o + t d on triangle t, or +inf. Barycentric
// bounds are widened by 1e-9 so a ray through a shared edge or vertex is never lost.
inline double ray_triangle(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const TriMesh& m,
                           int t) {
  constexpr double kBarySlack = 1e-9;
  const auto& tri = m.triangles[static_cast<std::size_t>(t)];
  const Eigen::Vector3d& a = m.vertices[tri[0]];
  const Eigen::Vector3d e1 = m.vertices[tri[1]] - a, e2 = m.vertices[tri[2]] - a;
  const Eigen::Vector3d pv = d.cross(e2);
  const double det = e1.dot(pv);
  if (std::abs(det) <= 1e-14 * e1.norm() * e2.norm() * d.norm()) return kInf;  // parallel
  const double inv = 1.0 / det;
  const Eigen::Vector3d tv = o - a;
  const double u = tv.dot(pv) * inv;
  if (u < -kBarySlack || u > 1 + kBarySlack) return kInf;
  const Eigen::Vector3d qv = tv.cross(e1);
  const double v = d.dot(qv) * inv;
  if (v < -kBarySlack || u + v > 1 + kBarySlack) return kInf;
  const double dist = e2.dot(qv) * inv;
  return dist > 0 ? dist : kInf;
}

// First hit of the ray o + t d (d unit) over every triangle.
inline double first_hit(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const TriMesh& m) {
  double best = kInf;
  for (int t = 0; t < static_cast<int>(m.triangles.size()); ++t)
    best = std::min(best, ray_triangle(o, d, m, t));
  return best;
}

// Triangles binned in a uniform grid by their bounding boxes grown by `margin`:
// distance(p) is exact whenever the true distance is at most `margin` (the nearest
// triangle's grown box then contains p), and more than `margin` (or inf) otherwise.
class NearTriangles {
 public:
  NearTriangles(const TriMesh& mesh, double cell, double margin) : mesh_(mesh), cell_(cell) {
    for (int t = 0; t < static_cast<int>(mesh.triangles.size()); ++t) {
      const auto& tri = mesh.triangles[static_cast<std::size_t>(t)];
      Eigen::Vector3d lo = mesh.vertices[tri[0]], hi = lo;
      for (int v = 1; v < 3; ++v) {
        lo = lo.cwiseMin(mesh.vertices[tri[v]]);
        hi = hi.cwiseMax(mesh.vertices[tri[v]]);
      }
      const Eigen::Vector3i a = index((lo.array() - margin).matrix()),
                            b = index((hi.array() + margin).matrix());
      for (int x = a.x(); x <= b.x(); ++x)
        for (int y = a.y(); y <= b.y(); ++y)
          for (int z = a.z(); z <= b.z(); ++z) cells_[key({x, y, z})].push_back(t);
    }
  }

  double distance(const Eigen::Vector3d& p) const {
    const auto it = cells_.find(key(index(p)));
    if (it == cells_.end()) return kInf;
    double best = kInf;
    for (int t : it->second) best = std::min(best, point_triangle_distance(p, mesh_, t));
    return best;
  }

 private:
  Eigen::Vector3i index(const Eigen::Vector3d& p) const {
    return (p / cell_).array().floor().cast<int>();
  }
  static std::int64_t key(const Eigen::Vector3i& i) {
    return (std::int64_t(i.x() + (1 << 20)) << 42) | (std::int64_t(i.y() + (1 << 20)) << 21) |
           std::int64_t(i.z() + (1 << 20));
  }
  const TriMesh& mesh_;
  double cell_;
  std::unordered_map<std::int64_t, std::vector<int>> cells_;
};

}  // namespace bodyskin::test
