// Small helpers shared by the subcommands: error printing, progress, axes options.
#pragma once

#include <CLI/CLI.hpp>
#include <chrono>
#include <string>

#include "core/axes.h"
#include "core/result.h"
#include "report/report_figures.h"  // kMm2PerM2, kMm3PerM3

namespace bodyskin::cli {

// Prints "error: <message>" on stderr and returns the error's exit code.
int report(const Error& e);

// --units and --up, validated by CLI11 (a bad value is a usage error, exit 2).
struct AxesOptions {
  std::string units = "auto";
  std::string up = "auto";
  Units parsed_units() const { return *parse_units(units); }
  UpAxis parsed_up() const { return *parse_up_axis(up); }
};
void add_axes_options(CLI::App& cmd, AxesOptions& opts);

// Every floating-point option takes this check (with its CLI11 Range, if any): NaN and
// infinities are usage errors (exit 2). CLI11's Range lets NaN through, since every
// comparison with NaN is false, and an option without a range takes "inf" as a value;
// either reaches the pipeline as a size or count (--slice nan crashed, --tolerance nan
// allocated without end). A text that is no number is left to CLI11's own conversion.
CLI::Validator finite_number();

// Stage progress on stderr, only when stderr is a terminal or --verbose is given:
// "[simulate] reading mesh ... 12 ms".
class Progress {
 public:
  explicit Progress(bool enabled) : enabled_(enabled) {}
  void begin(const std::string& stage);
  void end();

 private:
  bool enabled_;
  std::string stage_;
  std::chrono::steady_clock::time_point t0_;
};

bool stderr_is_terminal();

}  // namespace bodyskin::cli
