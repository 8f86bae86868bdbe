// The batch run: resume, the worker pool, result files and summaries. Under OUTDIR each
// scan gets <id>/ with its outputs (<id>.<ext>), report.json, log.txt and, written last,
// result.json (what lets a rerun skip it); <summary>.csv and .jsonl name every finished scan
// once, in input order. Nothing is left half-written under its final name. The layout,
// resume and how a kill leaves the summary: see the head of run_batch.cpp.
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "batch/job_list.h"
#include "batch/outdir_layout.h"
#include "batch/scan_key.h"
#include "batch/scan_result.h"
#include "batch/worker.h"
#include "core/result.h"

namespace bodyskin::batch {

struct BatchOptions {
  std::string outdir;
  std::size_t jobs = 1;  // workers at once
  WorkerLimits limits;
  double timeout_s = 0;  // per scan; 0: none
  bool force = false;    // convert again even when complete
  std::string program = "/proc/self/exe";
  std::vector<std::string> extra_options;   // given to every reconstruct (--tolerance ...)
  std::string summary_name = kSummaryStem;  // "summary-K-of-N" for a shard
};

// Counts so far; `elapsed_s` is since run_batch started.
struct BatchProgress {
  std::size_t done = 0, total = 0, skipped = 0, failed = 0;
  double elapsed_s = 0;
};

// Every scan with a result.json on disk: this run's, or the earlier run's for a scan this
// run was to redo but did not start (stopped first: not_run). See run_batch.cpp, "Summary".
struct BatchOutcome {
  std::vector<ScanResult> results;  // input order, as the summary
  std::size_t skipped = 0, failed = 0;
  std::size_t not_run = 0;  // results an earlier run left that this one did not redo
  int interrupted_by = 0;   // the signal (SIGINT, SIGTERM, SIGHUP) that stopped the batch
};

// Called after each finished scan (with its result) and about once a second (nullptr).
using ProgressCallback = std::function<void(const ScanResult*, const BatchProgress&)>;

// The options of a job's reconstruct command line (no paths): what the resume check compares.
std::vector<std::string> reconstruct_options(const ScanJob& job, const BatchOptions& options);
// The outputs asked for, as the worker is given them: report.json, "<id>.<ext>"...
std::vector<std::string> output_names(const ScanJob& job);
// Every file of those outputs in OUTDIR/<id>/: output_names and sidecars (a .gltf's .bin).
std::vector<std::string> output_files(const ScanJob& job);

// The result an earlier run recorded for `job` (its result.json), ok or not, when made from
// the same scan (`key`) with this run's outputs and options; at this run's index and path.
std::optional<ScanResult> previous_result(const ScanJob& job, const BatchOptions& options,
                                          const ScanKey& key);

// True (skip the scan) when `previous` (previous_result's) is ok and all its output_files
// are in OUTDIR/<id> at the sizes it recorded (file times play no part).
bool is_complete(const ScanJob& job, const BatchOptions& options, const ScanResult& previous);

// Removes the `*.tmp-<digits>...` files directly in `dir` (left by a killed writer).
void remove_temp_files(const std::string& dir, const std::string& name_prefix = "");

// Runs the jobs. Errors: kOutput when OUTDIR cannot be made or written, or another batch
// holds its lock (OUTDIR/.lock-<summary name>). Failed scans are results, not errors.
Result<BatchOutcome> run_batch(const std::vector<ScanJob>& jobs, const BatchOptions& options,
                               const ProgressCallback& on_progress);

}  // namespace bodyskin::batch
