#include "batch/run_batch.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <thread>

#include "batch/outdir_layout.h"
#include "core/atomic_file.h"
#include "core/json_text.h"
#include "exporters/output_files.h"

// How run_batch.h's batch run keeps OUTDIR (the contracts are in the header).
//
// Files under OUTDIR (DESIGN.md, "Errors": nothing is ever left half-written under its final
// name; a `*.tmp-*` file left by a kill -9 is removed by the next run):
//   <id>/<id>.<ext>    the outputs, written by the worker (temporary name + rename)
//   <id>/report.json   the worker's report
//   <id>/log.txt       the worker's stdout and stderr
//   <id>/result.json   written last: status, error, figures, options, the scan's key
//                      (path, size, hash) and the size of every output file. Status ok,
//                      the same key, options and outputs, and every file there at its size
//                      is what makes a rerun skip the scan.
//   <summary>.csv, <summary>.jsonl   rewritten (temporary name + rename) after every finished
//                      scan from the results held in memory, in input order: at any moment
//                      they name every finished scan exactly once.
//
// Summary. It names every scan with a result on disk (its result.json): written by this
// run, or, for a scan this run was to convert again but did not start (it was stopped),
// the earlier run's. A scan leaves the summary when its worker starts (before its old
// files are removed) and comes back when its result is written (just after), so a kill at
// any moment leaves the summary naming those scans, less at most the --jobs in flight.

