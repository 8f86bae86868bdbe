// bodyskin: whole-body scan -> watertight bicubic B-spline surface, measured.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "cli/cli_util.h"
#include "cli/commands.h"

namespace {

constexpr const char* kFooter = R"(Exit codes:
  0  success
  1  internal error (a bug: please report it with the input)
  2  usage error: unknown option or bad value
  3  input error: a file missing, unreadable or malformed (the message names file and line or byte offset)
  4  output error: an output file could not be written (nothing is left behind)
  5  reconstruction error: the scan is not a body the pipeline can model (the message names the stage)
  6  batch: some scans failed (each is in OUTDIR/summary.csv with its error); the others were converted
  128+N  reconstruct, simulate: stopped by signal N (130 Ctrl-C, 143 SIGTERM, 129 SIGHUP); the
     temporary files are removed and no output is changed

All outputs of a run are put in place together at the end, or none is: a run that fails
after the work began leaves only its --report (with the error and the figures up to the stage
that failed) and the --debug-dir files of the stages that ran. An output may not be the input
(same path, hard link or symlink). Float options refuse nan and inf. In JSON, bytes
of a file name that are not UTF-8 are written as the text \xHH and a backslash as two.

Internal units are millimetres, Z up. Inputs give --units mm|cm|m|auto and --up z|y|auto;
auto decides from the body's extent (a standing adult is 0.5-2.5 m tall) and says what it decided.)";

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bodyskin: whole-body 3D scan to a watertight surface of bicubic B-spline patches"};
  app.name("bodyskin");
  app.footer(kFooter);
  app.set_version_flag("--version", "bodyskin " BODYSKIN_VERSION);
  app.require_subcommand(1);

  const auto run_info = bodyskin::cli::add_info_command(app);
  const auto run_simulate = bodyskin::cli::add_simulate_command(app);
  const auto run_reconstruct = bodyskin::cli::add_reconstruct_command(app);
  const auto run_batch = bodyskin::cli::add_batch_command(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "error: %s (see bodyskin --help)\n", e.what());
    return static_cast<int>(bodyskin::ExitCode::kUsage);
  }

  try {
    if (app.got_subcommand("info")) return run_info();
    if (app.got_subcommand("simulate")) return run_simulate();
    if (app.got_subcommand("reconstruct")) return run_reconstruct();
    if (app.got_subcommand("batch")) return run_batch();
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "error: out of memory\n");
    return static_cast<int>(bodyskin::ExitCode::kInternal);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: internal: %s\n", e.what());
    return static_cast<int>(bodyskin::ExitCode::kInternal);
  }
  return static_cast<int>(bodyskin::ExitCode::kUsage);
}
