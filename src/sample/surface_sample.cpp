// sample_surface: area-uniform points on a triangle mesh, and its edge counts.
//
// Counts: triangle i expects e_i = area_i / spacing^2 points and gets floor(e_i), plus one
// with probability frac(e_i), decided by a hash of (seed, i): the total is area /
// spacing^2 in expectation, and every triangle's count is within one of its share, so
// that the density is the same on a torso of 40 mm triangles and on a face of 3 mm ones.
// Positions: (u, v) in the unit square from the R2 sequence (Roberts 2018, the 2D
// Kronecker sequence of the plastic number, of the lowest discrepancy known), started at a
// hashed offset per triangle, folded into the triangle (u + v > 1 -> 1 - u, 1 - v, which
// maps the square's two halves onto the triangle, each uniformly): a triangle's points are
// spread evenly over it, where independent uniform points clump and leave holes.
#include "sample/surface_sample.h"

#include <Eigen/Geometry>  // cross products
#include <algorithm>
#include <cassert>
#include <cmath>

#include "core/hash.h"

namespace bodyskin {
namespace {

// 1/g and 1/g^2 for the plastic number g = 1.32471795724474602596 (x^3 = x + 1).
constexpr double kR2a = 0.7548776662466927;
constexpr double kR2b = 0.5698402909980532;

// splitmix64: its increment, then its finaliser (core/hash.h).
std::uint64_t mix(std::uint64_t k) { return splitmix64_mix(k + 0x9e3779b97f4a7c15ull); }

// A double in [0, 1) from the top 53 bits.
double unit(std::uint64_t h) { return static_cast<double>(h >> 11) * 0x1.0p-53; }

double frac(double x) { return x - std::floor(x); }

}  // namespace

SurfaceSample sample_surface(std::span<const Eigen::Vector3d> vertices,
                             std::span<const std::array<int, 3>> triangles,
                             const SurfaceSampleOptions& options) {
  assert(options.spacing > 0 && options.max_points > 0);
  SurfaceSample out;
  // A triangle's area, computed twice (the total first) rather than stored: a scanner's
  // full-resolution mesh has tens of millions of triangles.
  const auto area_of = [&](const std::array<int, 3>& t) {
    assert(t[0] >= 0 && t[1] >= 0 && t[2] >= 0);
    const Eigen::Vector3d& a = vertices[static_cast<std::size_t>(t[0])];
    return 0.5 * (vertices[static_cast<std::size_t>(t[1])] - a)
                     .cross(vertices[static_cast<std::size_t>(t[2])] - a)
                     .norm();
  };
  for (const auto& t : triangles) {
    const double ai = area_of(t);
    if (ai > 0 && std::isfinite(ai)) {
      out.area += ai;
    } else {
      ++out.degenerate;  // zero, or not a number (corners at infinity)
    }
  }
  double spacing = options.spacing;
  const double cap = static_cast<double>(options.max_points);
  if (out.area / (spacing * spacing) > cap) spacing = std::sqrt(out.area / cap);
  out.spacing = spacing;
  const double density = 1.0 / (spacing * spacing);
  out.points.reserve(static_cast<std::size_t>(std::min(cap, out.area * density) +
                                              std::sqrt(out.area * density) * 4 + 16));

  for (std::size_t i = 0; i < triangles.size(); ++i) {
    const double ai = area_of(triangles[i]);
    if (!(ai > 0 && std::isfinite(ai))) continue;
    const double expected = ai * density;
    const std::uint64_t h = mix(options.seed ^ mix(i));
    auto n = static_cast<std::size_t>(expected);
    if (unit(h) < expected - static_cast<double>(n)) ++n;
    if (n == 0) continue;
    const auto& t = triangles[i];
    const Eigen::Vector3d& a = vertices[static_cast<std::size_t>(t[0])];
    const Eigen::Vector3d ab = vertices[static_cast<std::size_t>(t[1])] - a;
    const Eigen::Vector3d ac = vertices[static_cast<std::size_t>(t[2])] - a;
    const double u0 = unit(mix(h)), v0 = unit(mix(h + 1));
    for (std::size_t j = 1; j <= n; ++j) {
      double u = frac(u0 + static_cast<double>(j) * kR2a);
      double v = frac(v0 + static_cast<double>(j) * kR2b);
      if (u + v > 1) u = 1 - u, v = 1 - v;
      out.points.push_back(a + u * ab + v * ac);
    }
  }
  return out;
}

SurfaceEdges surface_edges(std::span<const std::array<int, 3>> triangles) {
  // Each edge as (smaller index, larger index) << 1 | (direction: smaller -> larger).
  std::vector<std::uint64_t> keys;
  keys.reserve(3 * triangles.size());
  for (const auto& t : triangles) {
    for (int e = 0; e < 3; ++e) {
      const auto a = static_cast<std::uint32_t>(t[e]),
                 b = static_cast<std::uint32_t>(t[(e + 1) % 3]);
      if (a == b) continue;  // a repeated corner: no edge
      const std::uint64_t lo = std::min(a, b), hi = std::max(a, b);
      keys.push_back(((lo << 32 | hi) << 1) | (a < b ? 1u : 0u));
    }
  }
  std::sort(keys.begin(), keys.end());
  SurfaceEdges s;
  for (std::size_t i = 0; i < keys.size();) {
    std::size_t j = i, forward = 0;
    while (j < keys.size() && keys[j] >> 1 == keys[i] >> 1) forward += keys[j++] & 1;
    const std::size_t uses = j - i;
    ++s.edges;
    if (uses == 1) {
      ++s.open;
    } else if (2 * forward != uses) {
      ++s.misoriented;
    }
    if (uses > 2) ++s.non_manifold;
    i = j;
  }
  return s;
}

}  // namespace bodyskin
