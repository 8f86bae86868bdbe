// bodyskin batch INPUT... -o OUTDIR: many scans, one worker process per scan, resumable.
#include <sched.h>
#include <unistd.h>

#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "batch/input_guard.h"
#include "batch/job_list.h"
#include "batch/outdir_layout.h"
#include "batch/run_batch.h"
#include "cli/cli_util.h"
#include "cli/commands.h"
#include "core/limits.h"
#include "core/source_date.h"

namespace bodyskin::cli {

namespace {

struct BatchCliOptions {
  std::vector<std::string> inputs;
  std::string outdir, formats = "step,igs,glb,stl", shard;
  std::size_t jobs = 0;  // 0: one per core
  std::size_t memory_limit_mb = 0;
  double timeout_s = 0;
  bool force = false, no_draco = false, verbose = false, require_complete = false;
  AxesOptions axes;
  double patch_size_mm = 0, tolerance_mm = 0;  // 0: reconstruct's default
};

std::string duration(double s) {
  const long t = static_cast<long>(s + 0.5);
  char buf[32];
  if (t >= 3600) {
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, t / 60 % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  }
  return buf;
}

// One status line, redrawn in place on a terminal: done / total, rate of the scans converted
// in this run, ETA, failures.
void draw_progress(const batch::BatchProgress& p) {
  const std::size_t ran = p.done - p.skipped;
  const double rate = p.elapsed_s > 0 ? 60.0 * static_cast<double>(ran) / p.elapsed_s : 0;
  std::string eta = "--";
  if (ran > 0) eta = duration(static_cast<double>(p.total - p.done) / rate * 60.0);
  std::fprintf(stderr, "\r  %zu/%zu scans  %.1f scans/min  ETA %s  %zu failed  ", p.done, p.total,
               rate, eta.c_str(), p.failed);
  std::fflush(stderr);
}

// The cores this process may run on (its CPU affinity: taskset, a container's cpuset),
// else the machine's.
int usable_cores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (::sched_getaffinity(0, sizeof set, &set) == 0 && CPU_COUNT(&set) > 0) return CPU_COUNT(&set);
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

int run(BatchCliOptions o) {
  // The workers would each fail on it.
  if (auto epoch = source_date_epoch(); !epoch.ok()) return report(epoch.error());
  auto formats = batch::parse_formats(o.formats, ',');
  if (!formats.ok()) return report(formats.error());
  batch::Shard shard;
  batch::BatchOptions bo;
  bo.outdir = o.outdir;
  if (!o.shard.empty()) {
    auto s = batch::parse_shard(o.shard);
    if (!s.ok()) return report(s.error());
    shard = *s;
    bo.summary_name = std::string(batch::kSummaryStem) + "-" + std::to_string(shard.k) + "-of-" +
                      std::to_string(shard.n);
  }
  batch::ScanSettings defaults;
  defaults.units = o.axes.units;
  defaults.up = o.axes.up;
  defaults.formats = *formats;
  if (o.patch_size_mm > 0) defaults.patch_size_mm = o.patch_size_mm;
  auto all = batch::expand_inputs(o.inputs, defaults, o.outdir);
  if (!all.ok()) return report(all.error());
  if (all->empty()) return report(input_error("no scans in the inputs"));
  const std::vector<batch::ScanJob> jobs = batch::select_shard(*all, shard);
  if (Status s = batch::check_scans_are_not_outputs(*all, jobs, bo); !s.ok()) {
    return report(s.error());
  }

  bo.jobs = o.jobs > 0 ? o.jobs : usable_cores();
  bo.limits.memory_mb = o.memory_limit_mb;
  bo.timeout_s = o.timeout_s;
  bo.force = o.force;
  if (o.tolerance_mm > 0) {
    bo.extra_options.insert(bo.extra_options.end(),
                            {"--tolerance", nlohmann::json(o.tolerance_mm).dump()});
  }
  if (o.no_draco) bo.extra_options.push_back("--no-draco");
  if (o.require_complete) bo.extra_options.push_back("--require-complete");

  const bool terminal = stderr_is_terminal();
  auto outcome =
      batch::run_batch(jobs, bo, [&](const batch::ScanResult* r, const batch::BatchProgress& p) {
        if (r && !r->ok()) {
          if (terminal) std::fputc('\r', stderr);
          std::fprintf(stderr, "%s: %s: %s\n", r->status.c_str(), r->id.c_str(), r->error.c_str());
        } else if (r && o.verbose) {
          if (terminal) std::fputc('\r', stderr);
          std::fprintf(stderr, "ok: %s: %.0f ms\n", r->id.c_str(), r->wall_ms);
        }
        if (terminal) draw_progress(p);
      });
  if (terminal) std::fputc('\n', stderr);
  if (!outcome.ok()) return report(outcome.error());
  const std::string summary = o.outdir + "/" + bo.summary_name + ".csv";
  std::printf("batch: %zu scans: %zu converted, %zu skipped (already complete), %zu failed -> %s\n",
              jobs.size(),
              outcome->results.size() - outcome->failed - outcome->skipped - outcome->not_run,
              outcome->skipped, outcome->failed, summary.c_str());
  if (outcome->interrupted_by != 0) {
    std::fprintf(stderr,
                 "error: batch stopped by signal %d; the summary names the finished scans, "
                 "rerun the same command to go on\n",
                 outcome->interrupted_by);
    return 128 + outcome->interrupted_by;
  }
  return outcome->failed > 0 ? static_cast<int>(ExitCode::kScansFailed) : 0;
}

}  // namespace

Runner add_batch_command(CLI::App& app) {
  auto o = std::make_shared<BatchCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "batch", "Convert many scans, one worker process each; resumable (see docs/BATCH.md)");
  cmd->add_option("INPUT", o->inputs,
                  "Scan files, folders (searched recursively) or manifest CSVs "
                  "(scan,subject_id,units,up,patch_size,min_intensity,formats)")
      ->required();
  cmd->add_option("-o,--output", o->outdir, "Output folder: OUTDIR/<id>/ per scan, summaries")
      ->required();
  cmd->add_option("--formats", o->formats,
                  "Outputs per scan, comma-separated: step, igs, glb, gltf, stl, obj, or none "
                  "(report only)")
      ->capture_default_str();
  cmd->add_option("-j,--jobs", o->jobs,
                  "Scans at once (default: the cores this process may run on)")
      ->check(CLI::Range(1, 1024));
  cmd->add_option("--shard", o->shard,
                  "Convert only shard K of N (K/N): scans K, K+N, K+2N, ... of the input list; "
                  "summary-K-of-N.csv");
  cmd->add_flag("--force", o->force, "Convert again scans whose outputs are complete");
  cmd->add_option("--memory-limit", o->memory_limit_mb,
                  "Address-space limit of each worker, MB: a scan beyond it fails, the batch "
                  "goes on")
      ->check(CLI::Range(64, 1 << 20));
  cmd->add_option("--timeout", o->timeout_s, "Seconds a scan may take before it is killed")
      ->check(finite_number())
      ->check(CLI::Range(1.0, 1e6));
  add_axes_options(*cmd, o->axes);
  cmd->add_option("--patch-size", o->patch_size_mm,
                  "Target patch edge length, mm (default: reconstruct's)")
      ->check(finite_number())
      ->check(CLI::Range(kMinPatchSizeMm, kMaxPatchSizeMm));
  cmd->add_option("--tolerance", o->tolerance_mm,
                  "Chordal tolerance of the glTF/STL/OBJ tessellation, mm (default: "
                  "reconstruct's)")
      ->check(finite_number())
      ->check(CLI::Range(kMinToleranceMm, kMaxToleranceMm));
  cmd->add_flag("--no-draco", o->no_draco, "glTF: write plain, uncompressed buffers");
  cmd->add_flag("--require-complete", o->require_complete,
                "A scan missing a large region (see reconstruct --require-complete) fails");
  cmd->add_flag("-v,--verbose", o->verbose, "A line per converted scan, not only per failure");
  return [o] { return run(*o); };
}

}  // namespace bodyskin::cli
