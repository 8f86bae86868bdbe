#include "join/body_mesh.h"

#include <algorithm>
#include <cmath>
#include <string>

// How build_body_mesh joins the six segments (the contracts are in body_mesh.h). Join
// stage, paper section 3.5.
//
// Topology (all rows horizontal, columns counter-clockwise seen from above):
//  - each leg: rows from just above the sole up to the crotch; the sole is closed by a
//    pole (collapsed-row patches) at the floor;
//  - crotch: the top rows of the two legs share the vertices of their inner arcs
//    (k_c + 1 each): a seam of k_c edges from the front to the back of the crotch,
//    flagged as cusp edges (paper section 5.2). The legs' outer arcs form the torso's
//    first row. The two seam ends have 6 edges (extraordinary vertices);
//  - torso: rows from the crotch up to the armpits;
//  - armpits: each arm's top row shares its inner arc (k_a + 1 vertices) with the
//    torso's top row beside it: a smooth seam over the armpit with 6-edge
//    extraordinary vertices at its front and back (paper section 5.3). The torso's
//    remaining top row and the arms' outer arcs form the first row of head+shoulders;
//  - arms: rows from just above the hand tip up to the armpit; the tip is a pole;
//  - head and shoulders: rows up to just below the top of the head; the top is a pole.
//
// JoinOptions::foot_turning_share. Measured on the shared bodies: 0 -> 0.65 lowers the
// legs' worst mean vertex distance from 2.08 to 2.02 mm (toe tips), more moves columns off
// the foot's sides.
//
// JoinOptions::shoulder_blend_mm. Arms down, the head's rows go on straight up from the
// armpits' row and turn into the head's field over this height (smoothstep): the field's
// lowest slices mix the torso and the arms' roots, and their rows folded under the row
// below (the lip at armpit height). Measured on the four bodies, seed 1, with the fit
// (tools/evaluate_bodies): 0 / 40 / 60 mm: crossing triangle pairs 2268 / 1652 / 1569,
// armpit p95 distance 5.6-11.9 / 6.7-9.4 / 7.1-9.5 mm and normal p95 56-84 / 56-65 /
// 55-64 deg, area -1.3 … -2.3 / -1.6 … -2.2 / -1.6 … -2.2 %.

