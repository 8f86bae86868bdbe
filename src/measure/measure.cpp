#include "measure/measure.h"

#include <algorithm>
#include <cmath>
#include <numbers>

// How measure.h's figures are computed (the contracts are in the header).
//
// Area and volume by Gauss-Legendre quadrature over every patch; volume by the
// divergence theorem, V = 1/3 * integral of (S . n) dA, which needs a closed,
// outward-oriented surface. gauss_legendre finds the rule by Newton's iteration on the
// Legendre polynomial P_n.
//
// Quadrature order. For a bicubic patch write S = a0 + a1 u + a2 u^2 + a3 u^3 (a_k
// cubic in v). Su is degree 2 and Sv degree 3 in u, so the volume integrand
// S . (Su x Sv) = det[S, Su, Sv] looks degree 8 in u; but its u^8 coefficient is
// det[a3, 3 a3, a3'] = 0 (a repeated column), so it is degree 7 in u, and likewise in v
// (the u^7 coefficient, det[a2, a3, a3'], is not zero in general). An n-point
// Gauss-Legendre rule is exact for degree 2n - 1: n >= 4 integrates the volume exactly,
// up to rounding (tests/measure: VolumeExactFromFourPoints; 3 points are not). Collapsed
// rows change nothing: the integrand is still that polynomial, merely zero along them.
// The area integrand |Su x Sv| is the square root of a polynomial of degree 10 in each
// variable: not a polynomial (except on flat patches, where it is the Jacobian, degree
// 5, exact from 3 points), so the area converges (exponentially: the integrand is
// analytic where Su x Sv != 0). The default of 8 points gives the volume exactly and the
// area to ~1e-9 relative on a coarse, strongly curved test torus of 48 patches (45 x 60
// degree spans), 2e-13 on a 32-patch sphere (AreaQuadratureConverges). On the sample
// body it is 4.2e-6 low against 32 points (1594308.2 vs 1594314.9 mm2): the error sits on
// the rough patches (poles, pinched or strongly skewed ones at the joins, where |Su x Sv|
// nearly vanishes). That is kept on purpose: OpenCASCADE's BRepGProp, hence FreeCAD's
// Shape.Area, integrate single-span bicubic faces with the same 8-point rule, so the
// report agrees with what CAD receivers compute from the exported faces to ~1e-12, and
// 4e-6 is far below the reconstruction's own error (~1 %). Cost grows as n^2.
//
// Segment volumes (segment_volume_mm3): each segment region is closed across its joins:
// the region's patches plus, over every shared edge whose two patches belong to different
// segments, the cone from one apex per pair of segments (the mean of the corners of their
// shared edges: the middle of the join loop) to the edge's curve. Both regions of a join
// use the same cone with opposite orientation, so the segment volumes add up to volume_mm3
// exactly (rounding aside); a flat join loop gives the volume cut off by its plane.
//
// G1 (g1_max_deg): mismatched edges have no common point, so only edges whose control
// points match are sampled. Where a normal is undefined (|Su x Sv| ~ 0 at a collapsed
// corner) the sample moves along the edge towards its middle by kNormalSteps: the same
// surface point on both patches.
//
// Poles (pole_max_deg). Per-edge G1 cannot see a pole without a tangent plane (a cone tip:
// neighbours agree along every shared edge), so the pole figure is the largest angle
// between the limit normals at the pole over every patch and direction meeting there.
//
// asymmetric_sides, g1_skipped_samples, g1_max_patch and g1_max_side are additions to the
// original contract of SurfaceMeasures.