namespace bodyskin::batch {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

constexpr const char* kReport = kReportName;
constexpr const char* kResult = kResultName;
constexpr const char* kLog = kLogName;
// How often the pool looks for finished workers: small against a scan (0.2 s and more).
constexpr auto kPollInterval = std::chrono::milliseconds(10);

volatile std::sig_atomic_t g_stop_signal = 0;
void on_stop_signal(int sig) { g_stop_signal = sig; }

// SIGINT, SIGTERM (Slurm's time limit, kill) and SIGHUP stop the batch cleanly: workers are
// ended, their temporary files removed, the summary written. Restored on destruction.
class StopSignals {
 public:
  StopSignals() {
    g_stop_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    for (std::size_t i = 0; i < kSignals.size(); ++i) sigaction(kSignals[i], &sa, &old_[i]);
  }
  ~StopSignals() {
    for (std::size_t i = 0; i < kSignals.size(); ++i) sigaction(kSignals[i], &old_[i], nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  static constexpr std::array<int, 3> kSignals = {SIGINT, SIGTERM, SIGHUP};
  std::array<struct sigaction, 3> old_{};
};

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

Status write_atomic(const std::string& path, const std::string& text) {
  auto f = AtomicOutput::create(path);
  BODYSKIN_TRY(f);
  f->write(text);
  return f->commit();
}

struct Running {
  const ScanJob* job = nullptr;
  std::string dir, log_tmp;
  Clock::time_point start;
  bool timed_out = false;
  std::size_t peak_mb = 0;  // the largest address space seen (VmPeak), for out-of-memory
};

class Pool {
 public:
  Pool(const BatchOptions& o, const ProgressCallback& cb) : o_(o), on_progress_(cb) {}

  Result<BatchOutcome> run(const std::vector<ScanJob>& jobs);

 private:
  Status start(const ScanJob& job);
  void watch_memory();
  ScanResult finish(const Running& w, int wait_status);
  Status write_summaries();
  void stop_all();
  void report_progress(const ScanResult* r);

  const BatchOptions& o_;
  const ProgressCallback& on_progress_;
  std::map<std::size_t, ScanResult> results_;    // by input index
  std::map<std::size_t, Result<ScanKey>> keys_;  // by input index: the scans as read now
  std::set<std::size_t> provisional_;            // results_ an earlier run left, to be redone here
  std::map<pid_t, Running> running_;
  BatchProgress progress_;
  Clock::time_point t0_ = Clock::now();
  unsigned log_counter_ = 0;
};

Status Pool::start(const ScanJob& job) {
  Running w;
  w.job = &job;
  w.dir = (fs::path(o_.outdir) / job.id).string();
  std::error_code ec;
  fs::create_directories(w.dir, ec);
  if (ec) return output_error("cannot create " + w.dir + ": " + ec.message());
  // The old result goes first, out of the summary and then off the disk: until the new
  // one is written, the scan is unfinished.
  provisional_.erase(job.index);
  if (results_.erase(job.index) > 0) BODYSKIN_RETURN_IF_ERROR(write_summaries());
  fs::remove(fs::path(w.dir) / kResult, ec);
  for (const std::string& name : output_files(job)) fs::remove(fs::path(w.dir) / name, ec);
  fs::remove(fs::path(w.dir) / kLog, ec);
  remove_temp_files(w.dir);
  // A scan that cannot be read as a regular file (missing, a FIFO) fails here, before a
  // worker could block on it.
  if (const auto& key = keys_.at(job.index); !key.ok()) return key.error();
  w.log_tmp = (fs::path(w.dir) / kLog).string() + ".tmp-" + std::to_string(::getpid()) + "-" +
              std::to_string(log_counter_++);
  std::vector<std::string> argv = {o_.program, "reconstruct", job.scan, "--report",
                                   (fs::path(w.dir) / kReport).string()};
  for (const std::string& name : output_names(job)) {
    if (name != kReport) argv.insert(argv.end(), {"-o", (fs::path(w.dir) / name).string()});
  }
  for (const std::string& opt : reconstruct_options(job, o_)) argv.push_back(opt);
  w.start = Clock::now();
  auto pid = spawn_worker(argv, w.log_tmp, o_.limits);
  BODYSKIN_TRY(pid);
  running_.emplace(*pid, std::move(w));
  return ok_status();
}

namespace {

// The dynamic loader's words when the address-space limit leaves no room for a library.
bool could_not_load(const std::string& log_path) {
  std::ifstream in(log_path);
  for (std::string line; std::getline(in, line);) {
    if (line.find("failed to map segment") != std::string::npos ||
        line.find("annot allocate memory") != std::string::npos)
      return true;
  }
  return false;
}

// What a worker's log says when an allocation failed: the C++ runtime's, OpenCASCADE's
// (Standard_OutOfMemory) and the C library's words, the pipeline's own "out of memory".
bool log_says_out_of_memory(const std::string& log_path) {
  static const char* const kWords[] = {"bad_alloc", "out of memory", "Out of memory", "OutOfMemory",
                                       "annot allocate memory"};
  std::ifstream in(log_path);
  for (std::string line; std::getline(in, line);) {
    for (const char* w : kWords) {
      if (line.find(w) != std::string::npos) return true;
    }
  }
  return false;
}

// A failed allocation of n bytes leaves the address space below the limit by less than n,
// and the sampled peak misses it, so a worker that fails with its peak within this fraction
// of the limit is taken to have run out: the STEP writer that fails at a 200 MB limit
// ("status 3", no word of memory) had reached 198 MB (WorkerLimitsAreRecordedFailures).
// A worker failing for another reason that close to the limit is reported as out of memory
// too, with its own error after it.
constexpr double kNearLimitFraction = 0.9;

// VmPeak of a running process in MB (its largest address space so far), 0 when unknown.
std::size_t vm_peak_mb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("VmPeak:", 0) == 0) return std::strtoull(line.c_str() + 7, nullptr, 10) >> 10;
  }
  return 0;
}

}  // namespace

