// End-to-end tests of `bodyskin batch`: bad scans, a worker killed mid-write, a kill -9 of
// the whole batch and its resume, determinism across --jobs, shards through GNU parallel.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <thread>
#include <tuple>
#include <utility>

#include "batch/job_list.h"
#include "sanitized.h"
#include "test_files.h"

// GCC 12 warns falsely on "literal" + std::string temporaries (-Wrestrict, bug 105329),
// which these command lines are made of.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wrestrict"
#endif

namespace bodyskin::batch {
namespace {

namespace fs = std::filesystem;
using std::chrono::seconds;

// Fast settings: coarse patches, a coarse tessellation.
const std::string kFast = " --patch-size 60 --tolerance 2";
constexpr int kGoodScans = 9;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

int run(const std::string& args) {
  const std::string cmd = std::string(BODYSKIN_CLI) + " " + args + " >/dev/null 2>&1 </dev/null";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// `bodyskin ARGS` in the background, in its own process group (so that the test can kill
// the batch and its workers at once, as a kill of a job script would).
pid_t start(const std::string& args) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setpgid(0, 0);
    const std::string cmd = "exec " + std::string(BODYSKIN_CLI) + " " + args + " >/dev/null 2>&1";
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::setpgid(pid, pid);
  return pid;
}

int wait_exit(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// Summary rows by column name; the header's field count is checked on every row (a partial
// line would fail it).
using Row = std::map<std::string, std::string>;
std::vector<Row> read_summary(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  const auto header = split_csv_line(line);
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    const auto f = split_csv_line(line);
    EXPECT_EQ(f.size(), header.size()) << line;
    Row r;
    for (std::size_t i = 0; i < header.size() && i < f.size(); ++i) r[header[i]] = f[i];
    rows.push_back(r);
  }
  return rows;
}

// The summary without the timing columns (the last two): what must repeat exactly.
std::string figures_of(const fs::path& csv) {
  std::istringstream in(slurp(csv));
  std::string line, out;
  while (std::getline(in, line)) {
    for (int i = 0; i < 2; ++i) line = line.substr(0, line.rfind(','));
    out += line + "\n";
  }
  return out;
}

std::vector<fs::path> temp_files(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().filename().string().find(".tmp-") != std::string::npos) out.push_back(e.path());
  }
  return out;
}