namespace bodyskin {

namespace {

using Eigen::Vector3d;

constexpr int kMaxGaussPoints = 32;

// Su and Sv at parameter t along side `side` (as walked), from the two control rows
// next to the side only (the other Bernstein terms vanish on the boundary). Exactly
// the full tensor formula, but on a collapsed row the along-side derivative comes out
// as exactly zero and the cross derivative has no cancellation.
void side_derivatives(const ControlNet& cp, int side, double t, Vector3d* su, Vector3d* sv) {
  double b[4], d[4];
  bernstein(t, b, d);
  Vector3d along = Vector3d::Zero(), across = Vector3d::Zero();
  for (int k = 0; k < 4; ++k) {
    switch (side) {
      case 0:
        along += d[k] * cp[0][k];
        across += b[k] * (cp[1][k] - cp[0][k]);
        break;
      case 2:
        along += d[k] * cp[3][k];
        across += b[k] * (cp[3][k] - cp[2][k]);
        break;
      case 3:
        along += d[k] * cp[k][0];
        across += b[k] * (cp[k][1] - cp[k][0]);
        break;
      default:
        along += d[k] * cp[k][3];
        across += b[k] * (cp[k][3] - cp[k][2]);
        break;
    }
  }
  across *= 3.0;
  if (side == 0 || side == 2) {
    *su = along;
    *sv = across;
  } else {
    *su = across;
    *sv = along;
  }
}

// Unit normal at parameter t along a side; false where undefined.
bool side_normal(const ControlNet& cp, double diag2, int side, double t, Vector3d* n) {
  Vector3d su, sv;
  side_derivatives(cp, side, t, &su, &sv);
  const Vector3d c = su.cross(sv);
  const double len = c.norm();
  if (!(len >= kUndefinedNormalRelTol * diag2) || !std::isfinite(len)) return false;
  *n = c / len;
  return true;
}

// Limit of the unit normal at parameter t along a collapsed side (false where it is
// undefined too). On side 0 (v = 0) Su vanishes, Su(u, v) ~ v Suv(u, 0), so Su x Sv
// points along Suv x Sv; on side 2, Su ~ -(1 - v) Suv, the opposite; sides 3 and 1 in u
// likewise with Sv ~ u Suv and -(1 - u) Suv.
bool collapsed_side_normal(const ControlNet& cp, double diag2, int side, double t, Vector3d* n) {
  double b[4], d[4];
  bernstein(t, b, d);
  Vector3d twist = Vector3d::Zero(), across = Vector3d::Zero();  // Suv / 9 and Scross / 3
  for (int k = 0; k < 4; ++k) {
    Vector3d diff;
    switch (side) {
      case 0:
        diff = cp[1][k] - cp[0][k];
        break;
      case 2:
        diff = cp[3][k] - cp[2][k];
        break;
      case 3:
        diff = cp[k][1] - cp[k][0];
        break;
      default:
        diff = cp[k][3] - cp[k][2];
        break;
    }
    twist += d[k] * diff;
    across += b[k] * diff;
  }
  Vector3d c;
  switch (side) {
    case 0:
      c = twist.cross(across);
      break;  // Suv x Sv
    case 2:
      c = -twist.cross(across);
      break;  // -Suv x Sv
    case 3:
      c = across.cross(twist);
      break;  // Su x Suv
    default:
      c = -across.cross(twist);
      break;  // -Su x Suv
  }
  // twist and across are each ~diagonal / 3: scale the threshold accordingly.
  const double len = c.norm();
  if (!(len >= kUndefinedNormalRelTol * diag2 / 9.0) || !std::isfinite(len)) return false;
  *n = c / len;
  return true;
}

// Angle in degrees between unit vectors; atan2 keeps precision near 0 and 180.
double angle_deg(const Vector3d& a, const Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * (180.0 / std::numbers::pi);
}

// The patch walks sides 0 and 1 with increasing parameter and sides 2 and 3 against it
// when its boundary runs counter-clockwise in (u, v), i.e. positively about Su x Sv.
constexpr std::array<double, 4> kCounterClockwise = {1.0, 1.0, -1.0, -1.0};

// Adds to each segment's 3 V (about `ref`) the flux of x through the cones that close
// its region across the joins (SurfaceMeasures::segment_volume_mm3). For the cone
// x(s, t) = c + s (g(t) - c) over a side curve g, x . (x_s x x_t) = s c . (g x g'), so
// its flux is 1/2 of the integral of c . (g x g') dt; the cap is oriented against the
// patch's own walk of the curve, hence the minus sign. g x g' has degree 5: the 4-point
// rule is exact.
void add_join_cones(const PatchSurface& surface, const Vector3d& ref,
                    std::array<double, kSegmentCount>* three_vol) {
  const int np = static_cast<int>(surface.patches.size());
  const auto pair_key = [](int a, int b) {
    return std::min(a, b) * kSegmentCount + std::max(a, b);
  };
  std::array<Vector3d, kSegmentCount * kSegmentCount> apex_sum;
  apex_sum.fill(Vector3d::Zero());
  std::array<int, kSegmentCount * kSegmentCount> apex_count{};
  const auto crossing = [&](int p, int s) {
    const PatchSide& link = surface.adjacency[p][s];
    return link.patch >= 0 && surface.patches[link.patch].segment != surface.patches[p].segment;
  };
  for (int p = 0; p < np; ++p) {
    for (int s = 0; s < 4; ++s) {
      if (!crossing(p, s)) continue;
      const int k = pair_key(index_of(surface.patches[p].segment),
                             index_of(surface.patches[surface.adjacency[p][s].patch].segment));
      const auto pts = side_points(surface.patches[p], s);
      apex_sum[k] += pts[0] + pts[3] - 2.0 * ref;
      apex_count[k] += 2;
    }
  }
  const GaussRule rule = gauss_legendre(4);
  for (int p = 0; p < np; ++p) {
    for (int s = 0; s < 4; ++s) {
      if (!crossing(p, s)) continue;
      const int seg = index_of(surface.patches[p].segment);
      const int k = pair_key(seg, index_of(surface.patches[surface.adjacency[p][s].patch].segment));
      const Vector3d c = apex_sum[k] / apex_count[k];
      auto g = side_points(surface.patches[p], s);
      for (Vector3d& q : g) q -= ref;
      double integral = 0.0;
      for (std::size_t n = 0; n < rule.nodes.size(); ++n) {
        double b[4], d[4];
        bernstein(rule.nodes[n], b, d);
        const Vector3d x = b[0] * g[0] + b[1] * g[1] + b[2] * g[2] + b[3] * g[3];
        const Vector3d dx = d[0] * g[0] + d[1] * g[1] + d[2] * g[2] + d[3] * g[3];
        integral += rule.weights[n] * c.dot(x.cross(dx));
      }
      (*three_vol)[static_cast<std::size_t>(seg)] -= 0.5 * kCounterClockwise[s] * integral;
    }
  }
}

// Gauss-Legendre node k of the rule in use: the Bernstein values and derivatives there,
// and its weight.
struct Basis {
  double b[4], d[4], w;
};
using BasisTable = std::array<Basis, kMaxGaussPoints>;

// What the steps of measure_surface share: the figures so far and what the later steps
// need from the earlier ones.
struct Measuring {
  const PatchSurface& surface;
  int np;
  Vector3d ref;               // volume_reference
  int samples;                // per shared edge and per collapsed side
  std::vector<double> diag2;  // per patch: the control net's diagonal, squared
  std::array<double, kSegmentCount> segment_three_vol{};  // 3 V per segment, before the cones
  SurfaceMeasures m{};
};

// Volume about the centre of the control points' bounds instead of the origin: the
// same value for a closed surface (the integral of n dA vanishes), less cancellation
// for a body far from the origin, and invariant under translation.
Vector3d volume_reference(const PatchSurface& surface) {
  Vector3d lo = surface.patches[0].cp[0][0], hi = lo;
  for (const Patch& p : surface.patches) {
    for (const auto& row : p.cp) {
      for (const auto& q : row) {
        lo = lo.cwiseMin(q);
        hi = hi.cwiseMax(q);
      }
    }
  }
  return 0.5 * (lo + hi);
}

// Per patch: the scale of the thresholds for an undefined normal.
std::vector<double> squared_diagonals(const PatchSurface& surface, int np) {
  std::vector<double> diag2(static_cast<std::size_t>(np));
  for (int p = 0; p < np; ++p) {
    const double d = control_net_diagonal(surface.patches[p].cp);
    diag2[static_cast<std::size_t>(p)] = d * d;
  }
  return diag2;
}

// The G1 samples' parameters along an edge: t = k / (samples - 1), or the midpoint.
double sample_parameter(int k, int samples) {
  return samples == 1 ? 0.5 : static_cast<double>(k) / (samples - 1);
}

// Area and 3 V of one patch (control points `c`, about the volume reference) by the
// tensor rule of the first `ng` entries of `basis`.
void integrate_patch(const ControlNet& c, const BasisTable& basis, int ng, double* area,
                     double* three_vol) {
  double pa = 0.0, pv = 0.0;
  for (int iv = 0; iv < ng; ++iv) {
    const Basis& bv = basis[iv];
    Vector3d a[4], dv[4];  // contracted over the rows (v direction)
    for (int j = 0; j < 4; ++j) {
      a[j] = bv.b[0] * c[0][j] + bv.b[1] * c[1][j] + bv.b[2] * c[2][j] + bv.b[3] * c[3][j];
      dv[j] = bv.d[0] * c[0][j] + bv.d[1] * c[1][j] + bv.d[2] * c[2][j] + bv.d[3] * c[3][j];
    }
    double ra = 0.0, rv = 0.0;
    for (int iu = 0; iu < ng; ++iu) {
      const Basis& bu = basis[iu];
      const Vector3d s = bu.b[0] * a[0] + bu.b[1] * a[1] + bu.b[2] * a[2] + bu.b[3] * a[3];
      const Vector3d su = bu.d[0] * a[0] + bu.d[1] * a[1] + bu.d[2] * a[2] + bu.d[3] * a[3];
      const Vector3d sv = bu.b[0] * dv[0] + bu.b[1] * dv[1] + bu.b[2] * dv[2] + bu.b[3] * dv[3];
      const Vector3d n = su.cross(sv);
      ra += bu.w * n.norm();
      rv += bu.w * s.dot(n);
    }
    pa += bv.w * ra;
    pv += bv.w * rv;
  }
  *area = pa;
  *three_vol = pv;
}

// ---- Area and volume ----
// In all, per patch and per segment; the segments' 3 V stay in `ms` for the join cones.
void measure_area_volume(Measuring& ms, int gauss_points) {
  SurfaceMeasures& m = ms.m;
  const GaussRule rule = gauss_legendre(gauss_points);
  const int ng = static_cast<int>(rule.nodes.size());
  BasisTable basis{};
  for (int k = 0; k < ng; ++k) {
    bernstein(rule.nodes[k], basis[k].b, basis[k].d);
    basis[k].w = rule.weights[k];
  }

  double area = 0.0, three_vol = 0.0;
  for (const Patch& p : ms.surface.patches) {
    ControlNet c;
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) c[i][j] = p.cp[i][j] - ms.ref;
    }
    double pa, pv;
    integrate_patch(c, basis, ng, &pa, &pv);
    area += pa;
    three_vol += pv;
    m.patch_area_mm2.push_back(pa);
    const int seg = index_of(p.segment);
    if (seg >= 0 && seg < kSegmentCount) {
      m.segment_area_mm2[static_cast<std::size_t>(seg)] += pa;
      ms.segment_three_vol[static_cast<std::size_t>(seg)] += pv;
    }
  }
  m.area_mm2 = area;
  m.volume_mm3 = three_vol / 3.0;
}