ScanResult Pool::finish(const Running& w, int wait_status) {
  const ScanJob& job = *w.job;
  ScanResult r;
  r.index = job.index;
  r.id = job.id;
  r.scan = job.scan;
  r.wall_ms = ms_since(w.start);
  r.outputs = output_names(job);
  r.options = reconstruct_options(job, o_);
  r.key = *keys_.at(job.index);
  const std::string log = (fs::path(w.dir) / kLog).string();
  std::error_code ec;
  fs::rename(w.log_tmp, log, ec);
  const WorkerExit ex = decode_wait_status(wait_status);
  r.exit_code = ex.signaled ? 128 + ex.code : ex.code;
  if (w.timed_out) {
    r.status = "timeout";
    r.error = "timed out after " + std::to_string(static_cast<long>(o_.timeout_s)) + " s";
  } else if (ex.signaled) {
    r.status = "crashed";
    r.error = "crashed (signal " + std::to_string(ex.code) + ", " + strsignal(ex.code) + ")";
    if (ex.code == SIGKILL) {
      r.error += ": killed from outside (the kernel's out-of-memory killer, a user, a scheduler)";
    }
  } else if (ex.code != 0) {
    r.status = "failed";
    r.error = last_error_line(log);
    const std::size_t limit_mb = o_.limits.memory_mb;
    const std::string limit = std::to_string(limit_mb) + " MB";
    const bool near_limit = limit_mb > 0 && static_cast<double>(w.peak_mb) >=
                                                kNearLimitFraction * static_cast<double>(limit_mb);
    if (r.error.empty() && limit_mb > 0 && could_not_load(log)) {
      r.error = "out of memory: the worker cannot start within the memory limit (" + limit +
                "); raise --memory-limit";
    } else if (limit_mb > 0 && (near_limit || log_says_out_of_memory(log))) {
      // Whichever stage ran out says it its own way ("STEP writer failed (status 3)",
      // "std::bad_alloc"): the cause goes first, the stage's words after it.
      const bool said_so = r.error.find("out of memory") != std::string::npos;
      r.error = "out of memory: the worker reached " + std::to_string(w.peak_mb) + " MB of the " +
                limit + " memory limit (--memory-limit)" +
                (r.error.empty() || said_so ? "" : "; the worker said: " + r.error);
    }
    if (r.error.empty()) r.error = "exit code " + std::to_string(ex.code);
    // The worker's report of a failed run (cmd_reconstruct.cpp) names the stage.
    std::ifstream in(fs::path(w.dir) / kReport);
    take_failure_figures(nlohmann::json::parse(in, nullptr, false), r);
  } else {
    r.status = "ok";
    std::ifstream in(fs::path(w.dir) / kReport);
    const nlohmann::json report = nlohmann::json::parse(in, nullptr, false);
    if (Status s = take_report_figures(report, r); !s.ok()) {
      r.status = "failed";
      r.error = "the worker's report is unreadable: " + s.error().message;
    }
    for (const std::string& name : output_files(job)) {
      const auto size = fs::file_size(fs::path(w.dir) / name, ec);
      if (r.ok() && ec) {
        r.status = "failed";
        r.error = "the worker left no " + name;
      }
      if (!ec) r.files[name] = size;
    }
  }
  // A worker that died mid-write leaves its temporary files.
  if (!r.ok()) remove_temp_files(w.dir);
  return r;
}

Status Pool::write_summaries() {
  std::vector<const ScanResult*> rows;
  for (const auto& [index, r] : results_) rows.push_back(&r);
  const fs::path base = fs::path(o_.outdir) / o_.summary_name;
  BODYSKIN_RETURN_IF_ERROR(write_atomic(base.string() + ".jsonl", summary_jsonl(rows)));
  return write_atomic(base.string() + ".csv", summary_csv(rows));
}

void Pool::stop_all() {
  for (const auto& [pid, w] : running_) ::kill(pid, SIGKILL);
  for (const auto& [pid, w] : running_) {
    int status = 0;
    ::waitpid(pid, &status, 0);
    std::error_code ec;
    fs::remove(w.log_tmp, ec);
    remove_temp_files(w.dir);
  }
  running_.clear();
}

void Pool::watch_memory() {
  if (o_.limits.memory_mb == 0) return;
  for (auto& [pid, w] : running_) w.peak_mb = std::max(w.peak_mb, vm_peak_mb(pid));
}

void Pool::report_progress(const ScanResult* r) {
  progress_.elapsed_s = ms_since(t0_) / 1000;
  if (on_progress_) on_progress_(r, progress_);
}