// Every file under its final name in `out` is whole: STL and GLB sizes match their
// headers, STEP and IGES end as their formats end, JSON files parse, the summaries hold
// whole rows and name each scan once, the CSV and the JSONL the same scans, each with a
// result.json; `killed`: a kill -9 may have caught scans in flight.
void expect_only_complete_files(const fs::path& out, bool killed) {
  for (const auto& e : fs::recursive_directory_iterator(out)) {
    if (!e.is_regular_file()) continue;
    const fs::path& p = e.path();
    const std::string name = p.filename().string(), ext = p.extension().string();
    if (name.find(".tmp-") != std::string::npos) continue;  // not an output: removed on rerun
    const std::string bytes = slurp(p);
    const auto u32 = [&](std::size_t at) {
      std::uint32_t v = 0;
      for (int k = 3; k >= 0; --k) v = (v << 8) | static_cast<unsigned char>(bytes[at + k]);
      return v;
    };
    if (ext == ".stl") {
      ASSERT_GE(bytes.size(), 84u) << p;
      EXPECT_EQ(bytes.size(), 84u + 50u * u32(80)) << p;
    } else if (ext == ".glb") {
      ASSERT_GE(bytes.size(), 12u) << p;
      EXPECT_EQ(bytes.substr(0, 4), "glTF") << p;
      EXPECT_EQ(bytes.size(), u32(8)) << p;
    } else if (ext == ".step") {
      EXPECT_NE(
          bytes.find("END-ISO-10303-21;", bytes.size() - std::min<std::size_t>(bytes.size(), 64)),
          std::string::npos)
          << p;
    } else if (ext == ".igs") {  // the last line is the Terminate section's: 'T' in column 73
      const std::size_t last = bytes.rfind('\n', bytes.size() - 2);
      const std::string line = bytes.substr(last == std::string::npos ? 0 : last + 1);
      EXPECT_TRUE(line.size() >= 73 && line[72] == 'T') << p << ": " << line;
    } else if (ext == ".json") {
      EXPECT_FALSE(nlohmann::json::parse(bytes, nullptr, false).is_discarded()) << p;
    }
  }
  std::vector<std::string> csv, jsonl;
  for (Row& r : read_summary(out / "summary.csv")) csv.push_back(r["subject"]);
  std::istringstream in(slurp(out / "summary.jsonl"));
  for (std::string line; std::getline(in, line);) {
    const auto j = nlohmann::json::parse(line, nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << line;
    jsonl.push_back(j["subject"].get<std::string>());
  }
  const std::set<std::string> listed(csv.begin(), csv.end()), listed_j(jsonl.begin(), jsonl.end());
  EXPECT_EQ(listed.size(), csv.size()) << "a scan twice in the CSV";
  EXPECT_EQ(listed_j.size(), jsonl.size()) << "a scan twice in the JSONL";
  // The summaries name the scans with a result on disk. After a kill, less at most the two
  // (--jobs 2) whose worker was starting or finishing at that moment (run_batch.h,
  // BatchOutcome), and the two files (renamed one after the other) may differ by those.
  std::set<std::string> finished;
  for (const auto& e : fs::directory_iterator(out)) {
    if (fs::exists(e.path() / "result.json")) finished.insert(e.path().filename().string());
  }
  for (const std::string& id : listed) EXPECT_TRUE(finished.count(id)) << id << ": no result";
  for (const std::string& id : listed_j) EXPECT_TRUE(finished.count(id)) << id << ": no result";
  if (killed) {
    EXPECT_LE(finished.size(), listed.size() + 2);
    EXPECT_LE(finished.size(), listed_j.size() + 2);
  } else {
    EXPECT_EQ(csv, jsonl);
    EXPECT_EQ(listed, finished);
  }
}

// Scans of `out` whose result.json was written at or after `since`.
std::size_t results_since(const fs::path& out, fs::file_time_type since) {
  std::size_t n = 0;
  std::error_code ec;
  for (fs::directory_iterator it(out, ec), end; !ec && it != end; it.increment(ec)) {
    const auto t = fs::last_write_time(it->path() / "result.json", ec);
    if (!ec && t >= since) ++n;
    ec.clear();
  }
  return n;
}

// Waits until `n` scans have finished since `since`, then kills the batch and its workers;
// returns the batch's exit status (it may have finished first).
int kill_batch_after(pid_t batch, const fs::path& out, fs::file_time_type since, std::size_t n) {
  for (auto t0 = std::chrono::steady_clock::now();
       std::chrono::steady_clock::now() - t0 < seconds(300);) {
    int status = 0;
    if (::waitpid(batch, &status, WNOHANG) == batch) {
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    if (results_since(out, since) >= n) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(-batch, SIGKILL);
  return wait_exit(batch);
}

class BatchCli : public ::testing::Test {
 protected:
  // Up to nine good scans of the sample body (seeds and turns differ; each simulated when a
  // test first asks for it: every test runs in a process of its own, and most need one or
  // two) and three bad ones.
  static void SetUpTestSuite() {
    data_ = fs::temp_directory_path() / ("bodyskin_batch_" + std::to_string(::getpid()));
    fs::remove_all(data_);
    fs::create_directories(data_ / "scans");
    fs::create_directories(data_ / "bad");
    std::ofstream(data_ / "bad" / "empty.ply");
    std::ofstream(data_ / "bad" / "garbage.xyz") << "this is not\na point cloud\n";
    // A box of points: read fine, but not a body.
    std::ofstream box(data_ / "bad" / "box.xyz");
    for (int i = 0; i < 3000; ++i) {
      box << (i * 37 % 200) << " " << (i * 91 % 200) << " " << (i * 53 % 1700) << "\n";
    }
  }
  static void TearDownTestSuite() { fs::remove_all(data_); }

  void SetUp() override {
    dir_ = data_ / ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::create_directories(dir_);
  }

  // With small inputs (the instrumented build) the scans are a third as dense (10 mm slices,
  // 24 rays a head: 45k points, against 120k): what is tested is the batch, and a conversion's
  // figures need only be the same from run to run.
  static fs::path good(int i) {
    EXPECT_TRUE(i >= 1 && i <= kGoodScans) << i;
    const fs::path scan = data_ / "scans" / ("g" + std::to_string(i) + ".ply");
    if (!fs::exists(scan)) {
      EXPECT_EQ(run("simulate " + std::string(BODYSKIN_SAMPLES_DIR) + "/mh_body_neutral.obj -o " +
                    scan.string() + " --seed " + std::to_string(i) + " --rotate " +
                    std::to_string(37 * i) + (test::small_inputs() ? " --step 10 --leds 24" : "")),
                0);
    }
    return scan;
  }

  static inline fs::path data_;
  fs::path dir_;
};

TEST_F(BatchCli, TwelveScansBadOnesKilledWorkerAndKilledBatchResume) {
  // Input order: the summary's order. Row 4 converts to all four formats and is the one
  // whose worker is killed mid-write.
  const fs::path manifest = dir_ / "list.csv";
  {
    std::ofstream m(manifest);
    m << "scan,subject_id,formats\n"
      << good(1).string() << ",S01,stl\n"
      << good(2).string() << ",S02,stl\n"
      << (data_ / "bad/empty.ply").string() << ",BAD_EMPTY,stl\n"
      << good(3).string() << ",S03,none\n"
      << good(4).string() << ",S04,step;igs;glb;stl\n"
      << (data_ / "bad/garbage.xyz").string() << ",BAD_TEXT,stl\n"
      << good(5).string() << ",S05,stl\n"
      << (data_ / "bad/box.xyz").string() << ",BAD_BOX,stl\n"
      << good(6).string() << ",S06,none\n"
      << good(7).string() << ",S07,stl\n"
      << good(8).string() << ",S08,none\n"
      << good(9).string() << ",S09,stl\n";
  }
  const fs::path out = dir_ / "out";
  const std::string args =
      "batch " + manifest.string() + " -o " + out.string() + " --jobs 2" + kFast;

  // 1. The whole batch; the worker of S04 is killed while it writes a file (its temporary
  //    name carries the worker's pid; the IGES file's, that of the worker's own child,
  //    which dies with it: exporters/export.h).
  pid_t batch = start(args);
  bool killed = false;
  for (auto t0 = std::chrono::steady_clock::now();
       !killed && std::chrono::steady_clock::now() - t0 < seconds(300);) {
    std::error_code ec;
    for (fs::directory_iterator it(out / "S04", ec), end; !ec && it != end; it.increment(ec)) {
      const std::string name = it->path().filename().string();
      const auto at = name.find(".tmp-");
      if (at == std::string::npos || name.rfind("log.txt", 0) == 0 ||
          name.find(".igs.tmp-") != std::string::npos)
        continue;
      if (fs::file_size(it->path(), ec) == 0) continue;  // not writing yet
      ::kill(std::stoi(name.substr(at + 5)), SIGKILL);
      killed = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_TRUE(killed) << "S04 never started writing";
  EXPECT_EQ(wait_exit(batch), 6);  // some scans failed
  std::vector<Row> rows = read_summary(out / "summary.csv");
  ASSERT_EQ(rows.size(), 12u);
  std::map<std::string, Row> first;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i]["index"], std::to_string(i));
    first[rows[i]["subject"]] = rows[i];
  }
  EXPECT_EQ(first["S04"]["status"], "crashed");
  EXPECT_EQ(first["S04"]["exit_code"], "137");
  EXPECT_EQ(first["S04"]["error"].rfind("crashed (signal 9, Killed): killed from outside", 0), 0u)
      << first["S04"]["error"];
  EXPECT_EQ(first["BAD_EMPTY"]["status"], "failed");
  EXPECT_EQ(first["BAD_EMPTY"]["exit_code"], "3");
  EXPECT_NE(first["BAD_EMPTY"]["error"].find("empty.ply: file is empty"), std::string::npos);
  EXPECT_EQ(first["BAD_TEXT"]["exit_code"], "3");
  EXPECT_NE(first["BAD_TEXT"]["error"].find("garbage.xyz: line 1:"), std::string::npos);
  EXPECT_EQ(first["BAD_BOX"]["status"], "failed");
  EXPECT_EQ(first["BAD_BOX"]["exit_code"], "5");  // read fine, not a body
  EXPECT_NE(first["BAD_BOX"]["error"].find("box.xyz: segment:"), std::string::npos);
  for (const char* id : {"S01", "S02", "S03", "S05", "S06", "S07", "S08", "S09"}) {
    EXPECT_EQ(first[id]["status"], "ok") << id << ": " << first[id]["error"];
    // The sample body is 1.6125 m2 (samples/). At this test's coarse 60 mm patches (kFast)
    // its scans come out about 3 % low (S03 -3.0 %, -3.2 % while the untangle stage had no
    // area budget), at the edge of issue 5's 3 %, which holds for the default patch size
    // (tools/evaluate_bodies); the bound here is the CLI tests' robustness bound, 5 %.
    EXPECT_NEAR(std::stod(first[id]["area_m2"]) / 1.6125, 1.0, 0.05) << id;
  }
  EXPECT_TRUE(fs::exists(out / "S01" / "S01.stl"));
  EXPECT_FALSE(fs::exists(out / "S03" / "S03.stl"));  // report only
  EXPECT_TRUE(fs::exists(out / "S03" / "report.json"));
  EXPECT_EQ(temp_files(out), std::vector<fs::path>{});
  expect_only_complete_files(out, false);
  EXPECT_EQ(nlohmann::json::parse(slurp(out / "S04" / "result.json"))["status"], "crashed");

  // 2. Everything again (--force), and a kill -9 of the batch and its workers once three
  //    scans are converted again: the summary names each scan once, in whole lines
  //    (those not redone yet with run 1's result), and every file under its final name is
  //    whole.
  auto since = fs::file_time_type::clock::now();
  batch = start(args + " --force");
  EXPECT_EQ(kill_batch_after(batch, out, since, 3), 128 + SIGKILL);
  const std::size_t redone = results_since(out, since);
  EXPECT_GE(redone, 3u);
  EXPECT_LT(redone, 12u);
  expect_only_complete_files(out, true);

  // 3. The resumed batch killed too, two conversions later: it kept what run 2 finished.
  since = fs::file_time_type::clock::now();
  batch = start(args);
  const int code = kill_batch_after(batch, out, since, 2);
  EXPECT_TRUE(code == 128 + SIGKILL || code == 6) << code;  // killed, or done first
  expect_only_complete_files(out, true);

  // 4. The rerun finishes the rest: every scan exactly once, S04 converted now, the same
  //    figures as in run 1, no temporary file anywhere.
  EXPECT_EQ(run(args), 6);
  rows = read_summary(out / "summary.csv");
  ASSERT_EQ(rows.size(), 12u);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i]["index"], std::to_string(i));
    const std::string id = rows[i]["subject"];
    if (id == "S04") continue;
    for (const char* col : {"status", "error", "area_m2", "volume_m3", "patch_count",
                            "head_area_m2", "right_leg_volume_m3"}) {
      EXPECT_EQ(rows[i][col], first[id][col]) << id << " " << col;
    }
  }
  EXPECT_EQ(rows[4]["status"], "ok") << rows[4]["error"];
  for (const char* ext : {".step", ".igs", ".glb", ".stl"}) {
    EXPECT_GT(fs::file_size(out / "S04" / (std::string("S04") + ext)), 1000u) << ext;
  }
  EXPECT_EQ(temp_files(out), std::vector<fs::path>{});
  expect_only_complete_files(out, false);
}

