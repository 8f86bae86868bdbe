// One scan's worker: a child process running `bodyskin reconstruct ...`, so that a crash,
// a hang or an exhausted memory limit in one scan ends only that scan.
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <string>
#include <vector>

#include "core/result.h"

namespace bodyskin::batch {

struct WorkerLimits {
  std::size_t memory_mb = 0;  // RLIMIT_AS of the child; 0: none
};

// Forks and execs `argv` (argv[0] is the program) with stdout and stderr into `log_path`
// (created, truncated) and stdin from /dev/null. The child dies with the batch
// (PR_SET_PDEATHSIG), so a killed batch leaves no worker writing on. kInternal when the
// log cannot be opened or fork fails.
Result<pid_t> spawn_worker(const std::vector<std::string>& argv, const std::string& log_path,
                           const WorkerLimits& limits);

// How a worker ended, from its wait status.
struct WorkerExit {
  bool signaled = false;
  int code = 0;  // exit code, or the signal number when signaled
};
WorkerExit decode_wait_status(int status);

// The message of the last "error: " line of a worker's log, or "" when there is none.
std::string last_error_line(const std::string& log_path);

}  // namespace bodyskin::batch