Result<BatchOutcome> Pool::run(const std::vector<ScanJob>& jobs) {
  progress_.total = jobs.size();
  std::vector<const ScanJob*> pending;
  for (const ScanJob& job : jobs) {
    const auto& key = keys_.emplace(job.index, scan_key(job.scan)).first->second;
    std::optional<ScanResult> before =
        key.ok() ? previous_result(job, o_, *key) : previous_result(job, o_, ScanKey{});
    if (!o_.force && before && is_complete(job, o_, *before)) {
      remove_temp_files((fs::path(o_.outdir) / job.id).string());
      results_.emplace(job.index, std::move(*before));
      ++progress_.skipped;
      ++progress_.done;
    } else {
      // A result.json that is not this scan's (another scan, other options) leaves the disk
      // now, so that the summary names every result.json on disk, and only those.
      if (!before) {
        std::error_code ec;
        fs::remove(fs::path(o_.outdir) / job.id / kResult, ec);
      }
      pending.push_back(&job);
      // Converted again (it failed, its scan changed, or --force): until it starts, the
      // summary names it with the result an earlier run left, so that the summary always
      // names every scan whose result.json is on disk, and only those.
      if (before) {
        results_.emplace(job.index, std::move(*before));
        provisional_.insert(job.index);
      }
    }
  }
  BODYSKIN_RETURN_IF_ERROR(write_summaries());
  StopSignals signals;
  std::size_t next = 0;
  auto last_tick = Clock::now();
  while (next < pending.size() || !running_.empty()) {
    if (g_stop_signal != 0) {
      stop_all();
      break;
    }
    while (running_.size() < o_.jobs && next < pending.size()) {
      const ScanJob& job = *pending[next++];
      if (Status s = start(job); !s.ok()) {
        if (s.error().code == ExitCode::kOutput) {
          stop_all();
          return s.error();
        }
        ScanResult r;
        r.index = job.index;
        r.id = job.id;
        r.scan = job.scan;
        r.status = "failed";
        r.error = s.error().message;
        r.exit_code = static_cast<int>(s.error().code);
        if (s.error().code == ExitCode::kInput) r.stage = "read";  // not a regular file
        ++progress_.failed;
        ++progress_.done;
        // Recorded like a worker's failure: result.json, then the summary.
        BODYSKIN_RETURN_IF_ERROR(write_atomic((fs::path(o_.outdir) / job.id / kResult).string(),
                                              dump_json(to_json(r), 2) + "\n"));
        results_[job.index] = r;
        BODYSKIN_RETURN_IF_ERROR(write_summaries());
        report_progress(&results_[job.index]);
      }
    }
    watch_memory();
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, WNOHANG);
    if (pid > 0 && running_.count(pid)) {
      const Running w = running_.at(pid);
      running_.erase(pid);
      // A worker killed by the same Ctrl-C or SIGTERM that stops the batch is unfinished,
      // not crashed.
      if (g_stop_signal != 0 && WIFSIGNALED(status)) {
        std::error_code ec;
        fs::remove(w.log_tmp, ec);
        remove_temp_files(w.dir);
        continue;
      }
      ScanResult r = finish(w, status);
      BODYSKIN_RETURN_IF_ERROR(
          write_atomic((fs::path(w.dir) / kResult).string(), dump_json(to_json(r), 2) + "\n"));
      if (!r.ok()) ++progress_.failed;
      ++progress_.done;
      const std::size_t index = r.index;
      results_[index] = std::move(r);
      BODYSKIN_RETURN_IF_ERROR(write_summaries());
      report_progress(&results_[index]);
      continue;
    }
    for (auto& [wpid, w] : running_) {
      if (o_.timeout_s > 0 && !w.timed_out && ms_since(w.start) > o_.timeout_s * 1000) {
        w.timed_out = true;
        ::kill(wpid, SIGKILL);
      }
    }
    if (Clock::now() - last_tick > std::chrono::seconds(1)) {
      last_tick = Clock::now();
      report_progress(nullptr);
    }
    std::this_thread::sleep_for(kPollInterval);
  }
  BatchOutcome out;
  for (auto& [index, r] : results_) {
    if (provisional_.count(index)) {
      ++out.not_run;
    } else if (!r.ok()) {
      ++out.failed;
    }
    out.results.push_back(std::move(r));
  }
  out.skipped = progress_.skipped;
  out.interrupted_by = g_stop_signal;
  return out;
}

}  // namespace

