// Surface sampling: the surface of a triangle mesh as a point cloud, uniform by area.
//
// A mesh written by a scanner's software (decimated to 10-15k vertices: 15-40 mm between
// vertices on the torso and legs, a few mm on the face and hands) is a surface, not a
// point set: its vertices alone are too sparse, and too uneven, for the slices and
// sectors of the later stages (issue 13). Sampled at a fixed density it looks to them
// like a dense scan with no occlusion.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace bodyskin {

// The most points a surface is sampled with: a larger surface (or one in larger units)
// gets a coarser spacing instead. 2 M points is 7x an adult (1.6-1.8 m2) at 2.5 mm.
inline constexpr std::size_t kMaxSurfaceSamples = 2'000'000;

struct SurfaceSampleOptions {
  double spacing = 2.5;  // mean distance between samples, vertex units: density 1/spacing^2
  std::size_t max_points = kMaxSurfaceSamples;
  std::uint64_t seed = 1;
};

// The topology of a triangle list, as far as sampling and measuring it care. A surface is
// closed (watertight and consistently oriented: its volume by the divergence theorem is
// exact) when every edge is used as often in one direction as in the other. Simplifiers
// and scanners' software can pinch two sheets of a closed surface together at an edge
// (four uses, two each way): still closed, but not manifold.
struct SurfaceEdges {
  std::size_t edges = 0;         // distinct undirected edges
  std::size_t open = 0;          // used by one triangle: a hole's border
  std::size_t misoriented = 0;   // used by two or more, not as often each way (flipped
                                 // neighbours, a third triangle on an edge)
  std::size_t non_manifold = 0;  // used by three or more
  bool closed() const { return edges > 0 && open == 0 && misoriented == 0; }
  bool manifold() const { return non_manifold == 0; }
};

struct SurfaceSample {
  std::vector<Eigen::Vector3d> points;
  double area = 0;             // of the triangles, vertex units squared
  double spacing = 0;          // used: options.spacing, or coarser when max_points bound it
  std::size_t degenerate = 0;  // triangles of zero (or no finite) area: no samples
};

// Samples the triangles uniformly by area: about area / spacing^2 points in all, each
// triangle getting floor(e) or floor(e) + 1 of its expected e (the choice seeded by the
// triangle's index), placed by a low-discrepancy sequence folded into the triangle (so a
// triangle's points are spread over it rather than clumped). Deterministic: the same
// triangles and options give the same points, in triangle order, on every platform.
// Preconditions: every index is in [0, vertices.size()); the vertices are finite;
// options.spacing > 0 and options.max_points > 0. Units are the vertices' own.
SurfaceSample sample_surface(std::span<const Eigen::Vector3d> vertices,
                             std::span<const std::array<int, 3>> triangles,
                             const SurfaceSampleOptions& options);

// Edge counts of a triangle list (indices as above; a repeated corner makes no edge).
// O(t log t).
SurfaceEdges surface_edges(std::span<const std::array<int, 3>> triangles);

}  // namespace bodyskin