TEST_F(BatchCli, JobsOneAndTwoGiveIdenticalFiguresAndGeometry) {
  std::string inputs;
  for (int i : {1, 2, 3, 5}) inputs += " " + good(i).string();
  const fs::path a = dir_ / "jobs1", b = dir_ / "jobs2";
  // The STEP and IGES headers carry the time of writing unless SOURCE_DATE_EPOCH sets it:
  // with it, every output of every format is byte for byte the same.
  std::optional<test::ScopedEnv> epoch;
  epoch.emplace("SOURCE_DATE_EPOCH", "1765000000");
  ASSERT_EQ(
      run("batch" + inputs + " -o " + a.string() + " --formats step,igs,glb,stl --jobs 1" + kFast),
      0);
  ASSERT_EQ(
      run("batch" + inputs + " -o " + b.string() + " --formats step,igs,glb,stl --jobs 2" + kFast),
      0);
  epoch.reset();
  EXPECT_EQ(figures_of(a / "summary.csv"), figures_of(b / "summary.csv"));
  EXPECT_EQ(read_summary(a / "summary.csv").size(), 4u);
  for (int i : {1, 2, 3, 5}) {
    const std::string id = "g" + std::to_string(i);
    for (const char* ext : {".step", ".igs", ".glb", ".stl"}) {
      const std::string bytes = slurp(a / id / (id + ext));
      EXPECT_GT(bytes.size(), 1000u) << id << ext;
      EXPECT_TRUE(bytes == slurp(b / id / (id + ext))) << id << ext << " differs";
    }
    auto ra = nlohmann::json::parse(slurp(a / id / "report.json"));
    auto rb = nlohmann::json::parse(slurp(b / id / "report.json"));
    for (auto* r : {&ra, &rb}) {
      r->erase("timings_ms");
      r->erase("outputs");  // paths under each OUTDIR
    }
    EXPECT_EQ(ra, rb) << id;
  }

  // A rerun skips complete scans (the summary is unchanged, timings too); other options
  // convert again (ResumeKeysOnTheScanNotOnTimesOrOrder: a changed scan).
  const std::string formats = " --formats step,igs,glb,stl --jobs 2";
  const std::string before = slurp(b / "summary.csv");
  ASSERT_EQ(run("batch" + inputs + " -o " + b.string() + formats + kFast), 0);
  EXPECT_EQ(slurp(b / "summary.csv"), before);
  const auto t_stl = fs::last_write_time(b / "g1" / "g1.stl");
  ASSERT_EQ(run("batch " + good(1).string() + " -o " + b.string() + formats +
                " --patch-size 60 --tolerance 3"),
            0);
  EXPECT_GT(fs::last_write_time(b / "g1" / "g1.stl"), t_stl);  // redone
}

