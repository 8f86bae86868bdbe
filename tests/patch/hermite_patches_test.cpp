// The patch stage on closed analytic quad meshes: watertight by construction, G1
// everywhere (exactly, up to rounding) including extraordinary vertices and poles,
// and close to the analytic surface.
#include "patch/hermite_patches.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <string>

#include "measure/measure.h"
#include "quad_meshes.h"
#include "tessellate/tessellate.h"

namespace bodyskin {
namespace {

using Vec3 = Eigen::Vector3d;
constexpr double kPi = std::numbers::pi;
using test::uv_sphere;

// Normals of two patches along a shared smooth edge agree to rounding error: the
// construction is exactly G1 (hermite_patches.h), so anything above 1e-6 degrees is a
// defect, not discretisation.
constexpr double kExactG1Deg = 1e-6;

// Each quad split in four (edge midpoints and face centres); keeps orientation.
QuadMesh split(const QuadMesh& m) {
  QuadMesh r;
  r.vertices = m.vertices;
  std::map<std::pair<int, int>, int> mid;
  auto midpoint = [&](int a, int b) {
    auto key = a < b ? std::pair{a, b} : std::pair{b, a};
    auto it = mid.find(key);
    if (it != mid.end()) return it->second;
    r.vertices.push_back(0.5 * (m.vertices[a] + m.vertices[b]));
    return mid[key] = static_cast<int>(r.vertices.size()) - 1;
  };
  for (std::size_t q = 0; q < m.quads.size(); ++q) {
    const auto& c = m.quads[q];
    Vec3 centre = Vec3::Zero();
    for (int k = 0; k < 4; ++k) centre += 0.25 * m.vertices[c[k]];
    r.vertices.push_back(centre);
    const int f = static_cast<int>(r.vertices.size()) - 1;
    int e[4];
    for (int k = 0; k < 4; ++k) e[k] = midpoint(c[k], c[(k + 1) % 4]);
    for (int k = 0; k < 4; ++k) {
      r.quads.push_back({c[k], e[k], f, e[(k + 3) % 4]});
      r.quad_segment.push_back(m.quad_segment[q]);
    }
  }
  return r;
}

// Move every vertex onto the ellipsoid with semi-axes `axes`, along its direction
// from the centre.
void project_to_ellipsoid(QuadMesh& m, const Vec3& axes) {
  for (auto& v : m.vertices) {
    const Vec3 s = v.cwiseQuotient(axes);
    v = v / s.norm();
  }
}

// A cube [-1,1]^3 as 6 outward quads: a quad sphere has 8 vertices of valence 3.
QuadMesh cube() {
  QuadMesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.push_back(Vec3(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1));
  m.quads = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  m.quad_segment.assign(6, Segment::kTorso);
  return m;
}

// A prism of two pentagon caps (each split into 5 quads about a centre of valence 5)
// joined by one band of 10 quads: valence 5 at the cap centres, 3 at alternate
// cap-rim vertices.
QuadMesh capped_pentagon_prism() {
  QuadMesh m;
  const int k = 5, n = 2 * k;
  for (int side = 0; side < 2; ++side) {
    const double z = side ? 1 : -1;
    for (int i = 0; i < n; ++i) {
      const double a = 2 * kPi * i / n;
      m.vertices.push_back(Vec3(std::cos(a), std::sin(a), z));
    }
  }
  m.vertices.push_back(Vec3(0, 0, -1.2));  // 20: bottom centre
  m.vertices.push_back(Vec3(0, 0, 1.2));   // 21: top centre
  for (int i = 0; i < n; ++i) {            // band, outward
    const int a = i, b = (i + 1) % n;
    m.quads.push_back({a, b, n + b, n + a});
  }
  for (int i = 0; i < k; ++i) {
    const int r0 = 2 * i, r1 = 2 * i + 1, r2 = (2 * i + 2) % n;
    m.quads.push_back({20, r2, r1, r0});              // bottom: seen from below
    m.quads.push_back({21, n + r0, n + r1, n + r2});  // top: seen from above
  }
  m.quad_segment.assign(m.quads.size(), Segment::kTorso);
  return m;
}

double ellipsoid_volume(const Vec3& a) { return 4.0 / 3.0 * kPi * a.x() * a.y() * a.z(); }

TEST(HermitePatches, QuadSphereIsWatertightAndExactlyG1AtValence3) {
  QuadMesh m = split(split(cube()));
  project_to_ellipsoid(m, Vec3(100, 100, 100));
  auto r = build_patches(m);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->stats.extraordinary_vertices, 8);
  EXPECT_EQ(r->stats.moved_spoke_ends, 24);
  const SurfaceMeasures s = measure_surface(r->surface);
  EXPECT_TRUE(s.watertight);
  EXPECT_EQ(s.mismatched_edges, 0);
  EXPECT_EQ(s.open_sides, 0);
  EXPECT_LT(s.g1_max_deg, kExactG1Deg);
  // The spoke ends of the 8 extraordinary vertices sit on their tangent planes, outside
  // the sphere by about the sagitta of one edge; that error shrinks as the mesh is
  // refined (quadratically in the edge length).
  const double v_exact = ellipsoid_volume(Vec3(100, 100, 100));
  const double err_coarse = std::abs(s.volume_mm3 / v_exact - 1);
  QuadMesh fine = split(m);
  project_to_ellipsoid(fine, Vec3(100, 100, 100));
  auto rf = build_patches(fine);
  ASSERT_TRUE(rf.ok());
  const SurfaceMeasures sf = measure_surface(rf->surface);
  const double err_fine = std::abs(sf.volume_mm3 / v_exact - 1);
  std::printf("quad sphere volume error: %.4f %% (96 patches), %.4f %% (384 patches)\n",
              100 * err_coarse, 100 * err_fine);
  EXPECT_LT(err_coarse, 0.02);
  EXPECT_LT(err_fine, err_coarse / 3);
  EXPECT_LT(sf.g1_max_deg, kExactG1Deg);
  EXPECT_NEAR(sf.area_mm2, 4 * kPi * 1e4, 0.01 * 4 * kPi * 1e4);
}

TEST(HermitePatches, Valence5And3AreExactlyG1) {
  QuadMesh m = split(split(capped_pentagon_prism()));
  const Vec3 axes(120, 90, 200);
  project_to_ellipsoid(m, axes);
  auto r = build_patches(m);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->stats.extraordinary_vertices, 12);  // 2 of valence 5, 10 of valence 3
  const SurfaceMeasures s = measure_surface(r->surface);
  EXPECT_TRUE(s.watertight);
  EXPECT_LT(s.g1_max_deg, kExactG1Deg);
  EXPECT_NEAR(s.volume_mm3, ellipsoid_volume(axes),
              0.03 * ellipsoid_volume(axes));  // coarse: 160 patches, 12 flattened spoke rings
}

