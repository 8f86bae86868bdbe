// bodyskin simulate MESH -o SCAN.ply: scan a ground-truth mesh with the virtual
// body-line scanner, and print (and write with --truth) its exact area, volume and
// height.
#include <array>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "cli/cli_util.h"
#include "cli/commands.h"
#include "core/atomic_file.h"
#include "core/axes.h"
#include "core/json_text.h"
#include "core/temp_registry.h"
#include "core/tri_mesh.h"
#include "io/mesh_reader.h"
#include "io/ply_writer.h"
#include "simulate/body_line_scanner.h"
#include "simulate/depth_camera.h"
#include "simulate/placement.h"
#include "simulate/pose.h"

namespace bodyskin::cli {

namespace {

struct SimulateOptions {
  std::string mesh, out, truth;
  AxesOptions axes;
  ScannerOptions scanner;
  double rotate_deg = 0.0;
  std::vector<double> offset{0.0, 0.0};
  double height_mm = 0.0;     // 0: keep the mesh's own size
  double thigh_gap_mm = 0.0;  // > 0: the legs brought to this gap first (simulate/pose.h)
  double arms_in_deg = 0.0;   // the arms turned this far toward the torso first (pose.h)
  std::string out_units = "mm";
  std::string out_up = "z";
  bool no_walls = false;
  bool ascii = false;
  bool verbose = false;
  int depth_views = 0;  // --depth-camera: views of a depth camera instead of the booth
  double depth_pitch_deg = 0;
};

// The scan is simulated in mm, Z up; write it in the units and up axis asked for
// (the inverse of core/axes.h apply_axes).
void to_output_axes(PointCloud& cloud, Units units, UpAxis up) {
  const double s = 1.0 / millimetres_per_unit(units);
  for (auto& p : cloud.positions) {
    switch (up) {
      case UpAxis::kY:
        p = Eigen::Vector3d(p.x(), p.z(), -p.y()) * s;
        break;
      case UpAxis::kMinusY:
        p = Eigen::Vector3d(p.x(), -p.z(), p.y()) * s;
        break;
      case UpAxis::kMinusZ:
        p = Eigen::Vector3d(p.x(), -p.y(), -p.z()) * s;
        break;
      case UpAxis::kZ:
      case UpAxis::kAuto:
        p *= s;
        break;
    }
  }
}

// The truth (when asked for) written, then every output committed together.
Status commit_with_truth(const SimulateOptions& o, const nlohmann::json& truth,
                         OutputSet& outputs) {
  if (!o.truth.empty()) {
    auto f = AtomicOutput::create(o.truth);
    BODYSKIN_TRY(f);
    f->write(dump_json(truth, 2) + "\n");
    if (Status s = f->commit(); !s.ok()) return s;
  }
  return outputs.commit_all();
}

// The body read, posed and placed in the scanner, and its truth: what the steps of both
// scanners (the booth, the depth camera) share.
struct BodyInScanner {
  TriMesh mesh;
  AxesDecision axes;
  std::optional<LegPose> legs;
  double area_mm2 = 0, volume_mm3 = 0, height_mm = 0;
};

void print_mesh_and_truth(const SimulateOptions& o, const BodyInScanner& body) {
  const TriMesh& mesh = body.mesh;
  const std::optional<LegPose>& legs = body.legs;
  std::printf("mesh    %s: %zu vertices, %zu triangles; %s\n", o.mesh.c_str(), mesh.vertices.size(),
              mesh.triangles.size(), body.axes.describe().c_str());
  if (legs) {
    std::printf(
        "legs    crotch at %.0f mm, the thighs %.1f mm apart at their narrowest (z %.0f mm)%s\n",
        legs->crotch_z_mm, legs->gap_mm, legs->gap_z_mm,
        o.thigh_gap_mm > 0 ? ", brought together (--thigh-gap)" : "");
  }
  std::printf("truth   area %.6f m2  volume %.6f m3  height %.4f m\n", body.area_mm2 / kMm2PerM2,
              std::abs(body.volume_mm3) / kMm3PerM3, body.height_mm / 1000.0);
}

// The legs' figures in the truth file (simulate/pose.h), when the mesh has legs apart.
void add_legs(const SimulateOptions& o, nlohmann::json& truth, const std::optional<LegPose>& legs) {
  if (!legs) return;
  truth["legs"] = {{"crotch_z_mm", legs->crotch_z_mm},
                   {"thigh_gap_mm", legs->gap_mm},
                   {"thigh_gap_z_mm", legs->gap_z_mm},
                   {"posed", o.thigh_gap_mm > 0}};
}

int simulate_and_write(SimulateOptions& o, OutputSet& outputs);

int run(SimulateOptions o) {
  install_interrupt_cleanup("simulate");
  o.scanner.walls = !o.no_walls;
  if (Status ok = check_scanner_options(o.scanner); !ok.ok()) return report(ok.error());
  std::vector<NamedOutput> named = {{"-o", o.out}};
  if (!o.truth.empty()) named.push_back({"--truth", o.truth});
  if (Status s = check_distinct_outputs({o.mesh}, named); !s.ok()) return report(s.error());
  std::vector<std::string> paths;
  for (const NamedOutput& n : named) paths.push_back(n.path);
  auto set = OutputSet::open(paths);  // each output's temporary before any work
  if (!set.ok()) return report(set.error());
  return simulate_and_write(o, **set);
}

// The mesh read and put in mm, Z up; posed (the legs measured or brought together, the
// arms turned) and placed; its truth measured.
Result<BodyInScanner> body_in_scanner(const SimulateOptions& o, Progress& progress) {
  progress.begin("reading mesh");
  auto mesh = read_mesh(o.mesh);
  progress.end();
  BODYSKIN_TRY(mesh);
  if (mesh->triangles.empty()) return input_error(o.mesh + ": the mesh has no triangles");
  auto axes = normalize_axes(mesh->vertices, o.axes.parsed_units(), o.axes.parsed_up());
  if (!axes.ok()) return Error{axes.error().code, o.mesh + ": " + axes.error().message};
  // Posed and measured as it stands, before it is turned and moved: the legs' truth (the
  // crotch, the thigh gap) when it has legs apart, for --truth or --thigh-gap.
  stand_in_scanner(*mesh, {0, 0, 0, o.height_mm});
  std::optional<LegPose> legs;
  if (o.thigh_gap_mm > 0 || !o.truth.empty()) {
    progress.begin(o.thigh_gap_mm > 0 ? "posing" : "measuring the legs");
    auto measured = o.thigh_gap_mm > 0 ? pose_legs(*mesh, o.thigh_gap_mm) : measure_legs(*mesh);
    progress.end();
    if (measured.ok()) {
      legs = *measured;
    } else if (o.thigh_gap_mm > 0) {
      return Error{measured.error().code, o.mesh + ": " + measured.error().message};
    }
  }
  if (o.arms_in_deg != 0) swing_arms(*mesh, o.arms_in_deg);
  stand_in_scanner(*mesh, {o.rotate_deg, o.offset[0], o.offset[1], 0});

  BodyInScanner body{std::move(*mesh), *axes, legs};
  body.area_mm2 = mesh_area(body.mesh);
  body.volume_mm3 = mesh_volume(body.mesh);
  body.height_mm = bounds_of(body.mesh.vertices).extent().z();
  if (body.volume_mm3 < 0) {
    std::fprintf(stderr,
                 "warning: %s: the triangles face inwards (negative volume); using |volume|\n",
                 o.mesh.c_str());
  }
  return body;
}

// A depth camera's capture, written as such cameras write it (depth_camera.h).
int capture_depth_and_write(const SimulateOptions& o, const BodyInScanner& body, Progress& progress,
                            OutputSet& outputs) {
  DepthCameraOptions d;
  d.views = o.depth_views;
  d.noise_mm = o.scanner.noise_mm;
  d.room = !o.no_walls;
  d.pitch_deg = o.depth_pitch_deg;
  d.seed = o.scanner.seed;
  progress.begin("capturing");
  const DepthCapture cap = simulate_depth_capture(body.mesh, d);
  progress.end();
  progress.begin("writing scan");
  Status written =
      write_ply(o.out, cap.cloud, o.ascii ? PlyEncoding::kAscii : PlyEncoding::kBinaryLittleEndian);
  progress.end();
  if (!written.ok()) return report(written.error());
  nlohmann::json truth = {
      {"mesh", o.mesh},
      {"scan", o.out},
      {"area_m2", body.area_mm2 / kMm2PerM2},
      {"volume_m3", std::abs(body.volume_mm3) / kMm3PerM3},
      {"height_m", body.height_mm / 1000.0},
      {"units_in", to_string(body.axes.units)},
      {"up_in", to_string(body.axes.up)},
      {"scan_units", "m"},
      {"scan_up", "-y"},
      {"points", cap.cloud.size()},
      {"points_by_source", {{"body", cap.body_points}, {"room", cap.room_points}}},
      {"depth_camera",
       {{"views", d.views},
        {"width", d.width},
        {"height", d.height},
        {"fov_x_deg", d.fov_x_deg},
        {"distance_mm", d.distance_mm},
        {"camera_height_mm", d.camera_height_mm},
        {"pitch_deg", d.pitch_deg},
        {"noise_mm_at_1m", d.noise_mm},
        {"room", d.room},
        {"wall_behind_mm", d.wall_behind_mm},
        {"seed", d.seed}}}};
  add_legs(o, truth, body.legs);
  if (Status st = commit_with_truth(o, truth, outputs); !st.ok()) return report(st.error());
  print_mesh_and_truth(o, body);
  std::printf(
      "scan    %zu points from %d depth view%s (body %zu, room %zu) -> %s (m, x right, "
      "y down, z forward: -y up)\n",
      cap.cloud.size(), d.views, d.views == 1 ? "" : "s", cap.body_points, cap.room_points,
      o.out.c_str());
  return 0;
}

// Points of the booth's scan by source: body, secondary, outlier, wall, floor.
using SourceCounts = std::array<std::size_t, 5>;

nlohmann::json booth_truth(const SimulateOptions& o, const BodyInScanner& body,
                           const SimulatedScan& scan, const SourceCounts& count) {
  nlohmann::json truth;
  truth["mesh"] = o.mesh;
  truth["scan"] = o.out;
  truth["area_m2"] = body.area_mm2 / kMm2PerM2;
  truth["volume_m3"] = std::abs(body.volume_mm3) / kMm3PerM3;
  truth["height_m"] = body.height_mm / 1000.0;
  truth["units_in"] = to_string(body.axes.units);
  truth["up_in"] = to_string(body.axes.up);
  truth["scan_units"] = o.out_units;
  truth["scan_up"] = o.out_up;
  truth["points"] = scan.cloud.size();
  truth["points_by_source"] = {{"body", count[0]},
                               {"secondary", count[1]},
                               {"outlier", count[2]},
                               {"wall", count[3]},
                               {"floor", count[4]}};
  truth["slices"] = scan.slices;
  add_legs(o, truth, body.legs);
  truth["scanner"] = {{"step_mm", o.scanner.step_mm},
                      {"cameras", o.scanner.cameras},
                      {"leds", o.scanner.leds},
                      {"noise_mm", o.scanner.noise_mm},
                      {"secondary_fraction", o.scanner.secondary_fraction},
                      {"outlier_fraction", o.scanner.outlier_fraction},
                      {"walls", o.scanner.walls},
                      {"seed", o.scanner.seed},
                      {"rotate_deg", o.rotate_deg},
                      {"offset_mm", o.offset},
                      {"working_height_mm", scan.booth.working_height_mm},
                      {"working_radius_mm", scan.booth.working_radius_mm},
                      {"ring_radius_mm", scan.booth.ring_radius_mm},
                      {"wall_radius_mm", scan.booth.wall_radius_mm}};
  return truth;
}

// The virtual body-line scanner's scan, written in the units and up axis asked for.
int scan_booth_and_write(const SimulateOptions& o, const BodyInScanner& body, Progress& progress,
                         OutputSet& outputs) {
  progress.begin("scanning");
  SimulatedScan scan = simulate_scan(body.mesh, o.scanner);
  progress.end();
  SourceCounts count = {0, 0, 0, 0, 0};
  for (PointSource s : scan.source) ++count[static_cast<std::size_t>(s)];

  to_output_axes(scan.cloud, *parse_units(o.out_units), *parse_up_axis(o.out_up));
  progress.begin("writing scan");
  Status written = write_ply(o.out, scan.cloud,
                             o.ascii ? PlyEncoding::kAscii : PlyEncoding::kBinaryLittleEndian);
  progress.end();
  if (!written.ok()) return report(written.error());

  const nlohmann::json truth = booth_truth(o, body, scan, count);
  if (Status st = commit_with_truth(o, truth, outputs); !st.ok()) return report(st.error());
  print_mesh_and_truth(o, body);
  std::printf(
      "scan    %zu points in %d slices (body %zu, secondary %zu, outliers %zu, walls %zu, "
      "floor %zu) -> %s (%s, %s up)\n",
      scan.cloud.size(), scan.slices, count[0], count[1], count[2], count[3], count[4],
      o.out.c_str(), o.out_units.c_str(), o.out_up.c_str());
  const ScannerOptions& b = scan.booth;
  if (b.working_height_mm != o.scanner.working_height_mm ||
      b.wall_radius_mm != o.scanner.wall_radius_mm) {
    std::printf(
        "booth   grown to the body: slices up to %.0f mm, working radius %.0f mm, heads at "
        "%.0f mm, wall at %.0f mm\n",
        b.working_height_mm, b.working_radius_mm, b.ring_radius_mm, b.wall_radius_mm);
  }
  return 0;
}

// The scan and the truth, written into `outputs`' temporaries, committed together.
int simulate_and_write(SimulateOptions& o, OutputSet& outputs) {
  Progress progress(o.verbose || stderr_is_terminal());
  auto body = body_in_scanner(o, progress);
  if (!body.ok()) return report(body.error());
  if (o.depth_views > 0) return capture_depth_and_write(o, *body, progress, outputs);
  return scan_booth_and_write(o, *body, progress, outputs);
}

}  // namespace

Runner add_simulate_command(CLI::App& app) {
  auto o = std::make_shared<SimulateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "Scan a closed body mesh with the virtual body-line scanner (Hamamatsu BL model)");
  cmd->add_option("MESH", o->mesh, "Closed body mesh: OBJ or STL")->required();
  cmd->add_option("-o,--output", o->out, "Scan to write (PLY: x y z intensity, mm, Z up)")
      ->required();
  add_axes_options(*cmd, o->axes);
  ScannerOptions& s = o->scanner;
  cmd->add_option("--seed", s.seed, "Random seed")->capture_default_str();
  cmd->add_option("--noise", s.noise_mm, "Range noise, mm (1 sigma along the ray)")
      ->check(finite_number())
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  cmd->add_option("--step", s.step_mm, "Slice spacing, mm")
      ->check(finite_number())
      ->check(CLI::Range(0.1, 1000.0))
      ->capture_default_str();
  cmd->add_option("--cams", s.cameras, "Camera heads on the ring")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  cmd->add_option("--leds", s.leds, "LED rays per head and slice")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  cmd->add_option("--secondary", s.secondary_fraction,
                  "Share of low-intensity points from secondary reflection")
      ->check(finite_number())
      ->check(CLI::Range(0.0, 0.95))
      ->capture_default_str();
  cmd->add_option("--outliers", s.outlier_fraction,
                  "Share of high-intensity outliers near the body")
      ->check(finite_number())
      ->check(CLI::Range(0.0, 0.5))
      ->capture_default_str();
  cmd->add_flag("--no-walls", o->no_walls, "Leave out the points of the scanner's walls and floor");
  cmd->add_option("--rotate", o->rotate_deg, "Turn the body about the vertical, degrees")
      ->check(finite_number())
      ->capture_default_str();
  cmd->add_option("--offset", o->offset, "Move the body on the floor by X,Y mm from the axis")
      ->expected(2)
      ->delimiter(',')
      ->check(finite_number())
      ->capture_default_str();
  cmd->add_option("--height", o->height_mm, "Scale the body to this height, mm (0: as it is)")
      ->check(finite_number())
      ->check(CLI::Range(0.0, 10000.0))
      ->capture_default_str();
  cmd->add_option("--thigh-gap", o->thigh_gap_mm,
                  "Bring the legs sideways to this narrowest gap between them, mm, from the "
                  "feet to 40 mm below the crotch (the bundled bodies stand 30-35 mm apart; "
                  "real subjects 10-20 mm); the truth gets the crotch height")
      ->check(finite_number())
      ->check(CLI::Range(0.5, 500.0));
  cmd->add_option("--arms-in", o->arms_in_deg,
                  "Turn the arms this many degrees toward the torso about the shoulders (the "
                  "neutral body's arms hang 14 mm from it at 28, 9 mm at 30; negative raises "
                  "them: -50 is about a T-pose); after --thigh-gap, before --rotate")
      ->check(finite_number())
      ->check(CLI::Range(-90.0, 60.0))
      ->capture_default_str();
  cmd->add_option("--out-units", o->out_units, "Units of the written scan: mm, cm or m")
      ->check(CLI::IsMember({"mm", "cm", "m"}))
      ->capture_default_str();
  cmd->add_option("--out-up", o->out_up, "Up axis of the written scan: z, y, -y or -z")
      ->check(CLI::IsMember({"z", "y", "-y", "-z"}))
      ->capture_default_str();
  cmd->add_option("--depth-camera", o->depth_views,
                  "Capture with a depth camera from this many views about the body (1: the "
                  "front only) in a room (a wall behind, the floor; --no-walls: none), written "
                  "as such cameras write it: metres, x right, y down, z forward; the booth's "
                  "options, --out-units and --out-up do not apply")
      ->check(CLI::Range(1, 64));
  cmd->add_option("--depth-pitch", o->depth_pitch_deg,
                  "--depth-camera: tilt the camera down by this many degrees")
      ->check(finite_number())
      ->check(CLI::Range(-45.0, 45.0))
      ->capture_default_str();
  cmd->add_flag("--ascii", o->ascii, "Write ascii PLY instead of binary little-endian");
  cmd->add_option("--truth", o->truth,
                  "Also write the ground truth (area, volume, height) as JSON");
  cmd->add_flag("-v,--verbose", o->verbose,
                "Progress per stage even when stderr is not a terminal");
  return [o] { return run(*o); };
}

}  // namespace bodyskin::cli