TEST_F(BatchCli, ShardsThroughGnuParallelMergeToTheUnshardedSummary) {
  std::string inputs;
  for (int i : {1, 2, 3, 5, 6}) inputs += " " + good(i).string();
  const fs::path whole = dir_ / "whole", sharded = dir_ / "sharded";
  ASSERT_EQ(run("batch" + inputs + " -o " + whole.string() + " --formats none --jobs 2" + kFast),
            0);
  // Two "hosts" for GNU parallel's --sshlogin: an ssh stand-in that runs the command here.
  // The remote side of parallel execs $SHELL, which a real ssh login sets; CI may run
  // without it, so the stand-in sets it the same way.
  if (std::system("parallel --version >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "GNU parallel is not installed";
  }
  const fs::path ssh = dir_ / "local-ssh";
  std::ofstream(ssh) << "#!/bin/sh\n"
                        "while [ $# -gt 0 ]; do case $1 in -*) shift ;; *) shift; break ;; "
                        "esac; done\n"
                        "[ \"${1:-}\" = \"--\" ] && shift\n"
                        "SHELL=${SHELL:-/bin/sh} exec sh -c \"$*\"\n";
  fs::permissions(ssh, fs::perms::owner_all);
  const std::string cmd = "parallel --will-cite --ssh " + ssh.string() +
                          " --sshlogin 1/hostA,1/hostB " + BODYSKIN_CLI + " batch" + inputs +
                          " -o " + sharded.string() + " --formats none --jobs 1" + kFast +
                          " --shard {}/2 ::: 1 2 >/dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(read_summary(sharded / "summary-1-of-2.csv").size(), 3u);  // scans 0, 2, 4
  EXPECT_EQ(read_summary(sharded / "summary-2-of-2.csv").size(), 2u);
  const std::string merge =
      std::string(BODYSKIN_MERGE_SUMMARIES) + " " + sharded.string() + " >/dev/null";
  ASSERT_EQ(std::system(merge.c_str()), 0);
  EXPECT_EQ(figures_of(sharded / "summary.csv"), figures_of(whole / "summary.csv"));
  // JSONL: the same objects in the same order once timings are left out.
  const auto objects = [](const fs::path& p) {
    std::vector<nlohmann::json> out;
    std::istringstream in(slurp(p));
    for (std::string line; std::getline(in, line);) {
      auto j = nlohmann::json::parse(line);
      for (const char* k : {"wall_ms", "reconstruct_ms", "timings_ms"}) j.erase(k);
      out.push_back(j);
    }
    return out;
  };
  EXPECT_EQ(objects(sharded / "summary.jsonl"), objects(whole / "summary.jsonl"));
  // A missing shard is an error, not a short summary.
  fs::remove(sharded / "summary-2-of-2.csv");
  EXPECT_NE(std::system(merge.c_str()), 0);
}

TEST_F(BatchCli, WorkerLimitsAreRecordedFailures) {
  const fs::path out = dir_ / "out";
  // AddressSanitizer's shadow memory takes terabytes of address space: no --memory-limit
  // (RLIMIT_AS) admits a sanitized worker. The normal build runs this part.
  const bool run_memory_cases = !test::kAddressSanitizer;
  if (run_memory_cases) {
    // 64 MB of address space: the worker cannot even load its libraries (~90 MB here).
    EXPECT_EQ(run("batch " + good(1).string() + " -o " + out.string() +
                  " --formats none --memory-limit 64" + kFast),
              6);
    auto rows = read_summary(out / "summary.csv");
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_EQ(rows[0]["status"], "failed");
    EXPECT_EQ(rows[0]["error"],
              "out of memory: the worker cannot start within the memory limit (64 MB); raise "
              "--memory-limit");
    // 112 MB: it starts, and a dense scan (700,000 points; ~150 MB needed) runs out in
    // the pipeline: the worker's own "out of memory" with the limit.
    const fs::path dense = dir_ / "dense.ply";
    ASSERT_EQ(run("simulate " + std::string(BODYSKIN_SAMPLES_DIR) + "/mh_body_neutral.obj -o " +
                  dense.string() + " --seed 1 --leds 128 --step 2"),
              0);
    EXPECT_EQ(run("batch " + dense.string() + " -o " + out.string() +
                  " --formats none --memory-limit 112" + kFast),
              6);
    rows = read_summary(out / "summary.csv");
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_EQ(rows[0]["status"], "failed");
    EXPECT_NE(rows[0]["error"].find("out of memory"), std::string::npos) << rows[0]["error"];
    EXPECT_EQ(rows[0]["error"].rfind("out of memory: the worker reached ", 0), 0u)
        << rows[0]["error"];
    EXPECT_NE(rows[0]["error"].find(" MB of the 112 MB memory limit (--memory-limit)"),
              std::string::npos)
        << rows[0]["error"];
    // Issue 11, point 15: the sample scan at the default patch size runs out in the STEP
    // writer, which says so its own way: at 160 MB "STEP: std::bad_alloc", at 200 MB "the
    // STEP writer failed (status 3)" (measured here; the pipeline itself fits in both: since
    // the untangle stage's crossing checks it needs 151-155 MB of address space).
    for (int limit : {160, 200}) {
      EXPECT_EQ(run("batch " + std::string(BODYSKIN_SAMPLES_DIR) + "/neutral_scan.ply -o " +
                    out.string() + " --formats step --memory-limit " + std::to_string(limit)),
                6);
      rows = read_summary(out / "summary.csv");
      ASSERT_EQ(rows.size(), 1u);
      const std::string e = rows[0]["error"];
      EXPECT_EQ(e.rfind("out of memory: the worker reached ", 0), 0u) << limit << ": " << e;
      EXPECT_NE(e.find(" MB of the " + std::to_string(limit) + " MB memory limit"),
                std::string::npos)
          << e;
      EXPECT_NE(e.find("; the worker said: "), std::string::npos) << e;
      EXPECT_NE(e.find("STEP"), std::string::npos) << e;
    }
  }
  // At the default patch size a worker writing the four outputs takes about 4 s here;
  // with kFast's coarse patches STEP and IGES now take 1.06 s, too close to the limit.
  EXPECT_EQ(run("batch " + good(1).string() + " -o " + out.string() +
                " --formats step,igs,glb,stl --timeout 1"),
            6);
  const auto timed = read_summary(out / "summary.csv");
  ASSERT_EQ(timed.size(), 1u);
  EXPECT_EQ(timed[0].at("status"), "timeout");
  EXPECT_EQ(timed[0].at("error"), "timed out after 1 s");
  EXPECT_EQ(temp_files(out), std::vector<fs::path>{});
}

TEST_F(BatchCli, ProgressOnATerminalQuietInLogs) {
  const fs::path bad = dir_ / "bad.xyz";
  std::ofstream(bad) << "not a scan\n";
  const std::string args = "batch " + good(1).string() + " " + good(2).string() + " " +
                           bad.string() + " --formats none --jobs 1" + kFast;
  // On a terminal (a pseudo-terminal from script(1)): the status line, redrawn in place.
  const fs::path tty = dir_ / "tty.txt";
  const std::string on_tty = "script -qec '" + std::string(BODYSKIN_CLI) + " " + args + " -o " +
                             (dir_ / "a").string() + "' /dev/null >" + tty.string() + " 2>&1";
  EXPECT_NE(std::system(on_tty.c_str()), 0);  // exit 6: one scan failed
  const std::string screen = slurp(tty);
  EXPECT_NE(screen.find("\r  3/3 scans  "), std::string::npos) << screen;
  EXPECT_NE(screen.find(" scans/min  ETA "), std::string::npos) << screen;
  EXPECT_NE(screen.find("  1 failed"), std::string::npos) << screen;
  EXPECT_NE(screen.find("failed: bad: "), std::string::npos) << screen;
  // In a log: no status line, only the failure and the closing line.
  const fs::path out = dir_ / "out.txt", err = dir_ / "err.txt";
  const std::string in_log = std::string(BODYSKIN_CLI) + " " + args + " -o " +
                             (dir_ / "b").string() + " >" + out.string() + " 2>" + err.string() +
                             " </dev/null";
  const int status = std::system(in_log.c_str());
  EXPECT_EQ(WIFEXITED(status) ? WEXITSTATUS(status) : -1, 6);
  const std::string log = slurp(err);
  EXPECT_EQ(log.find('\r'), std::string::npos) << log;
  EXPECT_EQ(log.find("scans/min"), std::string::npos) << log;
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << log;
  EXPECT_EQ(log.rfind("failed: bad: ", 0), 0u) << log;
  EXPECT_NE(slurp(out).find("batch: 3 scans: 2 converted, 0 skipped (already complete), 1 failed"),
            std::string::npos)
      << slurp(out);
}

// `bodyskin ARGS`: its exit code and stderr.
std::pair<int, std::string> run_err(const std::string& args, const fs::path& err) {
  const std::string cmd =
      std::string(BODYSKIN_CLI) + " " + args + " >/dev/null 2>" + err.string() + " </dev/null";
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), slurp(err)};
}

