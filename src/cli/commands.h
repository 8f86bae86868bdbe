// The bodyskin subcommands. Each registers its options on the CLI11 app and, when
// chosen, runs and returns the process exit code (core/result.h, ExitCode).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace bodyskin::cli {

using Runner = std::function<int()>;

// `bodyskin info SCAN`: points, bounds, detected units and up axis, intensity.
Runner add_info_command(CLI::App& app);

// `bodyskin simulate MESH -o SCAN.ply`: the virtual body-line scanner.
Runner add_simulate_command(CLI::App& app);

// `bodyskin reconstruct SCAN --report REPORT.json`: the whole pipeline.
Runner add_reconstruct_command(CLI::App& app);

// `bodyskin batch INPUT... -o OUTDIR`: many scans, one worker process each (docs/BATCH.md).
Runner add_batch_command(CLI::App& app);

}  // namespace bodyskin::cli