// The G1 figure along the shared, matching, non-cusp edge of side s of patch p.
void measure_g1(Measuring& ms, int p, int s) {
  SurfaceMeasures& m = ms.m;
  const ControlNet& cp = ms.surface.patches[p].cp;
  const PatchSide& link = ms.surface.adjacency[p][s];
  const int q = link.patch, qs = link.side;
  const ControlNet& cq = ms.surface.patches[q].cp;
  const double d2p = ms.diag2[static_cast<std::size_t>(p)];
  const double d2q = ms.diag2[static_cast<std::size_t>(q)];
  for (int k = 0; k < ms.samples; ++k) {
    const double t0 = sample_parameter(k, ms.samples);
    Vector3d n1, n2;
    bool ok = side_normal(cp, d2p, s, t0, &n1) &&
              side_normal(cq, d2q, qs, link.reversed ? 1.0 - t0 : t0, &n2);
    for (std::size_t st = 0; !ok && st < kNormalSteps.size(); ++st) {
      // Step along the shared edge towards its middle: still the same surface point
      // on both patches, off a collapsed corner.
      const double t = t0 + 2.0 * kNormalSteps[st] * (0.5 - t0);
      ok = side_normal(cp, d2p, s, t, &n1) &&
           side_normal(cq, d2q, qs, link.reversed ? 1.0 - t : t, &n2);
    }
    if (!ok) {
      ++m.g1_skipped_samples;
      continue;
    }
    const double a = angle_deg(n1, n2);
    if (a > m.g1_max_deg || m.g1_max_patch < 0) {
      m.g1_max_deg = a;
      m.g1_max_patch = p;
      m.g1_max_side = s;
    }
  }
}