TEST_F(BatchCli, NeverRemovesOrOverwritesAScan) {
  // Issue 11, point 1: a folder-per-subject layout whose OUTDIR is the scans' folder. The
  // check comes before any work, so the scans' bytes need not be scans.
  const fs::path d = dir_ / "d";
  fs::create_directories(d / "anna");
  fs::create_directories(d / "ben");
  std::ofstream(d / "anna" / "anna.stl") << "anna's scan";
  std::ofstream(d / "ben" / "ben.stl") << "ben's scan";
  const fs::path err = dir_ / "err.txt";
  auto [code, text] =
      run_err("batch " + (d / "anna/anna.stl").string() + " " + (d / "ben/ben.stl").string() +
                  " -o " + d.string() + " --formats stl" + kFast,
              err);
  EXPECT_EQ(code, 2) << text;
  EXPECT_NE(text.find("error: " + (d / "anna/anna.stl").string() + ": this scan is " +
                      (d / "anna/anna.stl").string() + ", which the batch would remove"),
            std::string::npos)
      << text;
  EXPECT_EQ(slurp(d / "anna" / "anna.stl"), "anna's scan");
  EXPECT_EQ(slurp(d / "ben" / "ben.stl"), "ben's scan");
  EXPECT_FALSE(fs::exists(d / "summary.csv"));
  // Through a relative path with "..", a hard link, and a symlink either way.
  const fs::path scans = dir_ / "scans";
  fs::create_directories(scans);
  std::ofstream(scans / "carl.stl") << "carl's scan";
  fs::create_directories(dir_ / "h" / "carl");
  fs::create_hard_link(scans / "carl.stl", dir_ / "h" / "carl" / "carl.stl");
  std::tie(code, text) = run_err(
      "batch " + (scans / "carl.stl").string() + " -o " + (dir_ / "h").string() + " --formats stl",
      err);
  EXPECT_EQ(code, 2) << text;
  EXPECT_NE(text.find("is the same file (a hard link or symlink) as"), std::string::npos) << text;
  fs::create_directories(dir_ / "l" / "dora");
  std::ofstream(dir_ / "l" / "dora" / "dora.obj") << "dora's scan";
  fs::create_symlink(dir_ / "l" / "dora" / "dora.obj", scans / "dora.obj");
  std::tie(code, text) = run_err("batch " + (scans / "dora.obj").string() + " -o " +
                                     (dir_ / "l" / "x" / "..").string() + " --formats obj",
                                 err);
  EXPECT_EQ(code, 2) << text;
  EXPECT_EQ(slurp(dir_ / "l" / "dora" / "dora.obj"), "dora's scan");
  // A glTF's .bin sidecar and the summaries count as outputs too.
  std::ofstream(d / "anna" / "anna.bin") << "a scan named .bin";
  std::tie(code, text) = run_err(
      "batch " + (d / "anna" / "anna.bin").string() + " -o " + d.string() + " --formats gltf", err);
  EXPECT_EQ(code, 2) << text;
  EXPECT_EQ(slurp(d / "anna" / "anna.bin"), "a scan named .bin");
}

