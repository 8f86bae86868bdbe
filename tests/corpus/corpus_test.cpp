// The bad-input corpus (cases.txt): every file goes through
// `bodyskin reconstruct FILE -o out.stl --report r.json`, `bodyskin info FILE` (reader
// errors) and `bodyskin batch FILE -o DIR`, every bad manifest through `bodyskin batch`,
// and must fail with its own exit code and `error:` line, leave no output behind and not
// crash (no signal, no sanitizer report). Files named "gen:NAME" are made here at test time:
// analytic shapes, and transformed copies of a simulated scan of the bundled body.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/point_cloud.h"
#include "io/ply_writer.h"
#include "io/scan_reader.h"

namespace bodyskin {
namespace {

namespace fs = std::filesystem;

struct Case {
  std::string file;  // relative to BODYSKIN_CORPUS_DIR, or "gen:NAME"
  int code = 0;
  std::string needle;
};

// gtest prints the case as its file, not as bytes.
void PrintTo(const Case& c, std::ostream* os) { *os << c.file; }

// cases.txt: "FILE CODE SUBSTRING...", '#' comments and blank lines skipped.
std::vector<Case> load_cases() {
  std::vector<Case> out;
  std::ifstream in(std::string(BODYSKIN_CORPUS_DIR) + "/cases.txt");
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    Case c;
    ss >> c.file >> c.code;
    std::getline(ss >> std::ws, c.needle);
    out.push_back(c);
  }
  return out;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

int run_command(const std::string& cmd) {
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

fs::path scratch_root() {
  static const fs::path root = [] {
    fs::path p = fs::temp_directory_path() / ("bodyskin_corpus_" + std::to_string(::getpid()));
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
  }();
  return root;
}

// ---- generated inputs ------------------------------------------------------

// The bundled body scanned standing by `simulate` with `options` (written to `name` in the
// scratch folder), body points only (no walls, secondary reflections or outliers, so that
// the transforms below move only the body). mm, Z up.
PointCloud scanned_body(const std::string& name, const std::string& options) {
  const fs::path scan = scratch_root() / name;
  const std::string cmd = std::string(BODYSKIN_CLI) + " simulate " + BODYSKIN_SAMPLES_DIR +
                          "/mh_body_neutral.obj --no-walls --secondary 0 --outliers 0 " + options +
                          " -o " + scan.string() + " >/dev/null 2>&1";
  EXPECT_EQ(run_command(cmd), 0) << cmd;
  auto r = read_scan(scan.string());
  EXPECT_TRUE(r.ok());
  return r.ok() ? std::move(r.value()) : PointCloud{};
}

const PointCloud& standing_body() {
  static const PointCloud cloud = scanned_body("standing.ply", "");
  return cloud;
}

double max_z(const PointCloud& c) {
  double z = -INFINITY;
  for (const auto& p : c.positions) z = std::max(z, p.z());
  return z;
}

PointCloud sphere() {
  // 1 m across: as tall as it is wide, so no standing body.
  std::mt19937 rng(42);
  std::normal_distribution<double> g;
  PointCloud c;
  for (int i = 0; i < 20000; ++i) {
    Eigen::Vector3d d;
    for (int k = 0; k < 3; ++k)
      d[k] = g(rng);  // in turn: g++ and clang evaluate arguments in other orders
    c.positions.push_back(500.0 * d.normalized() + Eigen::Vector3d(0, 0, 500));
  }
  return c;
}

PointCloud box() {
  // Torso-sized and 1.7 m tall: passes the height checks, but has no legs or arms.
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Eigen::Vector3d size(500, 300, 1700);
  PointCloud c;
  for (int i = 0; i < 30000; ++i) {
    Eigen::Vector3d p;
    for (int k = 0; k < 3; ++k) p[k] = u(rng);  // in turn, as above
    const int face = i % 6;
    p[face / 2] = face % 2;  // push one coordinate onto a face
    c.positions.push_back(p.cwiseProduct(size) - Eigen::Vector3d(250, 150, 0));
  }
  return c;
}

PointCloud lying_body() {
  // Turned about the front-back (Y) axis: head along +X, lying on the floor.
  PointCloud c = standing_body();
  for (auto& p : c.positions) p = Eigen::Vector3d(p.z(), p.y(), 400.0 - p.x());
  return c;
}

PointCloud legs_only() {
  // Everything below 40% of the height: the legs, cut below the crotch.
  PointCloud in = standing_body();
  const double cut = 0.4 * max_z(in);
  PointCloud c;
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (in.positions[i].z() >= cut) continue;
    c.positions.push_back(in.positions[i]);
    if (in.has_intensity()) c.intensity.push_back(in.intensity[i]);
  }
  return c;
}

// The bundled body scanned with its arms swung about the shoulders in the frontal plane,
// `degrees` down toward the torso (negative: up), by `simulate --arms-in` (simulate/pose.h:
// the arms leave the torso at about 0.80 of the height, 0.11 out, about 38 degrees from the
// vertical).
PointCloud arms_swung(double degrees) {
  return scanned_body("arms_" + std::to_string(static_cast<int>(degrees)) + ".ply",
                      "--arms-in " + std::to_string(degrees));
}

// Swung down 40 degrees: hanging vertically, pressed against the torso.
PointCloud arms_down() { return arms_swung(40.0); }

fs::path generated(const std::string& name) {
  static const std::map<std::string, std::function<PointCloud()>> kMakers = {
      {"sphere.ply", sphere},         {"box.ply", box},
      {"lying_body.ply", lying_body}, {"legs_only.ply", legs_only},
      {"arms_down.ply", arms_down},
  };
  const fs::path path = scratch_root() / name;
  if (fs::exists(path)) return path;
  const auto it = kMakers.find(name);
  if (it == kMakers.end()) {
    ADD_FAILURE() << "no generator for gen:" << name;
    return path;
  }
  const Status s = write_ply(path.string(), it->second());
  EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message);
  return path;
}

// Each test runs in its own process (gtest_discover_tests): its scratch folder goes
// with it.
class ScratchCleanup : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(fs::temp_directory_path() / ("bodyskin_corpus_" + std::to_string(::getpid())),
                   ec);
  }
};
[[maybe_unused]] ::testing::Environment* const kCleanup =
    ::testing::AddGlobalTestEnvironment(new ScratchCleanup);

