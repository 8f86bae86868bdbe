// The report of `bodyskin reconstruct --report` (README, "Report"): one JSON object of the
// run's figures, as far as the run got, written here and nowhere else; its keys and types
// are report.schema.json's (tests/report validates what this writes against it, and the
// workbench's tests their fixtures). report_figures.h reads the figures back.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/result.h"
#include "measure/measure.h"
#include "reconstruct/reconstruct.h"
#include "report/report_figures.h"

namespace bodyskin {

// What the report says beside the run's own figures.
struct ReportContext {
  std::string scan;                               // the scan's path as given
  std::vector<std::string> outputs;               // the -o paths
  std::optional<std::vector<std::string>> views;  // --views: the pictures' paths
  double patch_size_mm = 0;
  bool untangle_enabled = false;  // the untangle stage may smooth
};

// The figures of every stage `run` ran, as far as it got: all of them when it succeeded
// (the success path adds the plausibility `warnings` and `height_m`, and report_selection);
// a failed run's report is these and report_error's. `run` is null when the scan was not
// read. `warnings` is [] and `timings_ms` {} until set.
nlohmann::json report_json(const ReportContext& context, const ReconstructRun* run);

// `selection`: the part written with --patches, its patch count and area, per segment too.
void report_selection(const std::vector<int>& patches, const SurfaceMeasures& part,
                      nlohmann::json& report);

// A failed run: `error` {stage, message, exit_code}; `outputs` (and `views`) [], since none
// was written.
void report_error(const std::string& stage, const Error& error, nlohmann::json& report);

// Written as one atomic file (core/atomic_file.h), two-space indented.
Status write_report(const std::string& path, const nlohmann::json& report);

}  // namespace bodyskin
