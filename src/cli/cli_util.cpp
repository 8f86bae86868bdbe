#include "cli/cli_util.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace bodyskin::cli {

int report(const Error& e) {
  std::fprintf(stderr, "error: %s\n", e.message.c_str());
  return static_cast<int>(e.code);
}

void add_axes_options(CLI::App& cmd, AxesOptions& opts) {
  cmd.add_option("--units", opts.units, "Input units: mm, cm, m or auto (from the body's height)")
      ->check(CLI::IsMember({"mm", "cm", "m", "auto"}))
      ->capture_default_str();
  cmd.add_option("--up", opts.up,
                 "Input up axis: z, y, -y (depth cameras: y down), -z or auto (the taller of y "
                 "and z, a room's floor and walls set aside; the floor, when found, tells the "
                 "sign)")
      ->check(CLI::IsMember({"z", "y", "-y", "-z", "Z", "Y", "-Y", "-Z", "auto"}))
      ->capture_default_str();
}

CLI::Validator finite_number() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (end == text.c_str() || std::isfinite(v)) return std::string();
        return "'" + text + "' is not a finite number";
      },
      "FINITE");
}

bool stderr_is_terminal() { return ::isatty(STDERR_FILENO) == 1; }

void Progress::begin(const std::string& stage) {
  stage_ = stage;
  t0_ = std::chrono::steady_clock::now();
  if (enabled_) std::fprintf(stderr, "  %-28s ...", stage.c_str());
}

void Progress::end() {
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0_).count();
  if (enabled_) std::fprintf(stderr, " %8.0f ms\n", ms);
}

}  // namespace bodyskin::cli