TEST_F(BatchCli, ResumeKeysOnTheScanNotOnTimesOrOrder) {
  // Issue 11, point 3. Figures of each scan alone, for reference.
  const fs::path ref = dir_ / "ref";
  ASSERT_EQ(run("batch " + good(1).string() + " " + good(2).string() + " " + good(3).string() +
                " -o " + ref.string() + " --formats none --jobs 2" + kFast),
            0);
  std::map<std::string, std::string> area_of;  // scan file name -> area
  for (Row& r : read_summary(ref / "summary.csv")) {
    area_of[fs::path(r["scan"]).filename().string()] = r["area_m2"];
  }
  ASSERT_EQ(area_of.size(), 3u);
  // A manifest row changed from S001,g1 to S001,g2 reconverts.
  const fs::path m = dir_ / "m.csv", out = dir_ / "out";
  std::ofstream(m) << "scan,subject_id\n" << good(1).string() << ",S001\n";
  ASSERT_EQ(run("batch " + m.string() + " -o " + out.string() + " --formats none" + kFast), 0);
  std::ofstream(m) << "scan,subject_id\n" << good(2).string() << ",S001\n";
  ASSERT_EQ(run("batch " + m.string() + " -o " + out.string() + " --formats none" + kFast), 0);
  auto rows = read_summary(out / "summary.csv");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0]["scan"], good(2).string());
  EXPECT_EQ(rows[0]["area_m2"], area_of["g2.ply"]);
  // A folder where a scan that sorts first is added (with an old file time): every id's
  // figures are its own scan's.
  const fs::path f = dir_ / "folder", fout = dir_ / "fout";
  fs::create_directories(f / "b");
  fs::create_directories(f / "c");
  fs::copy_file(good(1), f / "b" / "x.ply");
  fs::copy_file(good(2), f / "c" / "x.ply");
  ASSERT_EQ(run("batch " + f.string() + " -o " + fout.string() + " --formats none" + kFast), 0);
  fs::create_directories(f / "a");
  fs::copy_file(good(3), f / "a" / "x.ply");
  fs::last_write_time(f / "a" / "x.ply", fs::file_time_type::clock::now() - std::chrono::hours(2));
  ASSERT_EQ(run("batch " + f.string() + " -o " + fout.string() + " --formats none" + kFast), 0);
  rows = read_summary(fout / "summary.csv");
  ASSERT_EQ(rows.size(), 3u);
  const std::map<std::string, std::string> source = {
      {"a", "g3.ply"}, {"b", "g1.ply"}, {"c", "g2.ply"}};
  for (Row& r : rows) {
    const std::string folder = fs::path(r["scan"]).parent_path().filename().string();
    EXPECT_EQ(r["area_m2"], area_of[source.at(folder)]) << r["subject"] << " " << r["scan"];
    const auto result = nlohmann::json::parse(slurp(fout / r["subject"] / "result.json"));
    EXPECT_EQ(result["scan"], r["scan"]) << r["subject"];
  }
  // A scan touched (a newer time, the same bytes) is not converted again.
  const auto t_result = fs::last_write_time(fout / "x" / "result.json");
  fs::last_write_time(f / "b" / "x.ply", fs::file_time_type::clock::now() + seconds(5));
  ASSERT_EQ(run("batch " + f.string() + " -o " + fout.string() + " --formats none" + kFast), 0);
  EXPECT_EQ(fs::last_write_time(fout / "x" / "result.json"), t_result);
  fs::last_write_time(f / "b" / "x.ply", fs::file_time_type::clock::now() - seconds(60));
}

