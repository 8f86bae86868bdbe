#include "measure/coverage.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <utility>

#include "core/closest_point.h"
#include "core/tri_mesh.h"

namespace bodyskin {

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

// The quads as triangles (a pole quad {p, p, a, b} is one), each knowing its quad.
TriMesh triangulate(const QuadMesh& mesh, std::vector<int>& quad_of) {
  TriMesh t;
  t.vertices = mesh.vertices;
  for (int q = 0; q < static_cast<int>(mesh.quads.size()); ++q) {
    const auto& c = mesh.quads[q];
    if (c[0] != c[1]) {
      t.triangles.push_back({c[0], c[1], c[2]});
      quad_of.push_back(q);
    }
    t.triangles.push_back({c[0], c[2], c[3]});
    quad_of.push_back(q);
  }
  return t;
}

double quad_area(const QuadMesh& mesh, const std::array<int, 4>& c) {
  const auto& v = mesh.vertices;
  return 0.5 * ((v[c[1]] - v[c[0]]).cross(v[c[2]] - v[c[0]]).norm() +
                (v[c[2]] - v[c[0]]).cross(v[c[3]] - v[c[0]]).norm());
}

// A segment's axis: a point on it and its unit direction; u, w span the plane across.
struct Axis {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero(), dir = Eigen::Vector3d::UnitZ(), u, w;
  double angle_deg(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d d = p - centre;
    return std::atan2(d.dot(w), d.dot(u)) * kDeg;
  }
  double along(const Eigen::Vector3d& p) const { return (p - centre).dot(dir); }
};

Axis segment_axis(const QuadMesh& mesh, const std::vector<int>& quads, Segment s) {
  Axis a;
  std::vector<Eigen::Vector3d> centres;
  for (int q : quads) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int i : mesh.quads[q]) c += mesh.vertices[i];
    centres.push_back(c / 4);
    a.centre += centres.back();
  }
  if (!centres.empty()) a.centre /= static_cast<double>(centres.size());
  if (centres.size() >= 3 && (s == Segment::kLeftArm || s == Segment::kRightArm)) {
    // An arm hangs at an angle: its principal axis.
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& c : centres) cov += (c - a.centre) * (c - a.centre).transpose();
    a.dir = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(2);
  }
  a.u = a.dir.unitOrthogonal();
  a.w = a.dir.cross(a.u);
  return a;
}

// The smallest arc (degrees) holding every angle of `deg`.
double smallest_arc(std::vector<double> deg) {
  if (deg.size() < 2) return 0;
  std::sort(deg.begin(), deg.end());
  double gap = deg.front() + 360 - deg.back();
  for (std::size_t i = 1; i < deg.size(); ++i) gap = std::max(gap, deg[i] - deg[i - 1]);
  return 360 - gap;
}

}  // namespace

