// The limbs in the merge tree. A branch is significant when it lived at least
// kMinBranchFraction of the body height; the others (fingers, occlusion fragments, the
// chin) fold into the branch they died into. A standing human gives exactly this tree:
// the two legs are born at the floor and the younger dies into the elder at the crotch;
// the elder goes on as the torso, and each arm, born at its hand tip, dies into it at
// its armpit; the head is the top of the elder. Hands hanging below the crotch are their
// own branches, not legs: the tree follows branches, it does not count clusters.
//
// Each way the tree can differ from that gives its own message (LimbFailure), and says
// whether a wider gap may mend it: a body whose slices fell apart into big parts.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "segment/segment_steps.h"

namespace bodyskin::segment_steps {
namespace {

// A solid whose slices' widths stay within this ratio over the middle of its height is
// described as a block or column, otherwise as a ball or blob (error messages only).
constexpr double kEvenWidthRatio = 0.85;
// A branch living less than this share of the body height is a detail (a finger is
// ~5%, an arm ~30%, a leg ~47%).
constexpr double kMinBranchFraction = 0.1;
// A branch that never joins the body is a separate part when it also holds this share
// of the points (each leg ~20%); smaller ones are loose fragments (an inner thigh seen
// through the gap between the legs only), labelled by their nearest neighbours.
constexpr double kMinPartShare = 0.05;
// A leg is born within this share of the height above the lowest slice.
constexpr double kFloorBandFraction = 0.08;
// The crotch of a standing adult is at ~0.45-0.5 of the height; outside this band the
// legs touch somewhere else (knees) or the branch is not a leg.
constexpr double kMinCrotchFraction = 0.3, kMaxCrotchFraction = 0.65;
// Armpits sit at ~0.72-0.78 of the height, the two within a few per cent of each
// other; an arm joining the torso lower down, or much lower than the other, touches
// the torso below its armpit.
constexpr double kMinArmpitFraction = 0.62, kMaxArmpitFraction = 0.83;
constexpr double kMaxArmpitDifference = 0.08;
// Limbs apart: somewhere below where it joins, a leg or an arm is further than this
// many gaps from the rest of the body (MakeHuman: knees ~100 mm apart, hands ~300 mm
// from the hips; the halves of a skirt ~30 mm, the rays' spacing). Looked at in this
// many slices of the limb, with at most kApartMaxPoints points a side.
constexpr double kMinApartGaps = 2.0;
constexpr int kApartSamples = 12;
constexpr std::size_t kApartMaxPoints = 150;

// Arms held out sideways (a T-pose) leave no branch: they are part of the torso's slices at
// the shoulders, which are then far wider than the waist. The widest slice above
// kHeldOutFromFraction of the height is held out when wider than kHeldOutRatio times the
// narrowest between kWaistLowFraction and kWaistHighFraction (a slice's width: the diagonal
// of its points' box, so that a turned body measures the same); held_out.cpp finds them. The
// bundled neutral body's mesh in its A-pose (arms ~45 degrees out): 3.0 (867 mm across above 65 %
// of the height, the waist 292 mm); the segment tests' mannequin with its arms at 90 degrees: 5.0
// by its sizes (1860 mm against 372 mm); the same mesh with its arms swung up 50 degrees as the
// corpus swings its scan's (a T-pose): 10; swung up 30 degrees (70-75 out): 4.6. Only looked at
// when the arms were not found.
constexpr double kHeldOutFromFraction = 0.65;
constexpr double kWaistLowFraction = 0.5, kWaistHighFraction = 0.62;
constexpr double kHeldOutRatio = 4.0;

// Slices a branch lived: from its birth to its death, or to past its top while alive.
int life(const Branch& b) { return (b.death < 0 ? b.top + 1 : b.death) - b.birth; }

// The limbs while they are looked for: any number of arms, -1 for a leg not found.
struct Candidates {
  int main = -1, leg = -1;
  std::vector<int> arms;
};

// The candidate that branch b folds into, or -1.
int resolve(const Tree& t, const Candidates& c, int b) {
  while (b >= 0 && b != c.main && b != c.leg && (c.arms.empty() || b != c.arms[0]) &&
         (c.arms.size() < 2 || b != c.arms[1])) {
    b = t.branches[b].parent;
  }
  return b;
}

// The widest distance (mm) between branch `young` and the rest of the body over a sample
// of the slices it lived through.
double apart(const Tree& t, const Candidates& cand, int young) {
  const auto& br = t.branches;
  double widest = 0;
  const int stride = std::max(1, (br[young].death - br[young].birth) / kApartSamples);
  for (int k = br[young].birth; k < br[young].death; k += stride) {
    std::vector<int> mine, others;
    for (int c = t.slice_first_cluster[k]; c < t.slice_first_cluster[k + 1]; ++c) {
      const int r = resolve(t, cand, t.clusters[c].branch);
      if (r < 0) continue;
      const auto [a0, a1] = t.points(c);
      (r == young ? mine : others).insert((r == young ? mine : others).end(), a0, a1);
    }
    if (mine.empty() || others.empty()) continue;
    // In the scan's gaps: where the slices' gap is wider (sparser points), so is the rays' spacing.
    const double d = std::sqrt(
        closest_pair(t, mine.begin(), mine.end(), others.begin(), others.end(), kApartMaxPoints)
            .d2);
    widest = std::max(widest, d * t.gap / t.gap_at(k));
  }
  return widest;
}

// The sides of the box about slice k's points (x, y), or nothing for an empty slice.
std::optional<Eigen::Vector2d> slice_box(const Tree& t, int k) {
  if (t.slice_first_point[k] == t.slice_first_point[k + 1]) return std::nullopt;
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (int i = t.slice_first_point[k]; i < t.slice_first_point[k + 1]; ++i) {
    lo = lo.cwiseMin(t.pt(i));
    hi = hi.cwiseMax(t.pt(i));
  }
  return hi - lo;
}

// Whether the slices show arms held out sideways.
bool arms_held_out(const Tree& t, const Slicing& s) {
  double waist = 1e300, widest = 0;
  for (int k = 0; k < t.slices(); ++k) {
    const std::optional<Eigen::Vector2d> box = slice_box(t, k);
    const double f = s.fraction(k), w = box ? box->norm() : 0.0;
    if (f >= kWaistLowFraction && f <= kWaistHighFraction && w > 0) waist = std::min(waist, w);
    if (f >= kHeldOutFromFraction) widest = std::max(widest, w);
  }
  return waist < 1e299 && widest > kHeldOutRatio * waist;
}

// Arms raised above the head die into nothing from the floor up (their hands are the top of
// the tree): the top kRaisedTopFraction of the height then holds two parts, each at least
// kRaisedPartShare of the slice's points, further apart than kRaisedApartFraction of the
// height (two hands), in over half its slices. The top of an A-pose is the crown, one part.
// The lowest such slice, or -1.
constexpr double kRaisedTopFraction = 0.05, kRaisedPartShare = 0.1, kRaisedApartFraction = 0.1;
int arms_raised(const Tree& t, const Slicing& s) {
  int hits = 0, slices = 0, first = -1;
  const double apart = kRaisedApartFraction * s.count * s.step;
  for (int k = 0; k < t.slices(); ++k) {
    if (s.fraction(k) < 1 - kRaisedTopFraction) continue;
    ++slices;
    const int n = t.slice_first_point[k + 1] - t.slice_first_point[k];
    std::vector<Eigen::Vector2d> parts;
    for (int c = t.slice_first_cluster[k]; c < t.slice_first_cluster[k + 1]; ++c) {
      if (t.clusters[c].count >= kRaisedPartShare * n) parts.push_back(t.clusters[c].centroid);
    }
    bool two = false;
    for (std::size_t i = 0; i < parts.size(); ++i) {
      for (std::size_t j = i + 1; j < parts.size(); ++j)
        two |= (parts[i] - parts[j]).norm() > apart;
    }
    if (two) {
      ++hits;
      if (first < 0) first = k;
    }
  }
  return slices > 0 && 2 * hits > slices ? first : -1;
}

// The message for a scan that never branches: what the solid looks like. A block or
// column keeps its width over its height, a ball swells and narrows (widths over the
// middle 80 % of the height).
std::string never_branches(const Tree& t, const Slicing& s, const Extent& extent) {
  const int h_slices = s.count;
  double wmin = 1e300, wmax = 0;
  for (int k = h_slices / 10; k < h_slices * 9 / 10 && k < t.slices(); ++k) {
    const std::optional<Eigen::Vector2d> box = slice_box(t, k);
    if (!box) continue;
    const double w = box->maxCoeff();
    wmin = std::min(wmin, w), wmax = std::max(wmax, w);
  }
  const bool even = wmax > 0 && wmin / wmax >= kEvenWidthRatio;
  return "not a standing human: the scan never branches (no legs apart, no arms clear of the "
         "torso in any slice): one solid, " +
         mm(extent.span) + " wide, " + mm(extent.height) + " tall, " +
         (even ? "of even width from bottom to top (a block or a column)"
               : "swelling and narrowing with height (a ball or a blob)");
}

}  // namespace

namespace {
int min_branch_life(const Slicing& s) {
  return std::max(3, static_cast<int>(std::ceil(kMinBranchFraction * s.count)));
}
}  // namespace

std::size_t count_long_branches(const Tree& t, const Slicing& s) {
  const int min_life = min_branch_life(s);
  return static_cast<std::size_t>(std::count_if(
      t.branches.begin(), t.branches.end(), [&](const Branch& b) { return life(b) >= min_life; }));
}

namespace {

// find_limbs' steps, over the tree and the candidates they pick.
struct LimbFind {
  const Tree& t;
  const Slicing& s;
  const Extent& extent;
  int min_life = 0;    // slices a significant branch lives
  int floor_band = 0;  // slices above the lowest where a leg is born
  Candidates cand = {};
  double min_apart = 0;                          // a limb is this far from the body (mm)...
  bool legs_fused = false, arm_against = false;  // ...or not (drop_fused)
  bool significant(int b) const { return life(t.branches[b]) >= min_life; }
};

LimbSearch limb_failure(std::string message, bool retry = false) {
  return LimbSearch{{}, LimbFailure{std::move(message), retry}};
}

// Other big alive branches are separate parts that never join the main one
// (small ones are loose fragments: an inner thigh seen through the gap).
std::optional<LimbSearch> separate_parts(const LimbFind& f, std::size_t points) {
  const auto& br = f.t.branches;
  std::vector<int> big_roots;
  for (int b = 0; b < static_cast<int>(br.size()); ++b) {
    if (br[b].death < 0 && f.significant(b) &&
        static_cast<double>(br[b].points) >= kMinPartShare * static_cast<double>(points)) {
      big_roots.push_back(b);
    }
  }
  if (big_roots.size() <= 1) return std::nullopt;
  std::string parts;
  for (int b : big_roots) {
    if (!parts.empty()) parts += ", ";
    parts += "z " + mm(f.s.z(br[b].birth)) + " to " + mm(f.s.z(br[b].top));
  }
  const bool from_floor = std::all_of(big_roots.begin(), big_roots.end(),
                                      [&](int b) { return br[b].birth <= f.floor_band; });
  return limb_failure("not a standing human: " + std::to_string(big_roots.size()) +
                          " separate parts that never join (" + parts + ")" +
                          (from_floor ? ": only the legs scanned?" : ""),
                      true);
}

// The crotch: a leg (born at the floor) dying into the main branch.
void pick_leg(LimbFind& f) {
  const auto& br = f.t.branches;
  Candidates& cand = f.cand;
  for (int b = 0; b < static_cast<int>(br.size()); ++b) {
    if (b == cand.main || br[b].parent != cand.main || !f.significant(b)) continue;
    if (br[b].birth > f.floor_band) continue;
    if (cand.leg < 0 || life(br[b]) > life(br[cand.leg])) cand.leg = b;
  }
}

// The arms: other branches dying into the main one above the crotch.
void pick_arms(LimbFind& f) {
  const auto& br = f.t.branches;
  Candidates& cand = f.cand;
  for (int b = 0; b < static_cast<int>(br.size()); ++b) {
    if (b == cand.main || b == cand.leg || br[b].parent != cand.main || !f.significant(b)) continue;
    if (br[b].birth <= f.floor_band) continue;
    if (cand.leg >= 0 && br[b].death <= br[cand.leg].death) continue;
    cand.arms.push_back(b);
  }
  std::sort(cand.arms.begin(), cand.arms.end(),
            [&](int a, int b) { return life(br[a]) > life(br[b]); });
  if (cand.arms.size() > 2) cand.arms.resize(2);
}

// Limbs must be seen apart somewhere: two halves of one column (a long skirt, an
// arm pressed to the torso) may come apart in the slices only because the heads'
// rays miss the fold between them, never by much more than the rays' spacing.
void drop_fused(LimbFind& f) {
  Candidates& cand = f.cand;
  f.min_apart = kMinApartGaps * f.t.gap;
  f.legs_fused = cand.leg >= 0 && apart(f.t, cand, cand.leg) < f.min_apart;
  std::vector<int> clear;
  for (int a : cand.arms) {
    if (apart(f.t, cand, a) >= f.min_apart) clear.push_back(a);
  }
  f.arm_against = clear.size() < cand.arms.size();
  if (f.legs_fused) cand.leg = -1;
  cand.arms = clear;
}

// The failure when there is no leg, or it joins the main branch outside the crotch's band.
std::optional<LimbSearch> check_crotch(const LimbFind& f) {
  const Candidates& cand = f.cand;
  const Slicing& s = f.s;
  if (cand.leg < 0 && cand.arms.empty()) return limb_failure(never_branches(f.t, s, f.extent));
  if (cand.leg < 0) {
    return limb_failure(std::string("crotch not found: the legs are not apart (") +
                        (f.legs_fused ? "never more than " + mm(f.min_apart) +
                                            " apart: legs together, or a long skirt"
                                      : std::string("a single branch rises from the floor: a leg "
                                                    "missing from the scan, or the legs together "
                                                    "(a long skirt)")) +
                        "; paper section 3.2 assumes the legs apart below the crotch)");
  }
  const int kc = f.t.branches[cand.leg].death - 1;
  if (s.fraction(kc) < kMinCrotchFraction || s.fraction(kc) > kMaxCrotchFraction) {
    return limb_failure("crotch not found: the legs join at z " + mm(s.z(kc)) + ", " +
                            percent(s.fraction(kc)) + " of the height (a crotch is at " +
                            percent(kMinCrotchFraction) + "-" + percent(kMaxCrotchFraction) +
                            "): the legs are not apart up to the crotch",
                        s.fraction(kc) > kMaxCrotchFraction);
  }
  return std::nullopt;
}

// Fewer than two arms: held out sideways (found later), or the failure saying why.
LimbSearch without_two_arms(const LimbFind& f) {
  const Candidates& cand = f.cand;
  const Slicing& s = f.s;
  if (arms_held_out(f.t, s)) {
    Limbs held{cand.main, cand.leg, {-1, -1}, true};
    return {held, std::nullopt};
  }
  if (const int k = arms_raised(f.t, s); k >= 0) {
    return limb_failure("armpits not found: the arms are raised above the head (at z " +
                        mm(s.z(k)) +
                        ", the top of the scan, two hands apart); paper section 3.2 assumes the "
                        "arms down beside the torso, or held out sideways");
  }
  if (!f.arm_against) {
    // Nothing lies against the torso: the missing branch is not in the scan at all.
    return limb_failure(std::string("armpits not found: ") +
                        (cand.arms.empty() ? "no arm leaves" : "only one arm leaves") +
                        " the torso (an arm missing from the scan, or held against the body "
                        "from the shoulder down; paper section 3.2 assumes both arms clear of "
                        "the torso below the armpits)");
  }
  // A candidate arm lies against the torso.
  return limb_failure(std::string("armpits not found: ") +
                      (cand.arms.empty() ? "the arms touch" : "one arm touches") +
                      " the torso (an arm lies against it, never more than " + mm(f.min_apart) +
                      " from it; paper section 3.2 assumes the arms clear of the torso below the "
                      "armpits)");
}

// The failure when an arm joins the torso outside the armpits' band, or the two far apart.
std::optional<LimbSearch> check_armpits(const LimbFind& f) {
  const auto& br = f.t.branches;
  const Candidates& cand = f.cand;
  const Slicing& s = f.s;
  for (int a : cand.arms) {
    const int k = br[a].death - 1;
    if (s.fraction(k) < kMinArmpitFraction || s.fraction(k) > kMaxArmpitFraction) {
      return limb_failure("armpits not found: an arm joins the torso at z " + mm(s.z(k)) + ", " +
                              percent(s.fraction(k)) + " of the height (armpits are at " +
                              percent(kMinArmpitFraction) + "-" + percent(kMaxArmpitFraction) +
                              "): the arm touches the torso below the armpit",
                          s.fraction(k) > kMaxArmpitFraction);
    }
  }
  const int ka = br[cand.arms[0]].death - 1, kb = br[cand.arms[1]].death - 1;
  if (std::abs(s.fraction(ka) - s.fraction(kb)) > kMaxArmpitDifference) {
    return limb_failure("armpits not found: the arms join the torso at z " +
                        mm(s.z(std::min(ka, kb))) + " and " + mm(s.z(std::max(ka, kb))) + ", " +
                        percent(std::abs(s.fraction(ka) - s.fraction(kb))) +
                        " of the height apart: one arm touches the torso below its armpit");
  }
  return std::nullopt;
}

}  // namespace

LimbSearch find_limbs(const Tree& t, const Slicing& s, std::size_t points, const Extent& extent) {
  LimbFind f{t, s, extent};
  f.min_life = min_branch_life(s);
  f.floor_band = std::max(2, static_cast<int>(std::ceil(kFloorBandFraction * s.count)));
  f.cand.main = find_main(t);
  if (auto found = separate_parts(f, points)) return *found;
  pick_leg(f);
  pick_arms(f);
  drop_fused(f);
  if (auto found = check_crotch(f)) return *found;
  if (f.cand.arms.size() < 2) return without_two_arms(f);
  if (auto found = check_armpits(f)) return *found;
  const Candidates& cand = f.cand;
  return {Limbs{cand.main, cand.leg, {cand.arms[0], cand.arms[1]}}, std::nullopt};
}

Parts resolve_parts(const std::vector<Eigen::Vector3d>& p, const Slicing& s, const Tree& t,
                    const Limbs& limbs) {
  const auto& br = t.branches;
  std::vector<int> of_branch(br.size(), -1);
  for (int b = 0; b < static_cast<int>(br.size()); ++b) {
    int r = b;
    while (r >= 0 && r != limbs.main && r != limbs.leg && r != limbs.arms[0] && r != limbs.arms[1])
      r = br[r].parent;
    of_branch[b] = r;
  }
  return Parts{p, s, t, limbs, std::move(of_branch)};
}

std::vector<int> Parts::slice_points(int k, int part) const {
  std::vector<int> v;
  for (int c = tree.slice_first_cluster[k]; c < tree.slice_first_cluster[k + 1]; ++c) {
    if (of_cluster(c) != part) continue;
    const auto [a0, a1] = tree.points(c);
    v.insert(v.end(), a0, a1);
  }
  return v;
}

}  // namespace bodyskin::segment_steps