std::vector<std::string> output_names(const ScanJob& job) {
  std::vector<std::string> names = {kReport};
  for (const std::string& ext : job.settings.formats) names.push_back(job.id + "." + ext);
  return names;
}

std::vector<std::string> output_files(const ScanJob& job) {
  std::vector<std::string> files;
  for (const std::string& name : output_names(job)) {
    for (const std::string& f : files_of_output(name)) files.push_back(f);
  }
  return files;
}

bool is_temp_name(const std::string& name) {
  const auto at = name.find(".tmp-");
  return at != std::string::npos && at + 5 < name.size() &&
         std::isdigit(static_cast<unsigned char>(name[at + 5]));
}

std::vector<std::string> reconstruct_options(const ScanJob& job, const BatchOptions& options) {
  const auto number = [](double v) { return nlohmann::json(v).dump(); };
  std::vector<std::string> opts = {"--units", job.settings.units, "--up", job.settings.up};
  if (job.settings.patch_size_mm) {
    opts.insert(opts.end(), {"--patch-size", number(*job.settings.patch_size_mm)});
  }
  if (job.settings.min_intensity) {
    opts.insert(opts.end(), {"--min-intensity", number(*job.settings.min_intensity)});
  }
  opts.insert(opts.end(), options.extra_options.begin(), options.extra_options.end());
  return opts;
}

std::optional<ScanResult> previous_result(const ScanJob& job, const BatchOptions& options,
                                          const ScanKey& key) {
  std::ifstream in(fs::path(options.outdir) / job.id / kResult);
  if (!in) return std::nullopt;
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  auto r = scan_result_from_json(j);
  // Another scan's result (the id moved to another scan: a manifest row changed, a file
  // sorted in before it), the same scan changed, or other options: not this job's.
  if (!r.ok() || r->key.hash.empty() || !(r->key == key) || r->outputs != output_names(job) ||
      r->options != reconstruct_options(job, options)) {
    return std::nullopt;
  }
  // The scan's place in this run's list: an earlier run may have had other inputs.
  r->index = job.index;
  r->scan = job.scan;
  return std::move(*r);
}

bool is_complete(const ScanJob& job, const BatchOptions& options, const ScanResult& previous) {
  if (!previous.ok()) return false;
  const fs::path dir = fs::path(options.outdir) / job.id;
  for (const std::string& name : output_files(job)) {
    const auto it = previous.files.find(name);
    std::error_code ec;
    const auto size = fs::file_size(dir / name, ec);
    if (it == previous.files.end() || ec || size != it->second) return false;
  }
  return true;
}

void remove_temp_files(const std::string& dir, const std::string& name_prefix) {
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(name_prefix, 0) == 0 && is_temp_name(name)) fs::remove(it->path(), ec);
  }
}

Result<BatchOutcome> run_batch(const std::vector<ScanJob>& jobs, const BatchOptions& options,
                               const ProgressCallback& on_progress) {
  std::error_code ec;
  fs::create_directories(options.outdir, ec);
  if (ec) return output_error("cannot create " + options.outdir + ": " + ec.message());
  // Two batches on one OUTDIR and shard would remove each other's temporary files.
  const std::string lock_path =
      (fs::path(options.outdir) / (".lock-" + options.summary_name)).string();
  const int lock_fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_fd < 0) {
    return output_error("cannot create " + lock_path + ": " + std::strerror(errno));
  }
  if (::flock(lock_fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(lock_fd);
    return output_error(options.outdir + " is in use by another bodyskin batch (" + lock_path +
                        " is locked)");
  }
  remove_temp_files(options.outdir, options.summary_name + ".");
  Pool pool(options, on_progress);
  auto out = pool.run(jobs);
  ::close(lock_fd);
  return out;
}

}  // namespace bodyskin::batch