TEST(HermitePatches, PolesAreCollapsedRowsAndG1) {
  const Vec3 axes(80, 60, 150);
  QuadMesh m = uv_sphere(16, 11, axes);
  auto r = build_patches(m);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->stats.poles, 2);
  EXPECT_EQ(r->stats.extraordinary_vertices, 0);
  const SurfaceMeasures s = measure_surface(r->surface);
  EXPECT_TRUE(s.watertight);
  EXPECT_EQ(s.degenerate_sides, 32);
  EXPECT_LT(s.g1_max_deg, kExactG1Deg);
  EXPECT_NEAR(s.volume_mm3, ellipsoid_volume(axes), 0.01 * ellipsoid_volume(axes));
  // Every patch corner that is a mesh vertex lies on the input vertex (interpolation).
  for (std::size_t q = 0; q < m.quads.size(); ++q) {
    EXPECT_EQ(r->surface.patches[q].cp[0][0], m.vertices[m.quads[q][0]]);
    EXPECT_EQ(r->surface.patches[q].cp[3][3], m.vertices[m.quads[q][2]]);
  }
}

TEST(HermitePatches, OrientationIsOutward) {
  QuadMesh m = uv_sphere(12, 7, Vec3(50, 50, 50));
  auto r = build_patches(m);
  ASSERT_TRUE(r.ok());
  EXPECT_GT(measure_surface(r->surface).volume_mm3, 0);
  for (auto& q : m.quads) std::swap(q[1], q[3]);  // flips every regular quad...
  // ...and breaks the pole quads' {P,P,a,b} convention: a clear error, not a surface.
  EXPECT_FALSE(build_patches(m).ok());
}

TEST(HermitePatches, CuspEdgesAreSharedButNotSmoothed) {
  // A quad sphere with a cusp loop around the equator... here: a cube's 12 edges are
  // not crossings of two cusp edges at its corners, so flag a straight line of edges
  // across a subdivided face instead: a crease line from one side to the other.
  QuadMesh m = split(split(cube()));
  project_to_ellipsoid(m, Vec3(100, 100, 100));
  // The equator z = 0 is a loop of edges through regular vertices.
  for (const auto& q : m.quads) {
    for (int k = 0; k < 4; ++k) {
      const int a = q[k], b = q[(k + 1) % 4];
      if (std::abs(m.vertices[a].z()) < 1e-9 && std::abs(m.vertices[b].z()) < 1e-9 && a < b) {
        m.cusp_edges.push_back({a, b});
      }
    }
  }
  ASSERT_EQ(m.cusp_edges.size(), 16u);
  auto r = build_patches(m);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->stats.crease_vertices, 16);
  const SurfaceMeasures s = measure_surface(r->surface);
  EXPECT_TRUE(s.watertight);
  EXPECT_EQ(s.cusp_edges, 16);
  EXPECT_LT(s.g1_max_deg, kExactG1Deg);  // the other edges stay smooth
}