TEST_F(BatchCli, AGltfWithoutItsBinIsNotComplete) {
  // Issue 11, point 4.
  const fs::path out = dir_ / "out";
  const std::string args =
      "batch " + good(1).string() + " -o " + out.string() + " --formats gltf" + kFast;
  ASSERT_EQ(run(args), 0);
  ASSERT_TRUE(fs::exists(out / "g1" / "g1.bin"));
  const auto size = fs::file_size(out / "g1" / "g1.bin");
  fs::remove(out / "g1" / "g1.bin");
  ASSERT_EQ(run(args), 0);
  ASSERT_TRUE(fs::exists(out / "g1" / "g1.bin"));
  EXPECT_EQ(fs::file_size(out / "g1" / "g1.bin"), size);
  // A truncated output is not complete either.
  fs::resize_file(out / "g1" / "g1.gltf", 10);
  ASSERT_EQ(run(args), 0);
  EXPECT_GT(fs::file_size(out / "g1" / "g1.gltf"), 10u);
}

TEST_F(BatchCli, AFolderLeavesOutAnEarlierOutdir) {
  // Issue 11, point 17: an earlier batch wrote into the folder; a batch of the folder to
  // another OUTDIR takes only the scan.
  const fs::path in = dir_ / "in";
  fs::create_directories(in);
  fs::copy_file(good(1), in / "g1.ply");
  ASSERT_EQ(
      run("batch " + in.string() + " -o " + (in / "old").string() + " --formats stl,obj" + kFast),
      0);
  ASSERT_TRUE(fs::exists(in / "old" / "g1" / "log.txt"));
  ASSERT_EQ(
      run("batch " + in.string() + " -o " + (dir_ / "new").string() + " --formats none" + kFast),
      0);
  const auto rows = read_summary(dir_ / "new" / "summary.csv");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].at("scan"), (in / "g1.ply").string());
}