// ---- the test --------------------------------------------------------------

class Corpus : public ::testing::TestWithParam<Case> {};

// The command's stderr: no crash, no sanitizer report, exit `code`, and one `error:` line,
// the last, that contains `needle`.
void expect_one_error(const std::string& what, int got, int code, const std::string& text,
                      const std::string& needle) {
  EXPECT_LT(got, 128) << what << ": killed by a signal\n" << text;
  EXPECT_EQ(text.find("Sanitizer"), std::string::npos) << what << "\n" << text;
  EXPECT_EQ(text.find("runtime error:"), std::string::npos) << what << "\n" << text;
  EXPECT_EQ(got, code) << what << "\n" << text;
  // Informational lines ("axes: ...") may come first; the error is the last line
  // and the only one.
  std::vector<std::string> lines;
  std::istringstream ss(text);
  for (std::string l; std::getline(ss, l);) lines.push_back(l);
  ASSERT_FALSE(lines.empty()) << what << ": nothing on stderr";
  EXPECT_EQ(lines.back().rfind("error: ", 0), 0u) << what << "\n" << text;
  EXPECT_EQ(
      std::count_if(lines.begin(), lines.end(),
                    [](const std::string& l) { return l.find("error:") != std::string::npos; }),
      1)
      << what << "\n"
      << text;
  EXPECT_NE(lines.back().find(needle), std::string::npos)
      << what << ": expected '" << needle << "' in\n"
      << text;
}