// ---- Sides, links, G1 ----
// Every side by its link; each shared edge once, from its lower (patch, side).
void measure_sides(Measuring& ms) {
  SurfaceMeasures& m = ms.m;
  for (int p = 0; p < ms.np; ++p) {
    const Patch& patch = ms.surface.patches[p];
    for (int s = 0; s < 4; ++s) {
      const bool degenerate = side_is_degenerate(patch, s);
      if (degenerate) ++m.degenerate_sides;
      const LinkState state = check_link(ms.surface, p, s);
      if (state == LinkState::kNone) {
        if (!degenerate) ++m.open_sides;
        continue;
      }
      if (state == LinkState::kAsymmetric) {
        ++m.asymmetric_sides;
        continue;
      }
      const PatchSide& link = ms.surface.adjacency[p][s];
      const int q = link.patch, qs = link.side;
      if (q < p || (q == p && qs < s)) continue;  // counted from the other side
      ++m.shared_edges;
      if (link.cusp) ++m.cusp_edges;
      if (state == LinkState::kMismatched) {
        ++m.mismatched_edges;  // no common surface point to compare normals at
        continue;
      }
      if (link.cusp) continue;
      measure_g1(ms, p, s);
    }
  }
}

// A collapsed side: where it is, how close another must be to meet it, its pole and its
// limit normals.
struct Collapsed {
  Vector3d at;
  double tol;
  int group;
  std::vector<Vector3d> normals;
};