Coverage measure_coverage(const QuadMesh& mesh, const std::vector<Eigen::Vector3d>& points,
                          const CoverageOptions& o) {
  Coverage cov;
  const int nq = static_cast<int>(mesh.quads.size());
  if (nq == 0) return cov;
  std::vector<int> quad_of;
  const TriMesh tri = triangulate(mesh, quad_of);
  // Neighbours across edges.
  std::map<std::pair<int, int>, std::vector<int>> edge_quads;
  for (int q = 0; q < nq; ++q) {
    const auto& c = mesh.quads[q];
    for (int k = 0; k < 4; ++k) {
      const int a = c[k], b = c[(k + 1) % 4];
      if (a != b) edge_quads[std::minmax(a, b)].push_back(q);
    }
  }
  std::vector<std::vector<int>> next(nq);
  for (const auto& [e, qs] : edge_quads) {
    for (int a : qs) {
      for (int b : qs) {
        if (a != b) next[a].push_back(b);
      }
    }
  }
  // A point measures its nearest quad, and each neighbour of it within the distance too:
  // a scanner's rays keep their angles from slice to slice, so a column of quads
  // narrower than their spacing may hold no nearest point, though rays pass either side.
  std::vector<char> has_data(nq, 0);
  if (!points.empty()) {
    const std::size_t stride =
        std::max<std::size_t>(1, points.size() / std::max<std::size_t>(1, o.max_points));
    std::vector<Eigen::Vector3d> sample;
    sample.reserve(points.size() / stride + 1);
    for (std::size_t i = 0; i < points.size(); i += stride) sample.push_back(points[i]);
    const std::vector<ClosestPoint> nearest = closest_points(tri, sample, o.max_distance_mm);
    std::vector<std::vector<int>> triangles_of(nq);
    for (int t = 0; t < static_cast<int>(quad_of.size()); ++t)
      triangles_of[quad_of[t]].push_back(t);
    const double d2 = o.max_distance_mm * o.max_distance_mm;
    for (std::size_t i = 0; i < sample.size(); ++i) {
      const ClosestPoint& c = nearest[i];
      if (c.triangle < 0 || c.distance > o.max_distance_mm) continue;
      const int q = quad_of[c.triangle];
      has_data[q] = 1;
      for (int n : next[q]) {
        if (has_data[n]) continue;
        for (int t : triangles_of[n]) {
          const auto& v = tri.triangles[t];
          const Eigen::Vector3d p = closest_point_on_triangle(
              sample[i], tri.vertices[v[0]], tri.vertices[v[1]], tri.vertices[v[2]]);
          if ((p - sample[i]).squaredNorm() <= d2) {
            has_data[n] = 1;
            break;
          }
        }
      }
    }
  }
  std::vector<double> area(nq);
  double total = 0, covered = 0;
  for (int q = 0; q < nq; ++q) {
    area[q] = quad_area(mesh, mesh.quads[q]);
    total += area[q];
    if (has_data[q]) covered += area[q];
  }
  cov.fraction = total > 0 ? covered / total : 0;
  for (int q = 0; q < nq; ++q) {
    if (!has_data[q]) cov.patches_without_data.push_back(q);
  }

  std::vector<char> seen(nq, 0);
  for (Segment s : kAllSegments) {
    SegmentCoverage& sc = cov.segments[index_of(s)];
    std::vector<int> quads;
    double with_data = 0;
    for (int q = 0; q < nq; ++q) {
      if (mesh.quad_segment[q] != s) continue;
      quads.push_back(q);
      sc.area_mm2 += area[q];
      if (has_data[q]) with_data += area[q];
    }
    sc.fraction = sc.area_mm2 > 0 ? with_data / sc.area_mm2 : 0;
    const Axis axis = segment_axis(mesh, quads, s);
    for (int start : quads) {
      if (has_data[start] || seen[start]) continue;
      // One missing region: breadth-first over neighbours without data in the segment.
      MissingRegion r;
      std::vector<int> queue = {start};
      seen[start] = 1;
      std::vector<double> angles;
      double lo = 1e300, hi = -1e300;
      for (std::size_t i = 0; i < queue.size(); ++i) {
        const int q = queue[i];
        r.area_mm2 += area[q];
        ++r.patches;
        for (int v : mesh.quads[q]) {
          const Eigen::Vector3d& p = mesh.vertices[v];
          angles.push_back(axis.angle_deg(p));
          lo = std::min(lo, axis.along(p));
          hi = std::max(hi, axis.along(p));
        }
        for (int n : next[q]) {
          if (!has_data[n] && !seen[n] && mesh.quad_segment[n] == s) {
            seen[n] = 1;
            queue.push_back(n);
          }
        }
      }
      r.degrees = smallest_arc(std::move(angles));
      r.height_mm = hi - lo;
      ++sc.missing_regions;
      if (r.area_mm2 > sc.largest_missing.area_mm2) sc.largest_missing = r;
    }
  }
  return cov;
}

std::vector<std::string> coverage_warnings(const Coverage& coverage, const CoverageOptions& o) {
  std::vector<std::string> out;
  for (Segment s : {Segment::kTorso, Segment::kLeftLeg, Segment::kRightLeg}) {
    const MissingRegion& r = coverage.segments[index_of(s)].largest_missing;
    if (r.degrees <= o.incomplete_degrees || r.height_mm <= o.incomplete_height_mm) continue;
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "coverage: the %s misses a region of %.0f deg x %.0f mm (%.3f m2, %d patches) "
                  "with no data, over the %.0f deg x %.0f mm a complete scan may miss: the "
                  "surface there is interpolated (a capture from one side?)",
                  to_string(s), r.degrees, r.height_mm, r.area_mm2 * 1e-6, r.patches,
                  o.incomplete_degrees, o.incomplete_height_mm);
    out.emplace_back(buf);
  }
  return out;
}

}  // namespace bodyskin
