// End-to-end tests of the bodyskin command: exit codes, error lines, outputs.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/axes.h"
#include "core/tri_mesh.h"
#include "io/mesh_reader.h"
#include "io/scan_reader.h"
#include "test_files.h"

namespace bodyskin {
namespace {

namespace fs = std::filesystem;

struct CliRun {
  int code = -1;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("bodyskin_cli_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  CliRun run(const std::string& args) {
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    const std::string cmd = std::string(BODYSKIN_CLI) + " " + args + " >" + out.string() + " 2>" +
                            err.string() + " </dev/null";
    const int status = std::system(cmd.c_str());
    CliRun r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.out = slurp(out);
    r.err = slurp(err);
    fs::remove(out);
    fs::remove(err);
    return r;
  }

  std::size_t files_in_dir() const {
    return static_cast<std::size_t>(
        std::distance(fs::directory_iterator(dir_), fs::directory_iterator()));
  }

  fs::path dir_;
  const std::string sample_mesh_ = std::string(BODYSKIN_SAMPLES_DIR) + "/mh_body_neutral.obj";
};

// An error is exactly one line on stderr, starting "error: ".
void expect_one_error_line(const CliRun& r, const std::string& needle) {
  EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
}

TEST_F(Cli, HelpListsExitCodesAndSubcommands) {
  CliRun r = run("--help");
  EXPECT_EQ(r.code, 0);
  for (const char* s : {"info", "simulate", "Exit codes", "input error", "output error"}) {
    EXPECT_NE(r.out.find(s), std::string::npos) << s;
  }
}

TEST_F(Cli, UnknownOptionIsAUsageError) {
  CliRun r = run("info --frobnicate x.ply");
  EXPECT_EQ(r.code, 2);
  expect_one_error_line(r, "frobnicate");
}

TEST_F(Cli, NoSubcommandIsAUsageError) {
  CliRun r = run("");
  EXPECT_EQ(r.code, 2);
  expect_one_error_line(r, "subcommand");
}

TEST_F(Cli, BadOptionValueIsAUsageError) {
  CliRun r = run("simulate " + sample_mesh_ + " -o " + (dir_ / "s.ply").string() + " --noise -1");
  EXPECT_EQ(r.code, 2);
  expect_one_error_line(r, "--noise");
  EXPECT_EQ(files_in_dir(), 0u);
}

TEST_F(Cli, MissingScanIsAnInputError) {
  const std::string missing = (dir_ / "nowhere.ply").string();
  CliRun r = run("info " + missing);
  EXPECT_EQ(r.code, 3);
  expect_one_error_line(r, missing);
}

TEST_F(Cli, MalformedMeshIsAnInputErrorAndWritesNothing) {
  const fs::path bad = dir_ / "bad.obj";
  std::ofstream(bad) << "v 0 0 0\nv 1 0 zero\n";
  CliRun r = run("simulate " + bad.string() + " -o " + (dir_ / "s.ply").string());
  EXPECT_EQ(r.code, 3);
  expect_one_error_line(r, "bad.obj");
  EXPECT_NE(r.err.find("line 2"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "s.ply"));
}

TEST_F(Cli, OutputInMissingDirectoryIsAnOutputErrorAndLeavesNothing) {
  CliRun r = run("simulate " + sample_mesh_ + " --step 40 -o " + (dir_ / "no/such/s.ply").string());
  EXPECT_EQ(r.code, 4);
  expect_one_error_line(r, "s.ply");
  EXPECT_FALSE(fs::exists(dir_ / "no"));
}

TEST_F(Cli, SimulatePrintsAndWritesTheMeshTruth) {
  const fs::path scan = dir_ / "scan.ply", truth = dir_ / "truth.json";
  CliRun r = run("simulate " + sample_mesh_ + " --step 20 --seed 3 -o " + scan.string() +
                 " --truth " + truth.string());
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(fs::exists(scan));
  const auto j = nlohmann::json::parse(slurp(truth));

  // Independent figures: the mesh read here, in metres as stored.
  auto mesh = read_mesh(sample_mesh_);
  ASSERT_TRUE(mesh.ok());
  const double area = mesh_area(*mesh), volume = mesh_volume(*mesh);
  constexpr double kRel = 1e-9;  // same triangles, different summation order only
  EXPECT_NEAR(j["area_m2"].get<double>(), area, kRel * area);
  EXPECT_NEAR(j["volume_m3"].get<double>(), volume, kRel * volume);
  EXPECT_EQ(j["units_in"], "m");
  EXPECT_EQ(j["up_in"], "y");
  EXPECT_NEAR(j["height_m"].get<double>(), bounds_of(mesh->vertices).extent().y(), 1e-9);
  EXPECT_NE(r.out.find("area"), std::string::npos);
  EXPECT_GT(j["points_by_source"]["body"].get<int>(), 1000);
}

TEST_F(Cli, InfoDetectsTheUnitsAndAxesTheScanWasWrittenIn) {
  const std::pair<const char*, const char*> cases[] = {{"mm", "z"}, {"m", "y"}, {"cm", "z"}};
  for (const auto& [units, up] : cases) {
    const fs::path scan = dir_ / (std::string("scan_") + units + up + ".ply");
    CliRun s = run("simulate " + sample_mesh_ + " --step 25 --no-walls --out-units " + units +
                   " --out-up " + up + " -o " + scan.string());
    ASSERT_EQ(s.code, 0) << s.err;
    CliRun r = run("info --json " + scan.string());
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["units_in"], units);
    EXPECT_EQ(j["up_in"], up);
    // Body height 1.659 m (data/bodies/README.md). Without the walls (which reach the
    // scanner's full working height) the scan spans from the first slice, half a step
    // (12.5 mm) above the floor, to the last slice below the crown, up to one step
    // (25 mm) below it: within two steps of the height.
    EXPECT_NEAR(j["height_mm"].get<double>(), 1659.0, 2 * 25.0) << units << up;
    EXPECT_GT(j["points"].get<int>(), 1000);
    EXPECT_TRUE(j["intensity"].is_object());
  }
}

TEST_F(Cli, InfoOnTheBundledSample) {
  CliRun r = run(std::string("info ") + BODYSKIN_SAMPLES_DIR + "/neutral_scan.ply");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("units mm (auto"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("up z (auto"), std::string::npos) << r.out;
}

TEST_F(Cli, ReconstructTheBundledSampleWritesTheReport) {
  const fs::path rep = dir_ / "report.json", dbg = dir_ / "debug";
  CliRun r = run(std::string("reconstruct ") + BODYSKIN_SAMPLES_DIR +
                 "/neutral_scan.ply --report " + rep.string() + " --debug-dir " + dbg.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(rep));
  // The keys DESIGN.md promises other tools.
  for (const char* k :
       {"area_m2", "volume_m3", "patch_count", "watertight", "g1_max_deg", "segments", "units_in",
        "up_in", "input_points", "body_points", "timings_ms"}) {
    EXPECT_TRUE(j.contains(k)) << k;
  }
  for (const char* s : {"head", "torso", "left_arm", "right_arm", "left_leg", "right_leg"}) {
    EXPECT_GT(j["segments"][s]["area_m2"].get<double>(), 0.0) << s;
  }
  EXPECT_TRUE(j["watertight"].get<bool>());
  EXPECT_LE(j["g1_max_deg"].get<double>(), 1.0);
  EXPECT_EQ(j["units_in"], "mm");
  EXPECT_EQ(j["up_in"], "z");
  // Against the sample's own truth, within the coarse bounds of the robustness tests
  // (tests/reconstruct); the accuracy targets are measured by tools/evaluate_bodies.
  const auto truth =
      nlohmann::json::parse(slurp(fs::path(BODYSKIN_SAMPLES_DIR) / "neutral_truth.json"));
  EXPECT_NEAR(j["volume_m3"].get<double>() / truth["volume_m3"].get<double>(), 1.0, 0.03);
  EXPECT_NEAR(j["area_m2"].get<double>() / truth["area_m2"].get<double>(), 1.0, 0.05);
  EXPECT_EQ(j["input_points"].get<int>(), truth["points"].get<int>());
  for (const char* f :
       {"clean.ply", "segment_torso.ply", "quadmesh.obj", "control_nets.obj", "surface.obj"}) {
    EXPECT_TRUE(fs::exists(dbg / f)) << f;
  }
}

TEST_F(Cli, ReconstructOfANonBodyIsAReconstructionErrorAndWritesNoReport) {
  // A tall box: units and axes are found, segmentation says it is no body.
  const fs::path box = dir_ / "box.stl", scan = dir_ / "box.ply", rep = dir_ / "r.json";
  {
    std::ofstream o(box);
    o << "solid box\n";
    const double lo[3] = {-200, -150, 0}, hi[3] = {200, 150, 1700};
    auto v = [&](int i) {
      return std::to_string(i & 1 ? hi[0] : lo[0]) + " " + std::to_string(i & 2 ? hi[1] : lo[1]) +
             " " + std::to_string(i & 4 ? hi[2] : lo[2]);
    };
    const int tris[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                             {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
    for (const auto& t : tris) {
      o << "facet normal 0 0 0\nouter loop\n";
      for (int k = 0; k < 3; ++k) o << "vertex " << v(t[k]) << "\n";
      o << "endloop\nendfacet\n";
    }
    o << "endsolid box\n";
  }
  ASSERT_EQ(run("simulate " + box.string() + " --units mm --up z -o " + scan.string()).code, 0);
  CliRun r = run("reconstruct " + scan.string() + " --report " + rep.string());
  EXPECT_EQ(r.code, 5);
  expect_one_error_line(r, "segment: ");
  EXPECT_FALSE(fs::exists(rep));
}

TEST_F(Cli, ReconstructWarnsWhenTheScanHasNoIntensity) {
  // The bundled scan without its secondary reflections and without intensity, as XYZ.
  auto cloud = read_scan(std::string(BODYSKIN_SAMPLES_DIR) + "/neutral_scan.ply");
  ASSERT_TRUE(cloud.ok());
  const fs::path xyz = dir_ / "plain.xyz";
  {
    std::ofstream o(xyz);
    o.precision(17);
    for (std::size_t i = 0; i < cloud->size(); ++i) {
      if (cloud->intensity[i] < 0.25f) continue;  // the simulator's secondaries are below 0.2
      const auto& p = cloud->positions[i];
      o << p.x() << " " << p.y() << " " << p.z() << "\n";
    }
  }
  CliRun r = run("reconstruct " + xyz.string());
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: " + xyz.string() + ": no intensity threshold"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("has no intensity"), std::string::npos) << r.err;
}

TEST_F(Cli, ReconstructOfAMissingScanIsAnInputError) {
  CliRun r = run("reconstruct " + (dir_ / "none.ply").string());
  EXPECT_EQ(r.code, 3);
  expect_one_error_line(r, "none.ply");
}

// ---------------------------------------------------------------- exports (-o)

TEST_F(Cli, ReconstructWritesEveryOutputInOneRun) {
  const fs::path rep = dir_ / "report.json";
  std::string args = std::string("reconstruct ") + BODYSKIN_SAMPLES_DIR + "/neutral_scan.ply";
  const std::vector<std::string> names = {"body.step", "body.igs", "body.glb",
                                          "body.gltf", "body.stl", "body.obj"};
  for (const auto& n : names) args += " -o " + (dir_ / n).string();
  CliRun r = run(args + " --report " + rep.string());
  ASSERT_EQ(r.code, 0) << r.err;
  for (const auto& n : names) {
    ASSERT_TRUE(fs::exists(dir_ / n)) << n;
    EXPECT_GT(fs::file_size(dir_ / n), 1000u) << n;
  }
  EXPECT_TRUE(fs::exists(dir_ / "body.bin"));  // the .gltf's buffer
  // Only the outputs, the .gltf's buffer and the report: no temporary file is left.
  EXPECT_EQ(files_in_dir(), names.size() + 2);
  const auto j = nlohmann::json::parse(slurp(rep));
  EXPECT_EQ(j["outputs"].size(), names.size());
  EXPECT_EQ(j["patch_segments"].size(), j["patch_count"].get<std::size_t>());
  double volume = 0;
  for (const char* s : {"head", "torso", "left_arm", "right_arm", "left_leg", "right_leg"}) {
    EXPECT_GT(j["segments"][s]["volume_m3"].get<double>(), 0.0) << s;
    volume += j["segments"][s]["volume_m3"].get<double>();
  }
  EXPECT_NEAR(volume / j["volume_m3"].get<double>(), 1.0, 1e-9);  // closed at the joins
  // The STL read back by the project's own mesh reader: closed and the report's volume to
  // within the tessellation's chordal tolerance (0.1 mm over ~1.6 m2: < 0.3 %).
  auto stl = read_mesh((dir_ / "body.stl").string());
  ASSERT_TRUE(stl.ok()) << stl.error().message;
  EXPECT_NEAR(mesh_volume(*stl) / 1e9 / j["volume_m3"].get<double>(), 1.0, 3e-3);
}

// --patches writes a part (the workbench's export of selected faces), --transform moves
// what is written (a body's FreeCAD Placement); neither changes the body's figures.
TEST_F(Cli, ReconstructWritesAPartOfTheBodyMovedByATransform) {
  const std::string scan = std::string("reconstruct ") + BODYSKIN_SAMPLES_DIR + "/neutral_scan.ply";
  const std::string part = " --patches 0-49,300,300";
  CliRun r = run(scan + part + " -o " + (dir_ / "part.stl").string() + " --report " +
                 (dir_ / "p0.json").string());
  ASSERT_EQ(r.code, 0) << r.err;
  // A quarter turn about z and a move by (100, 200, 300) mm.
  r = run(scan + part + " --transform 0,-1,0,100,1,0,0,200,0,0,1,300 -o " +
          (dir_ / "moved.stl").string() + " -o " + (dir_ / "moved.glb").string() + " --report " +
          (dir_ / "p1.json").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j0 = nlohmann::json::parse(slurp(dir_ / "p0.json"));
  const auto j1 = nlohmann::json::parse(slurp(dir_ / "p1.json"));
  EXPECT_EQ(j1["selection"]["patch_count"], 51);
  EXPECT_EQ(j1["selection"]["patches"].back(), 300);
  EXPECT_EQ(j1["area_m2"], j0["area_m2"]);  // the whole body's figures, unchanged
  EXPECT_EQ(j1["volume_m3"], j0["volume_m3"]);
  const double area = j1["selection"]["area_m2"].get<double>();
  EXPECT_GT(area, 0.0);
  EXPECT_LT(area, 0.05 * j1["area_m2"].get<double>());
  double by_segment = 0;
  for (const auto& [name, a] : j1["selection"]["segment_area_m2"].items())
    by_segment += a.get<double>();
  EXPECT_NEAR(by_segment / area, 1.0, 1e-12);

  auto a = read_mesh((dir_ / "part.stl").string());
  auto b = read_mesh((dir_ / "moved.stl").string());
  ASSERT_TRUE(a.ok() && b.ok());
  // The part's triangles: its area to within the tessellation's chordal tolerance.
  EXPECT_NEAR(mesh_area(*a) / 1e6 / area, 1.0, 3e-3);
  ASSERT_EQ(a->triangles.size(), b->triangles.size());
  ASSERT_EQ(a->vertices.size(), b->vertices.size());
  double worst = 0;
  for (std::size_t v = 0; v < a->vertices.size(); ++v) {
    const Eigen::Vector3d& p = a->vertices[v];
    const Eigen::Vector3d q(100 - p.y(), 200 + p.x(), 300 + p.z());
    worst = std::max(worst, (b->vertices[v] - q).norm());
  }
  EXPECT_LT(worst, 1e-3);  // STL's float coordinates at ~2 m
  EXPECT_GT(fs::file_size(dir_ / "moved.glb"), 1000u);
}

TEST_F(Cli, BadPatchListsAndTransformsAreUsageErrorsAndWriteNothing) {
  const std::string scan = std::string("reconstruct ") + BODYSKIN_SAMPLES_DIR + "/neutral_scan.ply";
  const std::string out = " -o " + (dir_ / "x.stl").string();
  struct Case {
    const char* args;
    const char* says;
  };
  for (const Case& c : {Case{" --patches 5-2", "the range '5-2' runs backwards"},
                        Case{" --patches 1,,2", "'' is not an index or a range"},
                        Case{" --patches a", "'a' is not an index or a range"},
                        Case{" --patches 0,999999", "patch 999999 is not in the surface"},
                        Case{" --patches 0 --faces segment", "cannot be combined with --faces"},
                        Case{" --transform 2,0,0,0,0,1,0,0,0,0,1,0", "not a rigid motion"},
                        Case{" --transform -1,0,0,0,0,1,0,0,0,0,1,0", "not a rigid motion"},
                        Case{" --transform 1,0,0", "--transform"}}) {
    CliRun r = run(scan + c.args + out);
    EXPECT_EQ(r.code, 2) << c.args << ": " << r.err;
    expect_one_error_line(r, c.says);
    EXPECT_EQ(files_in_dir(), 0u) << c.args;
  }
  // A malformed SOURCE_DATE_EPOCH fails the command before any work (the specification
  // asks for it), rather than quietly dating the files by the clock.
  for (const char* value : {"1e9", "-5", " 100", "99999999999999"}) {
    const test::ScopedEnv epoch("SOURCE_DATE_EPOCH", value);
    CliRun r = run(scan + out);
    EXPECT_EQ(r.code, 2) << value << ": " << r.err;
    expect_one_error_line(r, "SOURCE_DATE_EPOCH '");
    EXPECT_EQ(files_in_dir(), 0u) << value;
  }
}

TEST_F(Cli, UnknownOutputExtensionIsAUsageErrorBeforeAnyWork) {
  CliRun r = run(std::string("reconstruct ") + BODYSKIN_SAMPLES_DIR + "/neutral_scan.ply -o " +
                 (dir_ / "body.dwg").string() + " -v");
  EXPECT_EQ(r.code, 2);
  expect_one_error_line(r, "body.dwg: unknown output format '.dwg'");
  EXPECT_EQ(files_in_dir(), 0u);
}

TEST_F(Cli, OutputInAMissingDirectoryFailsBeforeAnyWork) {
  CliRun r = run(std::string("reconstruct ") + BODYSKIN_SAMPLES_DIR + "/neutral_scan.ply -o " +
                 (dir_ / "no" / "body.step").string() + " -v");
  EXPECT_EQ(r.code, 4);
  expect_one_error_line(r, "no such directory");
  EXPECT_EQ(files_in_dir(), 0u);
}

// Root writes through permission bits, so the unwritable directory is sysfs (as in
// tests/core): the check before the work passes, the write itself fails.
TEST_F(Cli, OutputInAnUnwritableDirectoryIsAnOutputErrorAndLeavesNothing) {
  const std::string out = ::geteuid() == 0 ? "/sys/bodyskin_body.glb" : "/proc/bodyskin_body.glb";
  CliRun r = run(std::string("reconstruct ") + BODYSKIN_SAMPLES_DIR + "/neutral_scan.ply -o " +
                 out + " -o " + (dir_ / "body.stl").string());
  EXPECT_EQ(r.code, 4);
  // After the work: the axes line went before it; the error is the one last line.
  const std::size_t at = r.err.find("error: ");
  ASSERT_NE(at, std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\n', at), r.err.size() - 1) << r.err;
  EXPECT_NE(r.err.find(out, at), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(files_in_dir(), 0u);  // the outputs are written in order: the STL never started
}

// IGES is written in a child process while STEP is written here (exporters/export.h):
// the child's failure comes back as the command's one error, with its exit code, and
// the outputs of the other lanes are complete.
TEST_F(Cli, IgesFailingInItsWriterProcessIsTheCommandsErrorAndLeavesNothing) {
  const std::string igs = ::geteuid() == 0 ? "/sys/bodyskin_body.igs" : "/proc/bodyskin_body.igs";
  CliRun r =
      run(std::string("reconstruct ") + BODYSKIN_SAMPLES_DIR + "/neutral_scan.ply -o " +
          (dir_ / "body.step").string() + " -o " + igs + " -o " + (dir_ / "body.stl").string());
  EXPECT_EQ(r.code, 4);
  const std::size_t at = r.err.find("error: ");
  ASSERT_NE(at, std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\n', at), r.err.size() - 1) << r.err;
  EXPECT_NE(r.err.find(igs, at), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(igs));
  EXPECT_EQ(files_in_dir(), 2u);  // body.step and body.stl, complete; no temporary file
  EXPECT_NE(slurp(dir_ / "body.step").find("END-ISO-10303-21;"), std::string::npos);
}

}  // namespace
}  // namespace bodyskin
