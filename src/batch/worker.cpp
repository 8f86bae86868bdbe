#include "batch/worker.h"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <fstream>

namespace bodyskin::batch {

Result<pid_t> spawn_worker(const std::vector<std::string>& argv, const std::string& log_path,
                           const WorkerLimits& limits) {
  const int log_fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log_fd < 0) {
    return Error{ExitCode::kOutput, "cannot create " + log_path + ": " + std::strerror(errno)};
  }
  // Built before fork: the child only calls async-signal-safe functions.
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int e = errno;
    ::close(log_fd);
    return Error{ExitCode::kInternal, std::string("cannot start a worker: ") + std::strerror(e)};
  }
  if (pid == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);  // the batch died before prctl took effect
    const int null_fd = ::open("/dev/null", O_RDONLY);
    if (null_fd >= 0) ::dup2(null_fd, STDIN_FILENO);
    ::dup2(log_fd, STDOUT_FILENO);
    ::dup2(log_fd, STDERR_FILENO);
    if (limits.memory_mb > 0) {
      const rlim_t bytes = static_cast<rlim_t>(limits.memory_mb) << 20;
      const rlimit rl{bytes, bytes};
      ::setrlimit(RLIMIT_AS, &rl);
    }
    ::execv(args[0], args.data());
    static const char kMsg[] = "error: cannot run the bodyskin worker\n";
    [[maybe_unused]] const ssize_t written = ::write(STDERR_FILENO, kMsg, sizeof kMsg - 1);
    ::_exit(127);
  }
  ::close(log_fd);
  return pid;
}

WorkerExit decode_wait_status(int status) {
  if (WIFSIGNALED(status)) return {true, WTERMSIG(status)};
  return {false, WEXITSTATUS(status)};
}

std::string last_error_line(const std::string& log_path) {
  std::ifstream in(log_path);
  std::string line, last;
  static const std::string kPrefix = "error: ";
  while (std::getline(in, line)) {
    if (line.rfind(kPrefix, 0) == 0) last = line.substr(kPrefix.size());
  }
  return last;
}

}  // namespace bodyskin::batch