TEST_F(BatchCli, AFifoIsAFailedRowNotAHang) {
  // Issue 11, point 12 (the batch's part): a FIFO named like a manifest.
  const fs::path fifo = dir_ / "x.csv", out = dir_ / "out";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // timeout(1) ends a batch that blocks (exit 124): the failure this guards against.
  const std::string cmd = "timeout 60 " + std::string(BODYSKIN_CLI) + " batch " + fifo.string() +
                          " " + good(1).string() + " -o " + out.string() + " --formats none" +
                          kFast + " >/dev/null 2>&1 </dev/null";
  const int status = std::system(cmd.c_str());
  EXPECT_EQ(WIFEXITED(status) ? WEXITSTATUS(status) : -1, 6);
  const auto rows = read_summary(out / "summary.csv");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].at("status"), "failed");
  EXPECT_EQ(rows[0].at("exit_code"), "3");
  EXPECT_NE(rows[0].at("error").find("x.csv: a FIFO, not a regular file"), std::string::npos)
      << rows[0].at("error");
  EXPECT_EQ(rows[1].at("status"), "ok");
}

TEST_F(BatchCli, UsageAndInputErrors) {
  const std::string out = (dir_ / "out").string();
  {
    const test::ScopedEnv epoch("SOURCE_DATE_EPOCH", "yesterday");  // checked before any work
    EXPECT_EQ(run("batch " + good(1).string() + " -o " + out), 2);
  }
  EXPECT_EQ(run("batch " + good(1).string() + " -o " + out + " --shard 3/2"), 2);
  EXPECT_EQ(run("batch " + good(1).string() + " -o " + out + " --formats step,pdf"), 2);
  EXPECT_EQ(run("batch " + good(1).string() + " -o " + out + " --jobs 0"), 2);
  EXPECT_EQ(run("batch " + (dir_ / "missing.ply").string() + " -o " + out), 3);
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace bodyskin::batch