std::vector<Collapsed> collapsed_sides(const Measuring& ms) {
  std::vector<Collapsed> collapsed;
  for (int p = 0; p < ms.np; ++p) {
    const Patch& patch = ms.surface.patches[p];
    const double d2 = ms.diag2[static_cast<std::size_t>(p)];
    for (int s = 0; s < 4; ++s) {
      if (!side_is_degenerate(patch, s)) continue;
      Collapsed c{side_points(patch, s)[0], kDegenerateSideRelTol * std::sqrt(d2), -1, {}};
      for (int k = 0; k < ms.samples; ++k) {
        const double t = sample_parameter(k, ms.samples);
        Vector3d nrm;
        if (collapsed_side_normal(patch.cp, d2, s, t, &nrm)) c.normals.push_back(nrm);
      }
      collapsed.push_back(std::move(c));
    }
  }
  return collapsed;
}

// ---- Poles: limit normals of every collapsed side meeting at one point ----
void measure_poles(Measuring& ms) {
  SurfaceMeasures& m = ms.m;
  std::vector<Collapsed> collapsed = collapsed_sides(ms);
  for (std::size_t i = 0; i < collapsed.size(); ++i) {
    if (collapsed[i].group >= 0) continue;
    collapsed[i].group = m.poles++;
    std::vector<std::size_t> members = {i};
    for (std::size_t j = i + 1; j < collapsed.size(); ++j) {
      if (collapsed[j].group < 0 &&
          (collapsed[j].at - collapsed[i].at).norm() <= collapsed[i].tol + collapsed[j].tol) {
        collapsed[j].group = collapsed[i].group;
        members.push_back(j);
      }
    }
    std::vector<const Vector3d*> all;
    for (std::size_t k : members) {
      for (const Vector3d& nrm : collapsed[k].normals) all.push_back(&nrm);
    }
    for (std::size_t a = 0; a < all.size(); ++a) {
      for (std::size_t b = a + 1; b < all.size(); ++b) {
        m.pole_max_deg = std::max(m.pole_max_deg, angle_deg(*all[a], *all[b]));
      }
    }
  }
}

}  // namespace