namespace bodyskin {

namespace {

using Vec3 = Eigen::Vector3d;

int even_at_least(double x, int minimum) {
  int n = std::max(minimum, static_cast<int>(std::lround(x)));
  return n + (n & 1);
}

double wrap01(double s) { return s - std::floor(s); }

// Over held-out arms, the head's rows are level from this many times the arm rings' top
// above the armpits up (the T-pose meshes of tools/evaluate_corpus: 40 of 48 within 1.5 %
// of area at 1.1 and 1.25, 38 at 1.5; at 2, the rows over the arms bent the neck's and
// folded it).
constexpr double kLevelAboveRise = 1.25;

// Builder state: positions and the quads with their segment.
struct Builder {
  QuadMesh m;
  int add(const Vec3& p) {
    m.vertices.push_back(p);
    return static_cast<int>(m.vertices.size()) - 1;
  }
  void quad(int a, int b, int c, int d, Segment s) {
    m.quads.push_back({a, b, c, d});
    m.quad_segment.push_back(s);
  }
  // Quads between two rows of equal length (closed loops), counter-clockwise seen
  // from outside when the rows run counter-clockwise seen from above and `upper` is
  // above `lower`.
  void band(const std::vector<int>& lower, const std::vector<int>& upper, Segment s) {
    const std::size_t n = lower.size();
    for (std::size_t j = 0; j < n; ++j) {
      quad(lower[j], lower[(j + 1) % n], upper[(j + 1) % n], upper[j], s);
    }
  }
  // A pole below a row (sole, arm tip) or above it (top of the head).
  void pole_below(int p, const std::vector<int>& row, Segment s) {
    for (std::size_t j = 0; j < row.size(); ++j) quad(p, p, row[(j + 1) % row.size()], row[j], s);
  }
  void pole_above(int p, const std::vector<int>& row, Segment s) {
    for (std::size_t j = 0; j < row.size(); ++j) quad(p, p, row[j], row[(j + 1) % row.size()], s);
  }
};

// Sigma of each loop vertex in `field`, made increasing around the loop. Where the
// field's own sigma is not monotonic along the loop (a concave junction), the loop's
// arc-length share is used instead.
std::vector<double> loop_sigmas(const CylinderField& field, const std::vector<Vec3>& loop) {
  const std::size_t n = loop.size();
  std::vector<double> s(n);
  bool monotonic = true;
  s[0] = field.sigma_of(loop[0]);
  for (std::size_t j = 1; j < n; ++j) {
    double d = wrap01(field.sigma_of(loop[j]) - field.sigma_of(loop[j - 1]));
    if (d <= 0 || d > 0.5) monotonic = false;
    s[j] = s[j - 1] + d;
  }
  if (monotonic && s[n - 1] - s[0] < 1.0) return s;
  double total = 0;
  std::vector<double> len(n, 0);
  for (std::size_t j = 1; j <= n; ++j) {
    total += (loop[j % n] - loop[j - 1]).norm();
    if (j < n) len[j] = total;
  }
  for (std::size_t j = 0; j < n; ++j) s[j] = s[0] + len[j] / total;
  return s;
}

// Halve the first and/or last interval of a row list: the rows next to a join, so
// that the spokes of the join's extraordinary vertices are short and their tangent
// plane (patch/hermite_patches.h) moves the spoke ends less.
std::vector<double> refine_at_joins(std::vector<double> z, bool at_bottom, bool at_top) {
  if (at_top && z.size() >= 2) z.insert(z.end() - 1, 0.5 * (z[z.size() - 2] + z.back()));
  if (at_bottom && z.size() >= 2) z.insert(z.begin() + 1, 0.5 * (z[0] + z[1]));
  return z;
}

// Three rows at least between joins and poles keep extraordinary vertices three
// edges apart (patch/hermite_patches.h).
constexpr int kMinRows = 3;

// The join's state, shared by its steps (legs, torso, arms, head, in that order: the
// vertices and quads are numbered as they are added).
struct Join {
  Join(const BodyFields& f, const JoinOptions& o) : fields(f), options(o) {}
  const BodyFields& fields;
  const JoinOptions& options;
  double ps = 0, zc = 0, za = 0, ztop = 0;
  bool held_out = false;
  // Columns of the legs and arms, and the edges of the crotch and armpit seams.
  int p_leg = 0, p_arm = 0, kc = 0, ka = 0;
  Builder b;
  BodyMesh out;
};

// Rows of one tube, row[r][j]: vertex indices.
struct Tube {
  std::vector<std::vector<int>> row;
};

// The rows of `f` from z0 to z1 (the last interval halved: a join above), `cols` columns
// from sigma0; the segment's grid figures into join.out.
Tube sample_tube(Join& join, const CylinderField& f, double z0, double z1, int cols, double sigma0,
                 Segment s, double turning_share) {
  Tube t;
  const std::vector<double> zs =
      refine_at_joins(f.row_heights(z0, z1, join.ps, kMinRows), false, true);
  const int n = static_cast<int>(zs.size()) - 1;
  for (int r = 0; r <= n; ++r) {
    const double z = zs[r];
    std::vector<int> row(cols);
    const std::vector<double> sig = f.column_sigmas(z, cols, sigma0, turning_share);
    for (int c = 0; c < cols; ++c) row[c] = join.b.add(f.eval(sig[c], z));
    t.row.push_back(std::move(row));
  }
  join.out.grid[index_of(s)].rows = n + 1;
  join.out.grid[index_of(s)].columns = cols;
  join.out.grid[index_of(s)].filled_fraction = f.filled_fraction();
  join.out.grid[index_of(s)].noise_mm = f.noise_mm();
  join.out.grid[index_of(s)].smooth_passes = f.smooth_passes();
  return t;
}

// Columns: legs and arms from their circumference near the join, for patches of about
// `ps`; the seams take about a quarter of each.
void count_columns(Join& join) {
  const CylinderField& leg_l = join.fields.of(Segment::kLeftLeg);
  const CylinderField& leg_r = join.fields.of(Segment::kRightLeg);
  const CylinderField& arm_l = join.fields.of(Segment::kLeftArm);
  const CylinderField& arm_r = join.fields.of(Segment::kRightArm);
  const double ps = join.ps, zc = join.zc;
  join.p_leg = even_at_least(std::max(leg_l.perimeter(zc - ps), leg_r.perimeter(zc - ps)) / ps, 12);
  join.p_arm = even_at_least(std::max(arm_l.perimeter(join.fields.left_arm.top - ps),
                                      arm_r.perimeter(join.fields.right_arm.top - ps)) /
                                 ps,
                             10);
  join.kc = std::max(2, join.p_leg / 4);
  join.ka = std::max(3, join.p_arm / 4);
  join.out.crotch_seam_edges = join.kc;
  join.out.armpit_seam_edges = join.ka;
}

// Both legs up to the crotch, their inner arcs one seam of cusp edges, the soles closed by
// poles. Returns the torso's first row: the legs' outer arcs and the seam's ends.
std::vector<int> join_legs(Join& join) {
  const CylinderField* leg_l = &join.fields.of(Segment::kLeftLeg);
  const CylinderField* leg_r = &join.fields.of(Segment::kRightLeg);
  const double ps = join.ps, zc = join.zc;
  const int p_leg = join.p_leg, kc = join.kc;
  Builder& b = join.b;
  // Sole rings a little above the lowest point, so the sole caps are nearly flat. The
  // height is measured (tools/evaluate_bodies, the four shared bodies x 3 seeds): the
  // legs' mean vertex distance is lowest at 9-10 mm (worst run 1.92 mm at 9; 2.02 at
  // 7.5, 2.12 at 12): lower, the ring samples the sparse, noisy lowest slices; higher,
  // the cap cuts the edge of the sole.
  const double sole_gap = std::min(0.36 * ps, 9.0);
  const Vec3 cl = leg_l->centre(zc), cr = leg_r->centre(zc);
  const double sig_l = leg_l->sigma_of(cr) - 0.5 * kc / p_leg;
  const double sig_r = leg_r->sigma_of(cl) - 0.5 * kc / p_leg;
  Tube L = sample_tube(join, *leg_l, leg_l->z0() + sole_gap, zc, p_leg, sig_l, Segment::kLeftLeg,
                       join.options.foot_turning_share);
  Tube R = sample_tube(join, *leg_r, leg_r->z0() + sole_gap, zc, p_leg, sig_r, Segment::kRightLeg,
                       join.options.foot_turning_share);
  // Crotch seam: L's inner vertex i meets R's inner vertex kc - i.
  std::vector<int> crotch_seam(kc + 1);
  auto& ltop = L.row.back();
  auto& rtop = R.row.back();
  for (int i = 0; i <= kc; ++i) {
    const int a = ltop[i], c = rtop[kc - i];
    b.m.vertices[a] = 0.5 * (b.m.vertices[a] + b.m.vertices[c]);
    crotch_seam[i] = a;
  }
  for (int i = 0; i <= kc; ++i) rtop[kc - i] = crotch_seam[i];
  for (int i = 0; i < kc; ++i) b.m.cusp_edges.push_back({crotch_seam[i], crotch_seam[i + 1]});
  for (std::size_t r = 0; r + 1 < L.row.size(); ++r)
    b.band(L.row[r], L.row[r + 1], Segment::kLeftLeg);
  for (std::size_t r = 0; r + 1 < R.row.size(); ++r)
    b.band(R.row[r], R.row[r + 1], Segment::kRightLeg);
  const int sole_l =
      b.add(Vec3(leg_l->centre(leg_l->z0()).x(), leg_l->centre(leg_l->z0()).y(), leg_l->z0()));
  const int sole_r =
      b.add(Vec3(leg_r->centre(leg_r->z0()).x(), leg_r->centre(leg_r->z0()).y(), leg_r->z0()));
  b.pole_below(sole_l, L.row.front(), Segment::kLeftLeg);
  b.pole_below(sole_r, R.row.front(), Segment::kRightLeg);

  std::vector<int> trow0;
  trow0.push_back(crotch_seam[kc]);
  for (int c = kc + 1; c < p_leg; ++c) trow0.push_back(ltop[c]);
  trow0.push_back(crotch_seam[0]);
  for (int c = kc + 1; c < p_leg; ++c) trow0.push_back(rtop[c]);
  return trow0;
}

// The torso's rows from the crotch (its first row, trow0) up to the armpits; their sigmas
// in the torso's field. The torso's quads are added after the arms' (join_arms).
struct TorsoRows {
  std::vector<std::vector<int>> rows;
  std::vector<double> sigma;  // per column
};

TorsoRows torso_rows(Join& join, const std::vector<int>& trow0) {
  const CylinderField* torso = &join.fields.of(Segment::kTorso);
  const double ps = join.ps, zc = join.zc, za = join.za;
  Builder& b = join.b;
  BodyMesh& out = join.out;
  const int nt = static_cast<int>(trow0.size());
  std::vector<Vec3> loop;
  for (int v : trow0) loop.push_back(b.m.vertices[v]);
  const std::vector<double> tsig = loop_sigmas(*torso, loop);
  const std::vector<double> tz =
      refine_at_joins(torso->row_heights(zc, za, ps, kMinRows), true, true);
  const int mt = static_cast<int>(tz.size()) - 1;
  std::vector<std::vector<int>> T{trow0};
  for (int r = 1; r <= mt; ++r) {
    const double z = tz[r];
    std::vector<int> row(nt);
    for (int j = 0; j < nt; ++j) row[j] = b.add(torso->eval(tsig[j], z));
    T.push_back(std::move(row));
  }
  out.grid[index_of(Segment::kTorso)] = {mt + 1, nt, torso->filled_fraction(), torso->noise_mm(),
                                         torso->smooth_passes()};
  return {std::move(T), tsig};
}

// An arm's tube joined to the torso's top row along the armpit seam.
struct ArmJoin {
  Tube tube;
  int start = 0;  // first torso column of the lateral arc
  std::vector<int> seam;
  int tip = -1;
};

// Both arms: their rows up to the armpits, each arm's inner arc shared with the torso's top
// row beside it (the seam), the hand tips closed by poles; then the torso's quads. Fails
// when the two seams would share a torso column.
Result<std::array<ArmJoin, 2>> join_arms(Join& join, TorsoRows& torso_rows) {
  const CylinderField* torso = &join.fields.of(Segment::kTorso);
  const double ps = join.ps, za = join.za;
  const bool held_out = join.held_out;
  const int p_arm = join.p_arm, ka = join.ka;
  Builder& b = join.b;
  std::vector<std::vector<int>>& T = torso_rows.rows;
  const std::vector<double>& tsig = torso_rows.sigma;
  const int nt = static_cast<int>(tsig.size());
  std::vector<int>& ttop = T.back();
  const auto nearest_column = [&](const Vec3& target) {
    const double s = torso->sigma_of(target);
    int best = 0;
    double bd = 2;
    for (int j = 0; j < nt; ++j) {
      const double d = std::abs(wrap01(tsig[j] - s + 0.5) - 0.5);
      if (d < bd) bd = d, best = j;
    }
    return best;
  };
  const double tip_gap = 0.5 * ps;
  const auto join_arm = [&](const CylinderField& arm, const ArmTube& at) {
    const Segment s = at.segment;
    ArmJoin a;
    // The seam is centred on the side facing the torso: toward its centre, or held out,
    // the armpit below the arm.
    const Vec3 ca = arm.centre(at.top), ct = held_out ? at.armpit : torso->centre(za);
    const double sig = arm.sigma_of(ct) - 0.5 * ka / p_arm;
    a.tube = sample_tube(join, arm, arm.z0() + tip_gap, at.top, p_arm, sig, s, 0.0);
    a.start = ((nearest_column(ca) - ka / 2) % nt + nt) % nt;
    auto& top = a.tube.row.back();
    if (held_out) {
      // The ring across a held-out arm meets the torso's top row only below the arm, and
      // the torso's column nearest the arm's centre can be a column or two off the seam
      // (an arm held forward: the ring's tilted plane): the start whose pairs lie closest.
      const auto spread = [&](int start) {
        double sum = 0;
        for (int i = 0; i <= ka; ++i)
          sum += (b.m.vertices[ttop[(start + i) % nt]] - b.m.vertices[top[ka - i]]).squaredNorm();
        return sum;
      };
      const int c = a.start;
      double best = spread(c);
      for (int d = -ka; d <= ka; ++d) {
        const int s2 = ((c + d) % nt + nt) % nt;
        if (const double v = spread(s2); v < best) a.start = s2, best = v;
      }
    }
    a.seam.resize(ka + 1);
    for (int i = 0; i <= ka; ++i) {
      const int t = ttop[(a.start + i) % nt], v = top[ka - i];
      b.m.vertices[t] = 0.5 * (b.m.vertices[t] + b.m.vertices[v]);
      a.seam[i] = t;
    }
    for (int i = 0; i <= ka; ++i) top[ka - i] = a.seam[i];
    for (std::size_t r = 0; r + 1 < a.tube.row.size(); ++r)
      b.band(a.tube.row[r], a.tube.row[r + 1], s);
    a.tip = b.add(arm.centre(arm.z0()));
    b.pole_below(a.tip, a.tube.row.front(), s);
    return a;
  };
  ArmJoin AL = join_arm(join.fields.of(Segment::kLeftArm), join.fields.left_arm);
  ArmJoin AR = join_arm(join.fields.of(Segment::kRightArm), join.fields.right_arm);
  const auto overlaps = [&](int s0, int s1) {
    for (int i = 0; i <= ka; ++i) {
      for (int k = 0; k <= ka; ++k) {
        if ((s0 + i) % nt == (s1 + k) % nt) return true;
      }
    }
    return false;
  };
  if (overlaps(AL.start, AR.start)) {
    return reconstruct_error(
        "join: the armpits are too close together on the torso to join the arms");
  }
  for (std::size_t r = 0; r + 1 < T.size(); ++r) b.band(T[r], T[r + 1], Segment::kTorso);
  return std::array<ArmJoin, 2>{std::move(AL), std::move(AR)};
}

// Head and shoulders: rows from the torso's top row (each armpit arc replaced by its arm's
// outer arc) up to just below the top of the head, closed there by a pole.
void join_head(Join& join, const TorsoRows& torso_rows, const std::array<ArmJoin, 2>& arms) {
  const CylinderField* head = &join.fields.of(Segment::kHead);
  const double ps = join.ps, za = join.za, ztop = join.ztop;
  const bool held_out = join.held_out;
  const int p_arm = join.p_arm, ka = join.ka;
  Builder& b = join.b;
  BodyMesh& out = join.out;
  const JoinOptions& options = join.options;
  const std::vector<int>& ttop = torso_rows.rows.back();
  const int nt = static_cast<int>(torso_rows.sigma.size());
  const ArmJoin &AL = arms[0], &AR = arms[1];
  std::vector<Vec3> loop;
  // The torso top row with each lateral arc replaced by its arm's outer arc.
  std::vector<int> hrow0;
  {
    std::vector<bool> skip(nt, false);
    for (const ArmJoin* a : {&AL, &AR}) {
      for (int i = 0; i <= ka; ++i) skip[(a->start + i) % nt] = true;
    }
    for (int j = 0; j < nt; ++j) {
      for (const ArmJoin* a : {&AL, &AR}) {
        if (j == a->start) {
          hrow0.push_back(a->seam[0]);
          const auto& top = a->tube.row.back();
          for (int k = ka + 1; k < p_arm; ++k) hrow0.push_back(top[k]);
          hrow0.push_back(a->seam[ka]);
        }
      }
      if (!skip[j]) hrow0.push_back(ttop[j]);
    }
  }
  const int nh = static_cast<int>(hrow0.size());
  for (int v : hrow0) loop.push_back(b.m.vertices[v]);
  const std::vector<double> hsig = loop_sigmas(*head, loop);
  const double top_gap = 0.4 * ps;
  const double zh1 = ztop - top_gap;
  const std::vector<double> hz =
      refine_at_joins(head->row_heights(za, zh1, ps, kMinRows), true, false);
  const int mh = static_cast<int>(hz.size()) - 1;
  // Held out, the arms' top rows rise over the arms: the first row of the head stands
  // d_j above za at column j. Its rows start there and take until zb = za +
  // kLevelAboveRise max d_j to become level (z = h + d_j (1 - (h - za) / (zb - za)) at the
  // row's height h), rising at least (kLevelAboveRise - 1) / kLevelAboveRise as fast as h,
  // so that no row crosses the one below. All d_j are 0 for arms down.
  std::vector<double> rise(nh, 0.0);
  double rise_max = 0;
  for (int j = 0; j < nh; ++j) {
    rise[j] = std::max(0.0, b.m.vertices[hrow0[j]].z() - za);
    rise_max = std::max(rise_max, rise[j]);
  }
  const double zb = za + std::min(kLevelAboveRise * rise_max, 0.8 * (zh1 - za));
  std::vector<std::vector<int>> H{hrow0};
  for (int r = 1; r <= mh; ++r) {
    const double h = hz[r];
    std::vector<int> row(nh);
    for (int j = 0; j < nh; ++j) {
      const double z = h < zb ? h + rise[j] * (1 - (h - za) / (zb - za)) : h;
      Vec3 p = head->eval(hsig[j], z);
      const double blend = options.shoulder_blend_mm;
      if (!held_out && h - za < blend) {
        // Just above the armpits the head's field is a poor guide (its slices hold the torso
        // and the arms' roots merging; their sector medians mix both): the first rows go on
        // straight up from the row below the join (torso and arms) and turn into the head's
        // field over `blend`, smoothly.
        const Vec3& base = b.m.vertices[hrow0[j]];
        const Vec3 up(base.x(), base.y(), z);
        const double t = (h - za) / blend, s = t * t * (3 - 2 * t);
        p = (1 - s) * up + s * p;
      }
      row[j] = b.add(p);
    }
    H.push_back(std::move(row));
  }
  for (std::size_t r = 0; r + 1 < H.size(); ++r) b.band(H[r], H[r + 1], Segment::kHead);
  const Vec3 ch = head->centre(ztop);
  const int crown = b.add(Vec3(ch.x(), ch.y(), ztop));
  b.pole_above(crown, H.back(), Segment::kHead);
  out.grid[index_of(Segment::kHead)] = {mh + 1, nh, head->filled_fraction(), head->noise_mm(),
                                        head->smooth_passes()};
}

}  // namespace

Result<BodyMesh> build_body_mesh(const BodyFields& fields, const JoinOptions& options) {
  Join join(fields, options);
  join.ps = options.patch_size_mm;
  join.zc = fields.z_crotch;
  join.za = fields.z_armpit;
  join.ztop = fields.z_top;
  join.held_out = fields.arms_held_out;
  join.out.z_crotch = join.zc;
  join.out.z_armpit = join.za;
  count_columns(join);
  const std::vector<int> trow0 = join_legs(join);
  TorsoRows torso = torso_rows(join, trow0);
  auto arms = join_arms(join, torso);
  BODYSKIN_TRY(arms);
  join_head(join, torso, *arms);
  join.out.mesh = std::move(join.b.m);
  return std::move(join.out);
}

}  // namespace bodyskin