TEST(HermitePatches, TessellationAgreesWithQuadrature) {
  QuadMesh m = split(split(capped_pentagon_prism()));
  project_to_ellipsoid(m, Vec3(120, 90, 200));
  auto r = build_patches(m);
  ASSERT_TRUE(r.ok());
  const SurfaceMeasures s = measure_surface(r->surface);
  const Tessellation t = tessellate_uniform(r->surface, 48);
  // Chordal error of a 48-fold tessellation: area and volume converge as 1/n^2; at
  // n = 48 both are within 1e-4 of the exact integrals for these patch sizes.
  EXPECT_NEAR(mesh_area(t.mesh) / s.area_mm2, 1.0, 1e-4);
  EXPECT_NEAR(mesh_volume(t.mesh) / s.volume_mm3, 1.0, 1e-4);
}

TEST(HermitePatches, NonManifoldMeshIsAnError) {
  QuadMesh m = cube();
  m.quads.pop_back();
  m.quad_segment.pop_back();
  auto r = build_patches(m);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ExitCode::kInternal);
}

TEST(HermitePatches, AdjacentExtraordinaryVerticesAreRefused) {
  QuadMesh m = cube();  // corners one edge apart
  project_to_ellipsoid(m, Vec3(1, 1, 1));
  auto r = build_patches(m);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("extraordinary"), std::string::npos) << r.error().message;
}

// The steps of build_patches, each through an input only it refuses or a figure only it
// fills (they are internal to hermite_patches.cpp).

// Regular vertex (row, column) of uv_sphere(kColumns, kRows, ...).
constexpr int kColumns = 16, kRows = 11;
int sphere_vertex(int row, int column) { return row * kColumns + column; }

void expect_refused(const QuadMesh& m, const std::string& what) {
  auto r = build_patches(m);
  ASSERT_FALSE(r.ok()) << what;
  EXPECT_EQ(r.error().code, ExitCode::kInternal);
  EXPECT_NE(r.error().message.find(what), std::string::npos) << r.error().message;
}

TEST(HermitePatchSteps, QuadsWithBadIndicesOrRepeatedVerticesAreRefused) {
  const QuadMesh sphere = uv_sphere(kColumns, kRows, Vec3(80, 60, 150));
  QuadMesh m = sphere;
  m.quads[3][2] = static_cast<int>(m.vertices.size());
  expect_refused(m, "quad 3 has a bad index");
  m = sphere;
  m.quads[3][3] = m.quads[3][1];
  expect_refused(m, "quad 3 repeats a vertex");
  m = sphere;
  const std::size_t pole_quad = m.quads.size() - 1;  // {P, P, a, b}
  m.quads[pole_quad][3] = m.quads[pole_quad][2];
  expect_refused(m, "pole quad " + std::to_string(pole_quad) + " is degenerate");
}

TEST(HermitePatchSteps, CuspEdgesMustBeMeshEdgesCrossingTheirVertices) {
  QuadMesh m = uv_sphere(kColumns, kRows, Vec3(80, 60, 150));
  m.cusp_edges = {{sphere_vertex(2, 0), sphere_vertex(4, 0)}};
  expect_refused(m, "a cusp edge is not a mesh edge");
  // Two cusp edges at a right angle: a corner, not a crease through the vertex.
  m.cusp_edges = {{sphere_vertex(2, 0), sphere_vertex(2, 1)},
                  {sphere_vertex(2, 0), sphere_vertex(3, 0)}};
  expect_refused(
      m, "vertex " + std::to_string(sphere_vertex(2, 0)) + " has cusp edges that do not cross it");
}

TEST(HermitePatchSteps, APoleOfTwoFansIsRefused) {
  QuadMesh m = uv_sphere(kColumns, kRows, Vec3(80, 60, 150));
  const int south = kColumns * kRows, north = south + 1;
  for (auto& q : m.quads) {
    for (int& v : q) {
      if (v == north) v = south;
    }
  }
  expect_refused(m, "pole " + std::to_string(south) + " does not close into one fan");
}

TEST(HermitePatchSteps, VerticesAreCountedByKindAndUnusedOnesNot) {
  QuadMesh m = uv_sphere(kColumns, kRows, Vec3(80, 60, 150));
  m.vertices.push_back(Vec3(1000, 0, 0));  // in no quad
  auto r = build_patches(m);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->stats.regular_vertices, kColumns * kRows);
  EXPECT_EQ(r->stats.poles, 2);
  EXPECT_EQ(r->stats.extraordinary_vertices, 0);
  EXPECT_EQ(r->stats.crease_vertices, 0);
  EXPECT_EQ(r->stats.moved_spoke_ends, 0);
  EXPECT_EQ(r->vertices.size(), m.vertices.size());
  EXPECT_EQ(r->vertices.back(), m.vertices.back());
}

}  // namespace
}  // namespace bodyskin
