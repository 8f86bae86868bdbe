// evaluate_bodies: the reconstruction's figures against the ground-truth bodies.
//
// For each MakeHuman body (metres, Y up) and seed: stand it in the virtual scanner,
// scan it (default scanner settings unless given), reconstruct with default options,
// and compare with the mesh: area, volume, distance from the mesh's vertices to the
// surface per segment (mean, 95th percentile), watertightness, G1, an independent area
// and volume from a fine tessellation of the patches, and the shape the other way (issue
// 14: from the surface to the mesh, distance and normal deviation by segment and near the
// joins; measure_shape).
//
//   build/tools/evaluate_bodies [--bodies DIR] [--seeds 1,2,3] [--noise MM] [--json FILE] [--views
//   DIR]
//                               [--arms-in DEG] (the arms turned as simulate --arms-in)
//                               [--rotate DEG] (the body turned about the vertical)
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/axes.h"
#include "core/closest_point.h"
#include "exporters/render/render_views.h"
#include "io/mesh_reader.h"
#include "measure/crossings.h"
#include "reconstruct/reconstruct.h"
#include "simulate/body_line_scanner.h"
#include "simulate/placement.h"
#include "simulate/pose.h"
#include "tessellate/tessellate.h"

using namespace bodyskin;

namespace {

// Tessellation used as the independent check and for distances: 32 x 32 per patch
// puts the chordal error far below the figures compared (patches ~25 mm: sagitta of
// a 0.8 mm chord on a 50 mm radius is 0.002 mm).
constexpr int kTessellation = 32;
// A mesh vertex this far from the surface is "unseen detail" (between the fingers,
// inner pockets, ear folds) for the area-gap breakdown.
constexpr double kUnseenMm = 5.0;

// Area of the horizontal section of a closed, outward-oriented mesh at height z: each
// crossing triangle contributes its chord, walked with the outside on its right seen
// from above (direction z x n), to the shoelace sum.
double section_area(const TriMesh& m, double z) {
  double twice = 0;
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d* v[3] = {&m.vertices[t[0]], &m.vertices[t[1]], &m.vertices[t[2]]};
    Eigen::Vector2d pts[2];
    int k = 0;
    for (int e = 0; e < 3 && k < 2; ++e) {
      const Eigen::Vector3d& a = *v[e];
      const Eigen::Vector3d& b = *v[(e + 1) % 3];
      if ((a.z() < z) == (b.z() < z)) continue;
      const double u = (z - a.z()) / (b.z() - a.z());
      pts[k++] = (a + u * (b - a)).head<2>();
    }
    if (k != 2) continue;
    const Eigen::Vector3d n = (*v[1] - *v[0]).cross(*v[2] - *v[0]);
    Eigen::Vector2d p = pts[0], q = pts[1];
    if ((q - p).dot(Eigen::Vector2d(-n.y(), n.x())) < 0) std::swap(p, q);
    twice += p.x() * q.y() - p.y() * q.x();
  }
  return 0.5 * twice;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// The shape against the truth (issue 14): from the surface to the true mesh, on a
// tessellation kShapeTessellation segments a patch side (its vertices, ~equal shares of
// each patch), the distance to the mesh and the angle between the surface's exact normal
// and the mesh's smooth normal (area-weighted vertex normals, interpolated at the closest
// point), by group: the segments, and the joins (patches within kJoinMm of a patch of
// another segment: armpit = an arm's with the torso or head, shoulder = the head's with
// the torso, crotch = a leg's with the other or the torso). The hands (an arm's patches
// within kHandMm of the hand's landmark, its lowest point) are a group of their own, not
// the arms'.
constexpr int kShapeTessellation = 8;
constexpr double kJoinMm = 50.0;
constexpr double kHandMm = 150.0;
enum Group { kGTorso, kGLegs, kGArms, kGHands, kGHead, kGArmpit, kGShoulder, kGCrotch, kGroups };
constexpr const char* kGroupNames[kGroups] = {"torso", "legs",   "arms",     "hands",
                                              "head",  "armpit", "shoulder", "crotch"};
struct Shape {
  std::array<std::vector<double>, kGroups> distance, angle;
};

Group segment_group(Segment s) {
  switch (s) {
    case Segment::kTorso:
      return kGTorso;
    case Segment::kLeftLeg:
    case Segment::kRightLeg:
      return kGLegs;
    case Segment::kLeftArm:
    case Segment::kRightArm:
      return kGArms;
    default:
      return kGHead;
  }
}

// The join of two segments' patches, or kGroups for none.
Group join_group(Segment a, Segment b) {
  const Group ga = segment_group(a), gb = segment_group(b);
  if (a == b) return kGroups;
  if (ga == kGArms || gb == kGArms) {
    const Group o = ga == kGArms ? gb : ga;
    return o == kGTorso || o == kGHead ? kGArmpit : kGroups;
  }
  if ((ga == kGHead && gb == kGTorso) || (ga == kGTorso && gb == kGHead)) return kGShoulder;
  if (ga == kGLegs || gb == kGLegs) {
    const Group o = ga == kGLegs ? gb : ga;
    return o == kGLegs || o == kGTorso ? kGCrotch : kGroups;
  }
  return kGroups;
}

// `t`: the surface's tessellation at kShapeTessellation.
Shape measure_shape(const TriMesh& truth, const PatchSurface& surface, const Tessellation& t,
                    const std::array<Eigen::Vector3d, 2>& hands) {
  Shape out;
  const std::size_t np = surface.patches.size();
  std::vector<int> vertex_patch(t.mesh.vertices.size(), -1);
  std::vector<Eigen::Vector3d> centre(np, Eigen::Vector3d::Zero());
  std::vector<int> centre_n(np, 0);
  for (std::size_t k = 0; k < t.mesh.triangles.size(); ++k) {
    for (int v : t.mesh.triangles[k]) {
      if (vertex_patch[v] >= 0) continue;
      vertex_patch[v] = t.triangle_patch[k];
      centre[t.triangle_patch[k]] += t.mesh.vertices[v];
      ++centre_n[t.triangle_patch[k]];
    }
  }
  for (std::size_t q = 0; q < np; ++q) centre[q] /= std::max(1, centre_n[q]);
  std::vector<Group> join(np, kGroups);
  for (std::size_t q = 0; q < np; ++q) {
    double best = kJoinMm * kJoinMm;
    for (std::size_t o = 0; o < np; ++o) {
      const Group g = join_group(surface.patches[q].segment, surface.patches[o].segment);
      if (g == kGroups) continue;
      const double d2 = (centre[q] - centre[o]).squaredNorm();
      if (d2 < best) best = d2, join[q] = g;
    }
  }
  std::vector<Eigen::Vector3d> smooth(truth.vertices.size(), Eigen::Vector3d::Zero());
  for (const auto& tri : truth.triangles) {
    const Eigen::Vector3d n = (truth.vertices[tri[1]] - truth.vertices[tri[0]])
                                  .cross(truth.vertices[tri[2]] - truth.vertices[tri[0]]);
    for (int v : tri) smooth[v] += n;  // |n| = twice the area: area-weighted
  }
  const auto cp = closest_points(truth, t.mesh.vertices);
  for (std::size_t v = 0; v < cp.size(); ++v) {
    if (cp[v].triangle < 0 || vertex_patch[v] < 0) continue;
    const auto& tri = truth.triangles[cp[v].triangle];
    const Eigen::Vector3d &a = truth.vertices[tri[0]], &b = truth.vertices[tri[1]],
                          &c = truth.vertices[tri[2]];
    // Barycentric coordinates of the closest point.
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double n2 = std::max(1e-300, n.squaredNorm());
    const Eigen::Vector3d& x = cp[v].point;
    const double wa = (c - b).cross(x - b).dot(n) / n2, wb = (a - c).cross(x - c).dot(n) / n2;
    const Eigen::Vector3d m =
        (wa * smooth[tri[0]] + wb * smooth[tri[1]] + (1 - wa - wb) * smooth[tri[2]]).normalized();
    const double cosine = std::clamp(m.dot(t.normals[v]), -1.0, 1.0);
    const double angle = std::acos(cosine) * 180.0 / 3.14159265358979323846;
    const int q = vertex_patch[v];
    Group g = segment_group(surface.patches[q].segment);
    if (g == kGArms &&
        std::min((centre[q] - hands[0]).norm(), (centre[q] - hands[1]).norm()) < kHandMm)
      g = kGHands;
    out.distance[g].push_back(cp[v].distance);
    out.angle[g].push_back(angle);
    if (join[q] != kGroups) {
      out.distance[join[q]].push_back(cp[v].distance);
      out.angle[join[q]].push_back(angle);
    }
  }
  return out;
}

std::vector<std::string> split(const std::string& s, char c) {
  std::vector<std::string> out;
  std::string cur;
  for (char ch : s) {
    if (ch == c)
      out.push_back(cur), cur.clear();
    else
      cur += ch;
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::string dir = BODYSKIN_DEFAULT_BODIES_DIR, json_path, vertices_path;
  std::string views_dir;  // --views: PNGs of each run (exporters/render)
  bool print_bands = false, print_sections = false;
  std::vector<std::uint64_t> seeds = {1, 2, 3};
  std::vector<std::string> bodies = {"mh_body_raw", "mh_body_neutral", "mh_body_female",
                                     "mh_body_male"};
  ScannerOptions scanner;
  double arms_in = 0;  // simulate --arms-in: degrees toward the torso (-50: a T-pose)
  Placement place;     // --rotate: the body turned about the vertical
  ReconstructOptions opts;
  opts.check_crossings = true;  // the report's own 4 x 4 count, printed beside the 8 x 8
  opts.units = Units::kMillimetres;
  opts.up = UpAxis::kZ;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "error: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--bodies")
      dir = next();
    else if (a == "--seeds") {
      seeds.clear();
      for (auto& s : split(next(), ',')) seeds.push_back(std::stoull(s));
    } else if (a == "--only")
      bodies = split(next(), ',');
    else if (a == "--noise")
      scanner.noise_mm = std::stod(next());
    else if (a == "--patch-size")
      opts.join.patch_size_mm = std::stod(next());
    else if (a == "--json")
      json_path = next();
    else if (a == "--views")
      views_dir = next();
    else if (a == "--bands")
      print_bands = true;
    else if (a == "--sections")
      print_sections = true;
    else if (a == "--vertices")
      vertices_path = next();
    else if (a == "--smooth")
      opts.grid.field.smooth_passes = std::stoi(next());
    else if (a == "--sectors")
      opts.grid.field.sectors = std::stoi(next());
    else if (a == "--foot-turning")
      opts.join.foot_turning_share = std::stod(next());
    else if (a == "--fit-fairness")
      opts.fit.fairness = std::stod(next());
    else if (a == "--fit-reach")
      opts.fit.reach_mm = std::stod(next());
    else if (a == "--no-fit")
      opts.fit.enabled = false;
    else if (a == "--no-untangle")
      opts.untangle.enabled = false;
    else if (a == "--untangle-rounds")
      opts.untangle.max_rounds = std::stoi(next());
    else if (a == "--untangle-tangential")
      opts.untangle.tangential_rounds = std::stoi(next());
    else if (a == "--shoulder-blend")
      opts.join.shoulder_blend_mm = std::stod(next());
    else if (a == "--slice")
      opts.grid.field.slice_mm = std::stod(next());
    else if (a == "--arms-in")
      arms_in = std::stod(next());
    else if (a == "--rotate")
      place.rotate_deg = std::stod(next());
    else {
      std::fprintf(
          stderr,
          "usage: evaluate_bodies [--bodies DIR] [--only a,b] [--seeds 1,2,3] [--noise "
          "MM] [--patch-size MM] [--json FILE] [--views DIR] [--bands] [--sections] [--smooth N] "
          "[--sectors N] [--slice MM] [--foot-turning SHARE] [--fit-fairness W] "
          "[--no-fit] [--no-untangle] [--untangle-rounds N] [--untangle-tangential N] "
          "[--shoulder-blend MM] [--arms-in DEG] [--rotate DEG] "
          "[--vertices CSV]\n");
      return 2;
    }
  }