TEST_P(Corpus, FailsWithItsOwnErrorAndNoOutput) {
  const Case& c = GetParam();
  const bool manifest = c.file.rfind("manifest:", 0) == 0;
  const std::string file = manifest ? c.file.substr(9) : c.file;
  const fs::path input =
      file.rfind("gen:", 0) == 0 ? generated(file.substr(4)) : fs::path(BODYSKIN_CORPUS_DIR) / file;
  ASSERT_TRUE(fs::exists(input)) << input;
  const fs::path dir = scratch_root() / ("run_" + fs::path(file).filename().string());
  const fs::path outdir = dir / "out";
  fs::remove_all(dir);
  fs::create_directories(outdir);
  const fs::path err = dir / "stderr.txt";
  const std::string quiet = " >/dev/null 2>" + err.string() + " </dev/null";
  const std::string cli = std::string(BODYSKIN_CLI);

  if (manifest) {  // the batch stops before any work: no OUTDIR
    const fs::path batch_out = dir / "batch";
    const int code =
        run_command(cli + " batch '" + input.string() + "' -o " + batch_out.string() + quiet);
    expect_one_error("batch", code, c.code, slurp(err), c.needle);
    EXPECT_FALSE(fs::exists(batch_out)) << "batch made " << batch_out;
    fs::remove_all(dir);
    return;
  }

  int code = run_command(cli + " reconstruct '" + input.string() + "' -o " +
                         (outdir / "out.stl").string() + " --report " +
                         (outdir / "r.json").string() + quiet);
  expect_one_error("reconstruct", code, c.code, slurp(err), c.needle);
  // Nothing but the report, the run's record: its error, with the stage that failed.
  for (const auto& e : fs::directory_iterator(outdir)) {
    EXPECT_EQ(e.path().filename(), "r.json") << "output left behind: " << e.path();
  }
  const auto report = nlohmann::json::parse(slurp(outdir / "r.json"), nullptr, false);
  ASSERT_TRUE(report.is_object()) << "no report in " << outdir;
  const nlohmann::json error = report.value("error", nlohmann::json::object());
  ASSERT_TRUE(error.is_object()) << report;
  EXPECT_EQ(error.value("exit_code", -1), c.code) << report;
  EXPECT_NE(error.value("message", "").find(c.needle), std::string::npos) << report;
  const std::string stage = error.value("stage", "");
  EXPECT_TRUE(stage == "read" || stage == "axes" || stage == "clean" || stage == "segment")
      << report;
  for (const char* named : {"clean", "segment"}) {  // the stages that say their name
    if (c.needle.rfind(std::string(named) + ": ", 0) == 0) {
      EXPECT_EQ(stage, named) << report;
    }
  }
  EXPECT_EQ(report.value("outputs", nlohmann::json()), nlohmann::json::array()) << report;

  if (c.code == 3) {  // a reader's error: `info` reads the scan the same way
    code = run_command(cli + " info '" + input.string() + "'" + quiet);
    expect_one_error("info", code, c.code, slurp(err), c.needle);
  }

  // In a batch, the scan is a failed row with the worker's exit code and message; the
  // batch itself exits 6 and leaves no output file for it.
  const fs::path batch_out = dir / "batch";
  code = run_command(cli + " batch '" + input.string() + "' -o " + batch_out.string() +
                     " --formats stl" + quiet);
  EXPECT_EQ(code, 6) << slurp(err);
  const std::string summary = slurp(batch_out / "summary.jsonl");
  const auto row = nlohmann::json::parse(summary, nullptr, false);
  ASSERT_FALSE(row.is_discarded()) << summary;
  EXPECT_EQ(row.value("status", ""), "failed") << summary;
  EXPECT_EQ(row.value("exit_code", -1), c.code) << summary;
  EXPECT_NE(row.value("error", "").find(c.needle), std::string::npos) << summary;
  EXPECT_EQ(row.value("stage", ""), stage) << summary;  // from the worker's report
  for (const auto& e : fs::recursive_directory_iterator(batch_out)) {
    const std::string ext = e.path().extension().string();
    EXPECT_TRUE(ext != ".stl" && e.path().filename().string().find(".tmp-") == std::string::npos)
        << "batch left " << e.path();
  }
  fs::remove_all(dir);
}

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  std::string n = info.param.file;
  for (char& ch : n) {
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  }
  return n;
}

INSTANTIATE_TEST_SUITE_P(Cases, Corpus, ::testing::ValuesIn(load_cases()), case_name);

}  // namespace
}  // namespace bodyskin
