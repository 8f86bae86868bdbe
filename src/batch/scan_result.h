// The outcome of one scan of a batch, as stored in OUTDIR/<id>/result.json, and the batch
// summaries (summary.csv, summary.jsonl) made from those outcomes.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "batch/scan_key.h"
#include "core/result.h"
#include "core/segments.h"
#include "report/report_figures.h"

namespace bodyskin::batch {

// Status of a scan: "ok"; "failed" (the worker exited non-zero: bad input, not a body, out
// of memory...); "crashed" (the worker was killed by a signal); "timeout" (--timeout).
struct ScanResult {
  std::size_t index = 0;  // position in the whole input list
  std::string id, scan, status, error;
  int exit_code = 0;  // the worker's exit code, or 128 + signal
  // The stage that failed, from the worker's report (its `error.stage`: read, axes, clean,
  // segment, grid, join, patch, write), or "read" when the batch could not read the scan;
  // "" when ok, or when no report says (a crash, a timeout).
  std::string stage;
  SurfaceFigures figures;             // the report's, when status is "ok"
  std::vector<std::string> warnings;  // the report's (plausibility, coverage)
  // Not deterministic: left out when runs are compared.
  double wall_ms = 0;                                    // the worker's wall time
  nlohmann::json timings_ms = nlohmann::json::object();  // the report's stage timings
  // What the scan was converted with: the resume check compares them with the rerun's.
  std::vector<std::string> outputs;  // file names in OUTDIR/<id>/, report.json first
  std::vector<std::string> options;  // reconstruct options other than paths
  ScanKey key;                       // the scan as it was read (path, size, hash)
  // Every file the outputs consist of (sidecars included) and its size when written.
  std::map<std::string, std::uintmax_t> files;

  bool ok() const { return status == "ok"; }
};

nlohmann::json to_json(const ScanResult& r);
Result<ScanResult> scan_result_from_json(const nlohmann::json& j);

// Copies the figures of a reconstruct report (its JSON) into `r`; kInput when one is missing.
Status take_report_figures(const nlohmann::json& report, ScanResult& r);

// From a failed run's report (its JSON, or anything else: then nothing is taken): the
// stage that failed and the timings of the stages that ran.
void take_failure_figures(const nlohmann::json& report, ScanResult& r);

// The summaries, one row per result in the order given (callers pass input order).
// CSV: header + rows; "index" is the first column and the first key of every JSONL object,
// so shards' summaries merge by a numeric sort on it. Numbers are the shortest text that
// reads back to the same double, so equal figures give equal bytes.
std::string summary_csv(const std::vector<const ScanResult*>& results);
std::string summary_jsonl(const std::vector<const ScanResult*>& results);

// The CSV columns and JSONL keys that carry timings, for comparisons that leave them out.
inline constexpr std::array<const char*, 2> kTimingColumns = {"wall_ms", "reconstruct_ms"};

}  // namespace bodyskin::batch