  nlohmann::json all = nlohmann::json::array();
  std::printf("%-16s %4s | %8s %7s | %8s %7s | %6s %5s %6s | %8s %8s | %s\n", "body", "seed",
              "area m2", "err %", "vol m3", "err %", "tight", "g1deg", "patch", "tessA %",
              "tessV %", "distance mean/p95 mm: torso legs arms head");
  int failures = 0;
  for (const auto& name : bodies) {
    auto mesh = read_mesh(dir + "/" + name + ".obj");
    if (!mesh.ok()) {
      std::fprintf(stderr, "error: %s\n", mesh.error().message.c_str());
      return 3;
    }
    auto ax = normalize_axes(mesh->vertices, Units::kMetres, UpAxis::kY);
    if (!ax.ok()) {
      std::fprintf(stderr, "error: %s\n", ax.error().message.c_str());
      return 3;
    }
    stand_in_scanner(*mesh, place);
    if (arms_in != 0) swing_arms(*mesh, arms_in);
    const double area = mesh_area(*mesh), volume = mesh_volume(*mesh);
    for (std::uint64_t seed : seeds) {
      scanner.seed = seed;
      SimulatedScan scan = simulate_scan(*mesh, scanner);
      auto r = reconstruct(std::move(scan.cloud), opts);
      nlohmann::json row = {{"body", name},
                            {"seed", seed},
                            {"mesh_area_m2", area / 1e6},
                            {"mesh_volume_m3", volume / 1e9}};
      if (!r.ok()) {
        std::printf("%-16s %4llu | FAILED: %s\n", name.c_str(),
                    static_cast<unsigned long long>(seed), r.error().message.c_str());
        row["error"] = r.error().message;
        all.push_back(row);
        ++failures;
        continue;
      }
      if (!views_dir.empty()) {
        // The standard views (exporters/render) of each run, in a folder of its own.
        const std::string dir = views_dir + "/" + name + "_s" + std::to_string(seed);
        std::filesystem::create_directories(dir);
        const Status v = render_views(r->patches.surface,
                                      body_views(r->segmentation.landmarks, r->patches.surface),
                                      body_view_paths(dir));
        if (!v.ok()) std::fprintf(stderr, "error: %s\n", v.error().message.c_str());
      }
      const SurfaceMeasures& m = r->measures;
      const Tessellation t = tessellate_uniform(r->patches.surface, kTessellation);
      const double tess_area = mesh_area(t.mesh), tess_volume = mesh_volume(t.mesh);
      const auto cp = closest_points(t.mesh, mesh->vertices);
      std::array<std::vector<double>, kSegmentCount> dist;
      std::array<double, kSegmentCount> unseen_area{};
      std::vector<double> vertex_area(mesh->vertices.size(), 0);
      for (const auto& tri : mesh->triangles) {
        const Eigen::Vector3d& a = mesh->vertices[tri[0]];
        const double ta =
            0.5 * (mesh->vertices[tri[1]] - a).cross(mesh->vertices[tri[2]] - a).norm();
        for (int k = 0; k < 3; ++k) vertex_area[tri[k]] += ta / 3;
      }
      // Signed distance (surface outside the mesh > 0) by segment and 100 mm band of
      // height, for --bands.
      struct Band {
        double signed_d_area = 0, area = 0, abs_d = 0;  // sums of d * area, area, |d|
        int vertices = 0;
      };
      std::map<std::pair<int, int>, Band> bands;
      // --vertices: every mesh vertex with its signed distance and segment, for plots.
      std::ofstream vertices_csv;
      if (!vertices_path.empty()) {
        vertices_csv.open(vertices_path + "." + name + "." + std::to_string(seed) + ".csv");
        vertices_csv << "x,y,z,signed_mm,segment,patch\n";
      }
      for (std::size_t v = 0; v < cp.size(); ++v) {
        const Segment s = r->patches.surface.patches[t.triangle_patch[cp[v].triangle]].segment;
        const auto& tri = t.mesh.triangles[cp[v].triangle];
        const Eigen::Vector3d n = (t.mesh.vertices[tri[1]] - t.mesh.vertices[tri[0]])
                                      .cross(t.mesh.vertices[tri[2]] - t.mesh.vertices[tri[0]]);
        const double signed_d =
            (mesh->vertices[v] - cp[v].point).dot(n) < 0 ? cp[v].distance : -cp[v].distance;
        if (vertices_csv.is_open()) {
          const Eigen::Vector3d& x = mesh->vertices[v];
          vertices_csv << x.x() << ',' << x.y() << ',' << x.z() << ',' << signed_d << ','
                       << to_string(s) << ',' << t.triangle_patch[cp[v].triangle] << '\n';
        }
        auto& band = bands[{index_of(s), static_cast<int>(mesh->vertices[v].z() / 100)}];
        band.signed_d_area += signed_d * vertex_area[v];
        band.area += vertex_area[v];
        band.abs_d += cp[v].distance;
        ++band.vertices;
        dist[index_of(s)].push_back(cp[v].distance);
        if (cp[v].distance > kUnseenMm) unseen_area[index_of(s)] += vertex_area[v];
      }
      const auto mean = [](const std::vector<double>& v) {
        double s = 0;
        for (double x : v) s += x;
        return v.empty() ? 0.0 : s / static_cast<double>(v.size());
      };
      std::vector<double> legs = dist[index_of(Segment::kLeftLeg)],
                          arms = dist[index_of(Segment::kLeftArm)];
      legs.insert(legs.end(), dist[index_of(Segment::kRightLeg)].begin(),
                  dist[index_of(Segment::kRightLeg)].end());
      arms.insert(arms.end(), dist[index_of(Segment::kRightArm)].begin(),
                  dist[index_of(Segment::kRightArm)].end());
      const auto& torso = dist[index_of(Segment::kTorso)];
      const auto& headd = dist[index_of(Segment::kHead)];
      const double area_err = 100 * (m.area_mm2 / area - 1),
                   vol_err = 100 * (m.volume_mm3 / volume - 1);
      std::printf(
          "%-16s %4llu | %8.4f %+7.2f | %8.5f %+7.2f | %6s %5.2f %6zu | %+8.4f %+8.4f | %.2f/%.2f "
          "%.2f/%.2f %.2f/%.2f %.2f/%.2f\n",
          name.c_str(), static_cast<unsigned long long>(seed), m.area_mm2 / 1e6, area_err,
          m.volume_mm3 / 1e9, vol_err, m.watertight ? "yes" : "NO", m.g1_max_deg,
          r->patches.surface.patches.size(), 100 * (tess_area / m.area_mm2 - 1),
          100 * (tess_volume / m.volume_mm3 - 1), mean(torso), percentile(torso, 0.95), mean(legs),
          percentile(legs, 0.95), mean(arms), percentile(arms, 0.95), mean(headd),
          percentile(headd, 0.95));
      row["area_m2"] = m.area_mm2 / 1e6;
      row["volume_m3"] = m.volume_mm3 / 1e9;
      for (const Segment sg : kAllSegments)
        row["segment_area_m2"][to_string(sg)] = m.segment_area_mm2[index_of(sg)] / 1e6;
      row["area_error_pct"] = area_err;
      row["volume_error_pct"] = vol_err;
      row["watertight"] = m.watertight;
      row["g1_max_deg"] = m.g1_max_deg;
      row["cusp_edges"] = m.cusp_edges;
      row["patch_count"] = r->patches.surface.patches.size();
      row["tessellation_area_rel"] = tess_area / m.area_mm2 - 1;
      row["tessellation_volume_rel"] = tess_volume / m.volume_mm3 - 1;
      nlohmann::json d = nlohmann::json::object(), u = nlohmann::json::object();
      for (Segment s : kAllSegments) {
        d[to_string(s)] = {{"mean_mm", mean(dist[index_of(s)])},
                           {"p95_mm", percentile(dist[index_of(s)], 0.95)},
                           {"vertices", dist[index_of(s)].size()}};
        u[to_string(s)] = unseen_area[index_of(s)] / 1e6;
      }
      row["distance"] = d;
      // One coarse tessellation (8 x 8 a patch) for the sections, the shape and the crossings.
      const Tessellation coarse = tessellate_uniform(r->patches.surface, kShapeTessellation);
      if (print_sections) {
        // Volume by 100 mm bands of height from horizontal sections every 5 mm, mesh
        // against the surface (the coarse tessellation: enough for sections, and fast).
        constexpr double kSectionStep = 5.0;
        std::map<int, std::pair<double, double>> vol;
        const double top = bounds_of(mesh->vertices).max.z();
        for (double z = kSectionStep / 2; z < top; z += kSectionStep) {
          auto& v = vol[static_cast<int>(z / 100)];
          v.first += section_area(*mesh, z) * kSectionStep;
          v.second += section_area(coarse.mesh, z) * kSectionStep;
        }
        for (const auto& [band, v] : vol) {
          std::printf(
              "    z %4d-%4d mm: mesh %8.1f cm3, surface %8.1f cm3, difference %+7.1f cm3\n",
              band * 100, band * 100 + 100, v.first / 1e3, v.second / 1e3,
              (v.second - v.first) / 1e3);
        }
      }
      if (print_bands) {
        for (const auto& [key, b] : bands) {
          std::printf(
              "    %-10s z %4d-%4d mm: area-weighted signed distance %+6.2f mm over %7.1f cm2: "
              "%+7.1f cm3; %6d vertices, mean distance %5.2f mm\n",
              to_string(kAllSegments[key.first]), key.second * 100, key.second * 100 + 100,
              b.signed_d_area / b.area, b.area / 100, b.signed_d_area / 1000, b.vertices,
              b.abs_d / b.vertices);
        }
      }
      row["mesh_area_beyond_5mm_m2"] = u;
      {
        // Where the area gap is: mesh area the surface does not come within 5 mm of
        // (between the fingers, inner pockets of the face, ear folds, toes), by the
        // segment of the nearest patch.
        double legs_u =
            unseen_area[index_of(Segment::kLeftLeg)] + unseen_area[index_of(Segment::kRightLeg)];
        double arms_u =
            unseen_area[index_of(Segment::kLeftArm)] + unseen_area[index_of(Segment::kRightArm)];
        double total_u = 0;
        for (double x : unseen_area) total_u += x;
        const double gap = area - m.area_mm2;
        std::printf(
            "    area gap (mesh - surface) %+.4f m2; mesh area farther than %.0f mm from the "
            "surface, bridged "
            "by it: %.4f m2 (head %.4f, arms/hands %.4f, legs/feet %.4f, torso %.4f)\n",
            gap / 1e6, kUnseenMm, total_u / 1e6, unseen_area[index_of(Segment::kHead)] / 1e6,
            arms_u / 1e6, legs_u / 1e6, unseen_area[index_of(Segment::kTorso)] / 1e6);
      }
      {
        const Landmarks& lm = r->segmentation.landmarks;
        const Shape shape =
            measure_shape(*mesh, r->patches.surface, coarse, {lm.left_hand, lm.right_hand});
        std::printf(
            "    shape, surface to mesh: distance mean/p95/p99/max mm, normal p50/p95 deg:");
        nlohmann::json sj = nlohmann::json::object();
        for (int g = 0; g < kGroups; ++g) {
          const auto& d = shape.distance[g];
          const auto& a = shape.angle[g];
          const double dmax = d.empty() ? 0.0 : *std::max_element(d.begin(), d.end());
          std::printf("%s %s %.2f/%.2f/%.2f/%.1f %.1f/%.1f", g == kGArmpit ? ";" : "",
                      kGroupNames[g], mean(d), percentile(d, 0.95), percentile(d, 0.99), dmax,
                      percentile(a, 0.5), percentile(a, 0.95));
          sj[kGroupNames[g]] = {{"mean_mm", mean(d)},
                                {"p95_mm", percentile(d, 0.95)},
                                {"p99_mm", percentile(d, 0.99)},
                                {"max_mm", dmax},
                                {"normal_p50_deg", percentile(a, 0.5)},
                                {"normal_p95_deg", percentile(a, 0.95)},
                                {"samples", d.size()}};
        }
        std::printf("\n");
        row["shape"] = sj;
      }
      {
        // Crossing triangles of the 8 x 8 tessellation, by the group of their patches (a
        // pair counted in each of its two triangles' segment groups when they differ).
        const SelfIntersections x = self_intersections(coarse.mesh);
        std::array<int, kSegmentCount> by{};
        std::vector<char> crossing(r->patches.surface.patches.size(), 0);
        for (const auto& [a, b] : x.pairs) {
          const int pa = coarse.triangle_patch[a], pb = coarse.triangle_patch[b];
          crossing[pa] = crossing[pb] = 1;
          const Segment sa = r->patches.surface.patches[pa].segment;
          const Segment sb = r->patches.surface.patches[pb].segment;
          ++by[index_of(sa)];
          if (sb != sa) ++by[index_of(sb)];
        }
        int patches = 0;
        for (char c : crossing) patches += c;
        std::printf(
            "    self-intersections (8 x 8 a patch): %zu crossing triangle pairs in %d patches;",
            x.pairs.size(), patches);
        nlohmann::json sx = {
            {"pairs", x.pairs.size()}, {"patches", patches}, {"refused", x.refused}};
        for (Segment g : kAllSegments) {
          std::printf(" %s %d", to_string(g), by[index_of(g)]);
          sx["by_segment"][to_string(g)] = by[index_of(g)];
        }
        // Where: each crossing patch's middle (u = v = 1/2), for plots.
        sx["patch_middles_mm"] = nlohmann::json::array();
        for (std::size_t q = 0; q < crossing.size(); ++q) {
          if (!crossing[q]) continue;
          const Eigen::Vector3d c = patch_point(r->patches.surface.patches[q].cp, 0.5, 0.5);
          sx["patch_middles_mm"].push_back(
              {std::lround(c.x()), std::lround(c.y()), std::lround(c.z())});
        }
        if (x.refused) std::printf("; %d triangles refused (non-manifold)", x.refused);
        // The reconstruction's own check (the report's self_intersections: 4 x 4), against it.
        if (r->crossings) {
          std::size_t both = 0;
          for (int q : r->crossings->patches) both += crossing[q] ? 1 : 0;
          std::printf("; the report's (%d x %d): %zu patches, %zu of them among these",
                      r->crossings->segments_per_side, r->crossings->segments_per_side,
                      r->crossings->patches.size(), both);
          sx["report_patches"] = r->crossings->patches.size();
          sx["report_patches_among"] = both;
          // The untangle stage's last check is incremental (untangle/untangle.cpp): the
          // whole surface's check at the same tessellation must give the same pairs.
          const SurfaceCrossings whole =
              surface_crossings(r->patches.surface, r->crossings->segments_per_side);
          if (whole.pairs != r->crossings->pairs) {
            std::printf("; MISMATCH: a whole check finds %zu patches, %d triangle pairs",
                        whole.patches.size(), whole.triangle_pairs);
            ++failures;
          }
        }
        std::printf("\n");
        row["self_intersections"] = sx;
      }
      all.push_back(row);
      if (!m.watertight) ++failures;
    }
  }
  if (!json_path.empty()) {
    std::ofstream(json_path) << all.dump(2) << "\n";
  }
  return failures ? 1 : 0;
}
