// The batch run: resume, the worker pool, result files and summaries.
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

// The summary names every scan with a result on disk (its result.json): written by this
// run, or, for a scan this run was to convert again but did not start (it was stopped),
// the earlier run's. A scan leaves the summary when its worker starts (before its old
// files are removed) and comes back when its result is written (just after), so a kill at
// any moment leaves the summary naming those scans, less at most the --jobs in flight.
struct BatchOutcome {
  std::vector<ScanResult> results;  // input order, as the summary
  std::size_t skipped = 0, failed = 0;
  std::size_t not_run = 0;  // results an earlier run left that this one did not redo
  int interrupted_by = 0;   // the signal (SIGINT, SIGTERM, SIGHUP) that stopped the batch
};

// Called after each finished scan (with its result) and about once a second (nullptr).
using ProgressCallback = std::function<void(const ScanResult*, const BatchProgress&)>;

// The reconstruct command line of a job (argv[0] is options.program) and the part of it
// that the resume check compares (no paths).
std::vector<std::string> reconstruct_options(const ScanJob& job, const BatchOptions& options);
// The outputs asked for, as the worker is given them: report.json, "<id>.<ext>"...
std::vector<std::string> output_names(const ScanJob& job);
// Every file those outputs consist of in OUTDIR/<id>/: output_names and their sidecars
// (a .gltf's .bin).
std::vector<std::string> output_files(const ScanJob& job);

// The result an earlier run recorded for `job` (its result.json), ok or not, when it was
// made from the same scan (`key`: path, size, hash) with this run's outputs and options;
// at this run's index and scan path.
std::optional<ScanResult> previous_result(const ScanJob& job, const BatchOptions& options,
                                          const ScanKey& key);

// True when `previous` (previous_result's) is an ok conversion whose files in OUTDIR/<id>
// (output_files, sidecars included) are all present at the sizes it recorded: the scan is
// skipped. File times play no part.
bool is_complete(const ScanJob& job, const BatchOptions& options, const ScanResult& previous);

// Removes the `*.tmp-<digits>...` files directly in `dir` (left by a killed writer).
void remove_temp_files(const std::string& dir, const std::string& name_prefix = "");

// Runs the jobs. Errors: kOutput when OUTDIR cannot be made or written, or another batch
// holds its lock (OUTDIR/.lock-<summary name>). Failed scans are results, not errors.
Result<BatchOutcome> run_batch(const std::vector<ScanJob>& jobs, const BatchOptions& options,
                               const ProgressCallback& on_progress);

}  // namespace bodyskin::batch