GaussRule gauss_legendre(int n) {
  n = std::clamp(n, 1, kMaxGaussPoints);
  GaussRule r;
  r.nodes.assign(static_cast<std::size_t>(n), 0.0);
  r.weights.assign(static_cast<std::size_t>(n), 0.0);
  const int half = (n + 1) / 2;
  for (int i = 0; i < half; ++i) {
    // Root i of P_n (descending from near 1), Newton from the usual asymptotic guess.
    double z = std::cos(std::numbers::pi * (i + 0.75) / (n + 0.5));
    double dp = 1.0;
    for (int iter = 0; iter < 100; ++iter) {
      double p1 = 1.0, p0 = 0.0;
      for (int j = 1; j <= n; ++j) {  // three-term recurrence: p1 = P_j(z), p0 = P_{j-1}(z)
        const double pm = p0;
        p0 = p1;
        p1 = ((2.0 * j - 1.0) * z * p0 - (j - 1.0) * pm) / j;
      }
      dp = n * (z * p1 - p0) / (z * z - 1.0);
      const double step = p1 / dp;
      z -= step;
      if (std::abs(step) < 1e-16) break;
    }
    // Recompute P_n' at the converged root for the weight.
    {
      double p1 = 1.0, p0 = 0.0;
      for (int j = 1; j <= n; ++j) {
        const double pm = p0;
        p0 = p1;
        p1 = ((2.0 * j - 1.0) * z * p0 - (j - 1.0) * pm) / j;
      }
      dp = n * (z * p1 - p0) / (z * z - 1.0);
    }
    const double w = 2.0 / ((1.0 - z * z) * dp * dp);  // on [-1, 1]
    // Map to [0, 1]: x = (1 -+ z) / 2, weight w / 2. Middle node of odd n is z = 0.
    const std::size_t lo = static_cast<std::size_t>(i), hi = static_cast<std::size_t>(n - 1 - i);
    r.nodes[lo] = 0.5 - 0.5 * z;
    r.nodes[hi] = 0.5 + 0.5 * z;
    r.weights[lo] = 0.5 * w;
    r.weights[hi] = 0.5 * w;
  }
  if (n % 2 == 1) r.nodes[static_cast<std::size_t>(n / 2)] = 0.5;
  return r;
}

SurfaceMeasures measure_selection(const PatchSurface& surface, const SurfaceMeasures& whole,
                                  const std::vector<int>& patches) {
  SurfaceMeasures m;
  for (int p : patches) {
    const std::size_t i = static_cast<std::size_t>(p);
    const double a = whole.patch_area_mm2.at(i);
    m.area_mm2 += a;
    m.patch_area_mm2.push_back(a);
    const int seg = index_of(surface.patches.at(i).segment);
    if (seg >= 0 && seg < kSegmentCount) m.segment_area_mm2[static_cast<std::size_t>(seg)] += a;
  }
  return m;
}

SurfaceMeasures measure_surface(const PatchSurface& surface, const MeasureOptions& options) {
  const int np = static_cast<int>(surface.patches.size());
  if (np == 0) return SurfaceMeasures{};  // nothing enclosed: not watertight

  Measuring ms{.surface = surface,
               .np = np,
               .ref = volume_reference(surface),
               .samples = std::max(options.g1_samples, 1),
               .diag2 = squared_diagonals(surface, np)};
  measure_area_volume(ms, options.gauss_points);
  measure_sides(ms);
  SurfaceMeasures& m = ms.m;
  m.watertight = m.open_sides == 0 && m.mismatched_edges == 0 && m.asymmetric_sides == 0;
  if (m.watertight) add_join_cones(surface, ms.ref, &ms.segment_three_vol);
  for (int g = 0; g < kSegmentCount; ++g) {
    m.segment_volume_mm3[static_cast<std::size_t>(g)] =
        m.watertight ? ms.segment_three_vol[static_cast<std::size_t>(g)] / 3.0 : 0.0;
  }
  measure_poles(ms);
  return std::move(ms.m);
}

}  // namespace bodyskin
