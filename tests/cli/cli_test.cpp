// End-to-end tests of the bodyskin command: exit codes, error lines, outputs.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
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

  // `program` (the bodyskin command by default) with `args`, through the shell.
  CliRun run(const std::string& args, const std::string& program = BODYSKIN_CLI) {
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    const std::string cmd =
        program + " " + args + " >" + out.string() + " 2>" + err.string() + " </dev/null";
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

// The first line of `text`.
std::string line_of(const std::string& text) { return text.substr(0, text.find('\n')); }

// The report is valid against src/report/report.schema.json, the schema the workbench's
// tests check their reports against too: tools/validate_report.py, Debian's python3 with
// python3-jsonschema (tools/install-deps.sh).
void expect_valid_report(const fs::path& report) {
  const std::string cmd = std::string("/usr/bin/python3 ") + BODYSKIN_SAMPLES_DIR +
                          "/../tools/validate_report.py " + report.string() + " 2>&1";
  std::string out;
  if (FILE* p = ::popen(cmd.c_str(), "r")) {
    char buf[4096];
    while (std::fgets(buf, sizeof buf, p)) out += buf;
    const int status = ::pclose(p);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << out;
  } else {
    ADD_FAILURE() << "cannot run " << cmd;
  }
}

// An error is exactly one line on stderr, starting "error: ".
void expect_one_error_line(const CliRun& r, const std::string& needle) {
  EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
}

TEST_F(Cli, HelpListsExitCodesAndSubcommands) {
  CliRun r = run("--help");
  EXPECT_EQ(r.code, 0);
  for (const char* s :
       {"info", "simulate", "Exit codes", "input error", "output error", "128+N", "\\xHH"}) {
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

// --views: the eleven pictures of exporters/render (the whole body, the joins), listed in
// the report; with the viewer unable to start (no DISPLAY, no Xvfb on PATH) the run fails
// as an output error and writes none of its files.
TEST_F(Cli, ReconstructWithViewsWritesThePicturesAndListsThem) {
  const fs::path rep = dir_ / "report.json", views = dir_ / "views", stl = dir_ / "body.stl";
  const std::string args = std::string("reconstruct ") + BODYSKIN_SAMPLES_DIR +
                           "/neutral_scan.ply -o " + stl.string() + " --report " + rep.string() +
                           " --views " + views.string();
  {
    test::ScopedEnv no_display("DISPLAY", "");
    test::ScopedEnv no_xvfb("PATH", (dir_ / "nothing").c_str());
    CliRun r = run(args);
    EXPECT_EQ(r.code, 4) << r.err;
    EXPECT_NE(r.err.find("error: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("Xvfb"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(stl));
    EXPECT_FALSE(fs::exists(views)) << "a new views folder left behind";
  }
  CliRun r = run(args);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(rep));
  ASSERT_EQ(j["views"].size(), 11u);
  for (const auto& v : j["views"]) {
    const std::string png = slurp(v.get<std::string>());
    EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << v;
  }
  EXPECT_EQ(test::files_in(views), 11u);
}

// A residual limb alone (tests/data/limbs: a real transtibial limb surface, open at its cut)
// is not a standing body: one error line that says so, exit 5, nothing written, and a report
// the schema takes. Issue 16's limb mode is to model it. The limb is 256 mm long, so
// `--units auto` would take it for centimetres (a body 2.56 m tall): hence --units mm.
TEST_F(Cli, AResidualLimbAloneIsNoStandingBodyAndNothingIsWritten) {
  const fs::path rep = dir_ / "limb.json", step = dir_ / "limb.step";
  CliRun r =
      run(std::string("reconstruct ") + BODYSKIN_LIMBS_DIR +
          "/openlimbtt_mean_skin.stl --units mm -o " + step.string() + " --report " + rep.string());
  EXPECT_EQ(r.code, 5) << r.err;
  expect_one_error_line(r, "segment: not a standing human: the cloud is only 256 mm tall");
  EXPECT_FALSE(fs::exists(step));
  expect_valid_report(rep);
  const auto j = nlohmann::json::parse(slurp(rep));
  EXPECT_EQ(j["error"]["stage"], "segment");
  EXPECT_EQ(j["input"]["kind"], "mesh");
  EXPECT_FALSE(j["input"]["closed"].get<bool>());  // open at the proximal cut
}

TEST_F(Cli, ReconstructTheBundledSampleWritesTheReport) {
  const fs::path rep = dir_ / "report.json", dbg = dir_ / "debug";
  CliRun r = run(std::string("reconstruct ") + BODYSKIN_SAMPLES_DIR +
                 "/neutral_scan.ply --report " + rep.string() + " --debug-dir " + dbg.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(rep));
  expect_valid_report(rep);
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
  // Where the surface crosses itself (measure/crossings.h): counted, placed, and warned of.
  const auto& x = j["self_intersections"];
  ASSERT_TRUE(x.is_object());
  EXPECT_EQ(x["segments_per_side"], 4);
  EXPECT_EQ(x["where"].size(), std::min<std::size_t>(x["patches"].get<std::size_t>(), 200));
  for (const auto& w : x["where"]) {
    EXPECT_TRUE(j["segments"].contains(w["segment"].get<std::string>())) << w;
    EXPECT_EQ(w["at_mm"].size(), 3u);
  }
  const bool warned = r.err.find("crosses itself") != std::string::npos;
  EXPECT_EQ(warned, x["patches"].get<int>() > 0) << r.err;
  // The untangle stage (untangle/untangle.h) smoothed the folds it found: no more crossing
  // patches after it than before, and vertices moved when there were some.
  const auto& u = j["untangle"];
  ASSERT_TRUE(u.is_object());
  EXPECT_TRUE(u["enabled"].get<bool>());
  EXPECT_LE(x["patches"].get<int>(), u["patches_before"].get<int>());
  EXPECT_EQ(u["rounds"].get<int>() > 0, u["patches_before"].get<int>() > 0);
  EXPECT_EQ(u["moved_vertices"].get<int>() > 0, u["rounds"].get<int>() > 0);
}

// ---------------------------------------------------------------- failed runs

// Issue 13, 7: a failed run wrote nothing, so nobody could see what was removed or why. Its
// report now has `error` and every figure known up to the stage that failed, and
// --debug-dir the files of the stages that ran; still no surface file.
class FailedRun : public Cli {
 protected:
  // A 0.4 x 0.3 x 1.7 m box, scanned by the simulator: units and axes are found, clean
  // keeps its faces, segmentation says it is no body.
  fs::path box_scan() {
    const fs::path box = dir_ / "box.stl", scan = dir_ / "box.ply";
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
    EXPECT_EQ(run("simulate " + box.string() + " --units mm --up z -o " + scan.string()).code, 0);
    fs::remove(box);
    return scan;
  }

  // The report's error says what the error line says, with the stage and the exit code.
  static nlohmann::json expect_error(const fs::path& report, const CliRun& r,
                                     const std::string& stage) {
    auto j = nlohmann::json::parse(slurp(report));  // not const: a missing key reads as null
    expect_valid_report(report);
    EXPECT_EQ("error: " + j["error"]["message"].get<std::string>(), line_of(r.err));
    EXPECT_EQ(j["error"]["stage"], stage);
    EXPECT_EQ(j["error"]["exit_code"].get<int>(), r.code);
    EXPECT_EQ(j["outputs"], nlohmann::json::array());  // none written
    return j;
  }

  // The names in `d` (no temporaries among them).
  static std::set<std::string> names_in(const fs::path& d) {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(d)) names.insert(e.path().filename().string());
    return names;
  }

  // The stages of the report's timings.
  static std::set<std::string> timed_stages(const nlohmann::json& report) {
    std::set<std::string> stages;
    for (const auto& [stage, ms] : report.at("timings_ms").items()) stages.insert(stage);
    return stages;
  }
};

// Clean fails: every point of the bundled scan is below --min-intensity 0.975 but a few. The
// report has the input, the axes and what each cleaning step removed; the debug folder the
// points clean kept; a report of an earlier run is replaced, an earlier surface is not.
TEST_F(FailedRun, InCleanTheReportHasTheCountsOfEveryStepAndTheSurfaceStays) {
  const fs::path rep = dir_ / "r.json", stl = dir_ / "body.stl", dbg = dir_ / "debug";
  std::ofstream(rep) << "the previous run's report";
  std::ofstream(stl) << "the previous run's surface";
  CliRun r = run(std::string("reconstruct ") + BODYSKIN_SAMPLES_DIR +
                 "/neutral_scan.ply --min-intensity 0.975 -o " + stl.string() + " --report " +
                 rep.string() + " --debug-dir " + dbg.string());
  EXPECT_EQ(r.code, 5);
  expect_one_error_line(r, "neutral_scan.ply: clean: only ");
  auto j = expect_error(rep, r, "clean");
  EXPECT_EQ(slurp(stl), "the previous run's surface");
  EXPECT_EQ(names_in(dir_), (std::set<std::string>{"r.json", "body.stl", "debug"}));
  EXPECT_EQ(names_in(dbg), std::set<std::string>{"clean.ply"});

  const auto truth =
      nlohmann::json::parse(slurp(fs::path(BODYSKIN_SAMPLES_DIR) / "neutral_truth.json"));
  const std::size_t input = j["input_points"].get<std::size_t>();
  EXPECT_EQ(input, truth["points"].get<std::size_t>());
  EXPECT_EQ(j["units_in"], "mm");
  EXPECT_EQ(j["up_in"], "z");
  const auto& c = j["clean"];
  EXPECT_TRUE(c["intensity_used"].get<bool>());
  EXPECT_FLOAT_EQ(c["intensity_threshold"].get<float>(), 0.975f);
  const std::size_t kept = c["kept"].get<std::size_t>();
  EXPECT_EQ(c["low_intensity"].get<std::size_t>() + c["walls"].get<std::size_t>() +
                c["floor"].get<std::size_t>() + c["outliers"].get<std::size_t>() + kept,
            input);
  EXPECT_GT(c["low_intensity"].get<std::size_t>(), input / 2);
  EXPECT_LT(kept, 500u);                         // kMinBodyPoints
  EXPECT_GT(kept, 0u);                           // 56 of this scan
  EXPECT_GT(c["walls"].get<std::size_t>(), 0u);  // the walls step too had points to take
  EXPECT_EQ(j["body_points"].get<std::size_t>(), kept);
  EXPECT_NE(line_of(r.err).find("only " + std::to_string(kept) + " of " + std::to_string(input)),
            std::string::npos);
  EXPECT_EQ(timed_stages(j), (std::set<std::string>{"axes", "clean"}));
  for (const char* k : {"segmentation", "landmarks_mm", "segments", "area_m2", "patch_count"}) {
    EXPECT_FALSE(j.contains(k)) << k;  // no stage got that far
  }
  // The points clean kept, as the report counts them.
  auto points = read_scan((dbg / "clean.ply").string());
  ASSERT_TRUE(points.ok()) << points.error().message;
  EXPECT_EQ(points->size(), kept);
}

// Segment fails: a box is no body. The report has clean's counts and the slices and
// clusters segmentation went through; the debug folder the cleaned points, no segment.
TEST_F(FailedRun, InSegmentTheReportHasTheSlicesAndClustersAndNoSurfaceIsWritten) {
  const fs::path scan = box_scan(), rep = dir_ / "r.json", dbg = dir_ / "debug";
  CliRun r = run("reconstruct " + scan.string() + " -o " + (dir_ / "box.step").string() + " -o " +
                 (dir_ / "box.stl").string() + " --report " + rep.string() + " --debug-dir " +
                 dbg.string());
  EXPECT_EQ(r.code, 5);
  expect_one_error_line(r, "box.ply: segment: not a standing human: the scan never branches");
  auto j = expect_error(rep, r, "segment");
  EXPECT_EQ(names_in(dir_), (std::set<std::string>{"box.ply", "r.json", "debug"}));
  EXPECT_EQ(names_in(dbg), std::set<std::string>{"clean.ply"});

  const std::size_t body = j["body_points"].get<std::size_t>();
  EXPECT_GT(body, 500u);
  EXPECT_EQ(j["clean"]["kept"].get<std::size_t>(), body);
  auto points = read_scan((dbg / "clean.ply").string());
  ASSERT_TRUE(points.ok()) << points.error().message;
  EXPECT_EQ(points->size(), body);
  const auto& s = j["segmentation"];
  EXPECT_NEAR(s["height_mm"].get<double>(), 1700, 50);
  EXPECT_NEAR(s["slice_mm"].get<double>(), 5, 1e-6);  // the simulator's step
  EXPECT_NEAR(s["slices"].get<double>() * s["slice_mm"].get<double>(), 1700, 50);
  EXPECT_GT(s["gap_mm"].get<double>(), 0);
  EXPECT_GE(s["clusterings"].get<int>(), 1);
  EXPECT_GE(s["clusters"].get<int>(), s["slices"].get<int>() / 2);
  EXPECT_EQ(s["long_branches"].get<int>(), 1);  // one solid: it never branches
  EXPECT_EQ(timed_stages(j), (std::set<std::string>{"axes", "clean", "segment"}));
  for (const char* k : {"landmarks_mm", "segments", "area_m2", "patch_count"}) {
    EXPECT_FALSE(j.contains(k)) << k;
  }
}

// An input error before any stage: the report has the error and the scan's path, nothing
// else is known; a debug folder the run made goes again, empty.
TEST_F(FailedRun, AnUnreadableScanWritesAReportWithTheInputError) {
  const fs::path scan = dir_ / "bad.xyz", rep = dir_ / "r.json";
  std::ofstream(scan) << "1 2 3\n4 5 abc\n";
  CliRun r = run("reconstruct " + scan.string() + " -o " + (dir_ / "a.stl").string() +
                 " --report " + rep.string() + " --debug-dir " + (dir_ / "debug").string());
  EXPECT_EQ(r.code, 3);
  expect_one_error_line(r, "bad.xyz: line 2: column 3 (z): 'abc' is not a number");
  auto j = expect_error(rep, r, "read");
  EXPECT_EQ(j["scan"], scan.string());
  EXPECT_FALSE(j.contains("input_points"));
  EXPECT_EQ(names_in(dir_), (std::set<std::string>{"bad.xyz", "r.json"}));
}

// An export that fails after the work (a file-size limit the STL outgrows, the report fits):
// the report is the whole of the run's, with the error; the STL is not written.
TEST_F(FailedRun, AFailedExportWritesTheWholeReportWithTheError) {
  const fs::path rep = dir_ / "r.json", stl = dir_ / "body.stl";
  CliRun r = run("-c 'ulimit -f 2000; exec " + std::string(BODYSKIN_CLI) + " reconstruct " +
                     BODYSKIN_SAMPLES_DIR + "/neutral_scan.ply -o " + stl.string() + " --report " +
                     rep.string() + "'",
                 "/bin/sh");
  EXPECT_EQ(r.code, 4) << r.err;
  const std::size_t at = r.err.find("error: ");  // after the "axes:" line
  ASSERT_NE(at, std::string::npos) << r.err;
  EXPECT_NE(r.err.find("body.stl", at), std::string::npos) << r.err;
  EXPECT_EQ(names_in(dir_), std::set<std::string>{"r.json"});
  auto j = nlohmann::json::parse(slurp(rep));
  EXPECT_EQ("error: " + j["error"]["message"].get<std::string>() + "\n", r.err.substr(at));
  EXPECT_EQ(j["error"]["stage"], "write");
  EXPECT_EQ(j["error"]["exit_code"], 4);
  EXPECT_EQ(j["outputs"], nlohmann::json::array());
  EXPECT_TRUE(j["watertight"].get<bool>());
  EXPECT_GT(j["area_m2"].get<double>(), 1.5);
  EXPECT_EQ(timed_stages(j), (std::set<std::string>{"axes", "clean", "segment", "grid", "join",
                                                    "fit", "patch", "untangle", "measure"}));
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

// Issue 13: a mesh is reconstructed from its surface, and the report, stderr and `info`
// say so: how many points were sampled, and the mesh's own figures.
TEST_F(Cli, ReconstructOfAMeshSamplesItsSurfaceAndSaysSo) {
  const std::string mesh = std::string(BODYSKIN_MESHES_DIR) + "/mh_neutral_10k.ply";
  const fs::path rep = dir_ / "report.json";
  CliRun r = run("reconstruct " + mesh + " --report " + rep.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("input: mesh of 9999 vertices, 19994 triangles, closed"), std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("no intensity"), std::string::npos) << r.err;  // a surface has none
  const auto j = nlohmann::json::parse(slurp(rep));
  EXPECT_EQ(j["input_points"].get<int>(), 9999);
  const auto& in = j["input"];
  EXPECT_EQ(in["kind"], "mesh");
  EXPECT_EQ(in["triangles"].get<int>(), 19994);
  EXPECT_TRUE(in["closed"].get<bool>());
  EXPECT_TRUE(in["clean_skipped"].get<bool>());
  EXPECT_EQ(in["sample_spacing_mm"].get<double>(), 2.5);
  const double area = in["area_m2"].get<double>();
  // About area / spacing^2 points, every one of them kept.
  EXPECT_NEAR(in["sampled_points"].get<double>(), area * 1e6 / 6.25, 0.01 * area * 1e6 / 6.25);
  EXPECT_EQ(j["body_points"], in["sampled_points"]);
  EXPECT_NEAR(j["area_m2"].get<double>() / area, 1.0, 0.015);
  EXPECT_NEAR(j["volume_m3"].get<double>() / in["volume_m3"].get<double>(), 1.0, 0.01);

  CliRun info = run("info --json " + mesh);
  ASSERT_EQ(info.code, 0) << info.err;
  const auto i = nlohmann::json::parse(info.out);
  EXPECT_EQ(i["points"].get<int>(), 9999);
  EXPECT_EQ(i["mesh"]["triangles"].get<int>(), 19994);
  EXPECT_TRUE(i["mesh"]["closed"].get<bool>());
  EXPECT_DOUBLE_EQ(i["mesh"]["area_m2"].get<double>(), area);
  EXPECT_DOUBLE_EQ(i["mesh"]["volume_m3"].get<double>(), in["volume_m3"].get<double>());
  CliRun text = run("info " + mesh);
  EXPECT_NE(text.out.find("mesh        19994 triangles, closed"), std::string::npos) << text.out;
  // A point cloud says it is one, and has no mesh.
  CliRun points = run(std::string("info --json ") + BODYSKIN_SAMPLES_DIR + "/neutral_scan.ply");
  EXPECT_TRUE(nlohmann::json::parse(points.out)["mesh"].is_null());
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
  expect_valid_report(dir_ / "p1.json");  // with its selection and transform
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
  // A usage error writes no report, also after the work (--patches beyond the surface).
  const std::string out =
      " -o " + (dir_ / "x.stl").string() + " --report " + (dir_ / "r.json").string();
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
  EXPECT_EQ(files_in_dir(), 0u);  // no output, no temporary
}

// IGES is written in a child process while STEP is written here (exporters/export.h):
// the child's failure comes back as the command's one error, with its exit code. Here the
// IGES file (28 MB) outgrows `ulimit -f` (40000 blocks of 512 bytes) while the STEP (16 MB) and GLB
// (1 MB) fit: no new file is put in place, and the previous ones stay as they were (issue 11, 13
// and 14; the command was killed by SIGXFSZ, exit 153, and left its temporaries).
TEST_F(Cli, AnOutputFailingLateLeavesEveryPreviousOutputAsItWas) {
  for (const char* name : {"body.step", "body.igs", "body.glb"}) {
    std::ofstream(dir_ / name) << "previous " << name;
  }
  CliRun r =
      run("-c 'ulimit -f 40000; exec " + std::string(BODYSKIN_CLI) + " reconstruct " +
              BODYSKIN_SAMPLES_DIR + "/neutral_scan.ply -o " + (dir_ / "body.step").string() +
              " -o " + (dir_ / "body.igs").string() + " -o " + (dir_ / "body.glb").string() + "'",
          "/bin/sh");
  EXPECT_EQ(r.code, 4) << r.err;
  const std::size_t at = r.err.find("error: ");
  ASSERT_NE(at, std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\n', at), r.err.size() - 1) << r.err;
  EXPECT_NE(r.err.find("body.igs", at), std::string::npos) << r.err;
  EXPECT_EQ(files_in_dir(), 3u);  // no temporary
  for (const char* name : {"body.step", "body.igs", "body.glb"}) {
    EXPECT_EQ(slurp(dir_ / name), std::string("previous ") + name);
  }
}

// Issue 11, 14: --report in a missing directory was found after the surface files were
// written (exit 4, a.stl left); every output's temporary is made before any work now.
TEST_F(Cli, AnUnwritableReportFailsBeforeAnyWork) {
  CliRun r = run(std::string("reconstruct ") + BODYSKIN_SAMPLES_DIR + "/neutral_scan.ply -o " +
                 (dir_ / "a.stl").string() + " --report " + (dir_ / "no" / "r.json").string());
  EXPECT_EQ(r.code, 4);
  expect_one_error_line(r, "no/r.json");
  EXPECT_EQ(r.err.find("axes:"), std::string::npos) << r.err;  // nothing was reconstructed
  EXPECT_EQ(files_in_dir(), 0u);
}

// Issue 11, 11: every floating-point option of every subcommand refuses NaN and
// infinities as a usage error before any work (--slice nan crashed, --tolerance nan
// allocated 22 GB, batch --timeout nan switched the timeout off).
TEST_F(Cli, NanAndInfinityAreUsageErrorsForEveryFloatOption) {
  const std::string scan = std::string(BODYSKIN_SAMPLES_DIR) + "/neutral_scan.ply";
  const std::string out = (dir_ / "out").string();
  struct Case {
    std::string command, option;
  };
  std::vector<Case> cases;
  for (const char* opt :
       {"--noise", "--step", "--secondary", "--outliers", "--rotate", "--height"}) {
    cases.push_back({"simulate " + sample_mesh_ + " -o " + out + ".ply", opt});
  }
  for (const char* opt : {"--tolerance", "--patch-size", "--min-intensity", "--slice"}) {
    cases.push_back({"reconstruct " + scan + " -o " + out + ".stl", opt});
  }
  for (const char* opt : {"--timeout", "--patch-size", "--tolerance"}) {
    cases.push_back({"batch " + scan + " -o " + out, opt});
  }
  for (const Case& c : cases) {
    for (const char* value : {"nan", "inf", "-inf", "NaN", "1e999"}) {
      CliRun r = run(c.command + " " + c.option + " " + value);
      EXPECT_EQ(r.code, 2) << c.command << " " << c.option << " " << value << ": " << r.err;
      expect_one_error_line(r, "is not a finite number");
    }
  }
  // The lists: --offset X,Y and --transform's twelve numbers, one of them NaN.
  CliRun off = run("simulate " + sample_mesh_ + " -o " + out + ".ply --offset 0,nan");
  EXPECT_EQ(off.code, 2) << off.err;
  expect_one_error_line(off, "'nan' is not a finite number");
  CliRun tr =
      run("reconstruct " + scan + " -o " + out + ".stl --transform 1,0,0,0,0,1,0,0,0,0,1,inf");
  EXPECT_EQ(tr.code, 2) << tr.err;
  expect_one_error_line(tr, "'inf' is not a finite number");
  EXPECT_EQ(files_in_dir(), 0u);
}

// Issue 11, 10: a file name that is not UTF-8 crashed info --json, reconstruct and
// simulate (nlohmann type_error.316, exit 1). JSON carries each such byte as the text
// \xHH (core/json_text.h).
TEST_F(Cli, NonUtf8FileNamesAreEscapedInEveryJsonOutput) {
  const fs::path scan = dir_ / "J\xf6rg.ply";
  fs::copy_file(std::string(BODYSKIN_SAMPLES_DIR) + "/neutral_scan.ply", scan);
  CliRun info = run("info --json '" + scan.string() + "'");
  ASSERT_EQ(info.code, 0) << info.err;
  EXPECT_NE(info.out.find("J\\\\xF6rg.ply"), std::string::npos) << info.out;
  EXPECT_TRUE(nlohmann::json::accept(info.out)) << info.out;

  const fs::path rep = dir_ / "J\xf6rg.json", glb = dir_ / "J\xf6rg.gltf";
  CliRun rec = run("reconstruct '" + scan.string() + "' --report '" + rep.string() + "' -o '" +
                   glb.string() + "'");
  ASSERT_EQ(rec.code, 0) << rec.err;
  const nlohmann::json report = nlohmann::json::parse(slurp(rep));
  EXPECT_EQ(report["scan"], (dir_ / "J\\xF6rg.ply").string());
  EXPECT_EQ(report["outputs"][0], (dir_ / "J\\xF6rg.gltf").string());
  const nlohmann::json gltf = nlohmann::json::parse(slurp(glb));
  EXPECT_EQ(gltf["asset"]["extras"]["product"], "J\\xF6rg");
  EXPECT_EQ(gltf["buffers"][0]["uri"], "J%F6rg.bin");  // a URI: percent-encoded bytes
  EXPECT_TRUE(fs::exists(dir_ / "J\xf6rg.bin"));

  const fs::path truth = dir_ / "t\xf6.json";
  CliRun sim = run("simulate " + sample_mesh_ + " -o '" + (dir_ / "s\xf6.ply").string() +
                   "' --truth '" + truth.string() + "' --step 50");
  ASSERT_EQ(sim.code, 0) << sim.err;
  EXPECT_EQ(nlohmann::json::parse(slurp(truth))["scan"], (dir_ / "s\\xF6.ply").string());
}

// Issue 11, 12: a FIFO as the scan hung info and reconstruct in open().
TEST_F(Cli, AFifoAsTheScanIsAnInputErrorNotAHang) {
  const fs::path fifo = dir_ / "scan.csv";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  for (const char* cmd : {"info ", "reconstruct "}) {
    // `timeout`: without the fix the command would wait for a writer for ever.
    CliRun r =
        run("-c 'exec timeout 20 " + std::string(BODYSKIN_CLI) + " " + cmd + fifo.string() + "'",
            "/bin/sh");
    EXPECT_EQ(r.code, 3) << cmd << r.err;
    expect_one_error_line(r, "scan.csv: not a regular file (a FIFO)");
  }
}

// Issue 11, 2: an output that is the input (the same path, a hard link, a symlink; -o,
// --report, a .gltf's .bin, a --debug-dir file) is refused before any work: the .bin of
// `-o g/scan.gltf` overwrote the scan g/scan.bin, exit 0.
TEST_F(Cli, AnOutputThatIsTheInputIsAUsageErrorAndTheInputStays) {
  const fs::path scan = dir_ / "scan.bin";
  fs::copy_file(std::string(BODYSKIN_SAMPLES_DIR) + "/neutral_scan.ply", scan);
  const std::string before = slurp(scan);
  fs::create_hard_link(scan, dir_ / "hard.stl");
  fs::create_symlink(scan, dir_ / "soft.json");
  fs::create_directories(dir_ / "dbg");
  fs::create_symlink(scan, dir_ / "dbg" / "clean.ply");
  const std::string rec = "reconstruct " + scan.string();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {" -o " + (dir_ / "scan.gltf").string(), "the buffer of -o"},
      {" -o " + (dir_ / "hard.stl").string(), "-o " + (dir_ / "hard.stl").string()},
      {" --report " + (dir_ / "soft.json").string(), "--report"},
      {" --debug-dir " + (dir_ / "dbg").string(), "--debug-dir"},
  };
  for (const auto& [args, who] : cases) {
    CliRun r = run(rec + args);
    EXPECT_EQ(r.code, 2) << args << ": " << r.err;
    expect_one_error_line(r, who);
    expect_one_error_line(r, "is the input " + scan.string());
  }
  CliRun sim = run("simulate " + scan.string() + " -o " + scan.string());
  EXPECT_EQ(sim.code, 2) << sim.err;
  expect_one_error_line(sim, "is the input");
  EXPECT_EQ(slurp(scan), before);
  EXPECT_EQ(files_in_dir(), 4u);  // scan.bin, its two links, dbg/
}

// Issue 11, 13: SIGTERM (or Ctrl-C) during reconstruct left its *.tmp-PID-N files. Now the
// handler removes them, prints one error line, and the command ends by the signal.
TEST_F(Cli, SigtermDuringReconstructRemovesTheTemporariesAndSaysSo) {
  const fs::path err = dir_ / "stderr.txt";
  fs::create_directories(dir_ / "out");
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::freopen(err.c_str(), "w", stderr);
    std::freopen("/dev/null", "w", stdout);
    const std::string scan = std::string(BODYSKIN_SAMPLES_DIR) + "/neutral_scan.ply";
    ::execl(BODYSKIN_CLI, BODYSKIN_CLI, "reconstruct", scan.c_str(), "-o",
            (dir_ / "out" / "body.step").c_str(), "-o", (dir_ / "out" / "body.igs").c_str(), "-o",
            (dir_ / "out" / "body.stl").c_str(), nullptr);
    ::_exit(127);
  }
  // The temporaries exist from the start; the signal comes during the work.
  for (int i = 0; i < 200 && test::files_in(dir_ / "out") < 3; ++i) ::usleep(10'000);
  ::usleep(300'000);
  ::kill(pid, SIGTERM);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "exit " << WEXITSTATUS(status);
  EXPECT_EQ(WTERMSIG(status), SIGTERM);  // exit status 143 in a shell
  // Its "axes:" line may come first; the error is the one last line.
  const std::string text = slurp(err);
  const std::size_t at = text.find("error: ");
  ASSERT_NE(at, std::string::npos) << text;
  EXPECT_EQ(at == 0 || text[at - 1] == '\n', true) << text;
  EXPECT_EQ(text.find('\n', at), text.size() - 1) << text;
  EXPECT_NE(text.find("reconstruct: interrupted by SIGTERM", at), std::string::npos) << text;
  ::usleep(100'000);  // the IGES child, if it had started, is gone
  EXPECT_EQ(test::files_in(dir_ / "out"), 0u);
}

// Issue 11, 17: --tolerance 0.001 (allowed) ran 293 s, took 7.4 GB and wrote a 3.8 GB STL.
// The tessellation's triangle count is bounded; a tolerance beyond it fails at once.
TEST_F(Cli, ATooFineToleranceFailsEarlyAndSaysWhatFits) {
  CliRun r =
      run(std::string("reconstruct ") + BODYSKIN_SAMPLES_DIR + "/neutral_scan.ply -o " +
          (dir_ / "a.stl").string() + " -o " + (dir_ / "a.step").string() + " --tolerance 0.001");
  EXPECT_EQ(r.code, 2) << r.err;
  const std::size_t at = r.err.find("error: ");
  ASSERT_NE(at, std::string::npos) << r.err;
  EXPECT_NE(r.err.find("more than the 10 M allowed; a tolerance of ", at), std::string::npos)
      << r.err;
  EXPECT_EQ(files_in_dir(), 0u);
}

}  // namespace
}  // namespace bodyskin
