#include "core/child_job.h"

#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>

#include "core/atomic_file.h"
#include "core/temp_registry.h"

namespace bodyskin {

namespace {

// The report through the pipe: "0" for success, else "<exit code> <message>".
std::string encode(const Status& st) {
  if (st.ok()) return "0";
  return std::to_string(static_cast<int>(st.error().code)) + " " + st.error().message;
}

void write_all(int fd, const std::string& s) {
  std::size_t done = 0;
  while (done < s.size()) {
    const ssize_t n = ::write(fd, s.data() + done, s.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;
    done += static_cast<std::size_t>(n);
  }
}

}  // namespace

ChildJob::ChildJob(std::function<Status()> job, std::vector<std::string> outputs)
    : outputs_(std::move(outputs)) {
  int fds[2];
  if (::pipe(fds) != 0) {
    fallback_ = std::move(job);
    return;
  }
  std::fflush(nullptr);  // else the child would write the parent's buffered output again
  const pid_t parent = ::getpid();
  pid_ = ::fork();
  if (pid_ < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    fallback_ = std::move(job);
    return;
  }
  if (pid_ == 0) {
    // Dies with the parent: a job whose caller was killed (a batch worker) must not go
    // on and put its output in place.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(1);
    ::close(fds[0]);
    Status st = ok_status();
    try {
      st = job();
    } catch (const std::exception& e) {
      st = Error{ExitCode::kInternal, std::string("child job: ") + e.what()};
    }
    write_all(fds[1], encode(st));
    std::fflush(nullptr);
    ::_exit(0);  // no atexit handlers or static destructors: those are the parent's
  }
  ::close(fds[1]);
  fd_ = fds[0];
  child_slot_ = register_child(pid_);  // an interrupt kills it before removing temporaries
}

ChildJob::~ChildJob() {
  if (pid_ > 0) (void)wait();
}

Status ChildJob::wait() {
  if (fallback_) {
    const auto job = std::move(fallback_);
    fallback_ = nullptr;
    return result_ = job();
  }
  if (pid_ <= 0) return result_;
  std::string msg;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(fd_, buf, sizeof buf);
    if (n > 0)
      msg.append(buf, static_cast<std::size_t>(n));
    else if (!(n < 0 && errno == EINTR))
      break;
  }
  ::close(fd_);
  fd_ = -1;
  int wstatus = 0;
  while (::waitpid(pid_, &wstatus, 0) < 0 && errno == EINTR) {
  }
  const pid_t pid = pid_;
  pid_ = -1;
  unregister_child(child_slot_);
  child_slot_ = -1;
  if (msg == "0") return result_ = ok_status();
  if (!msg.empty()) {
    const auto space = msg.find(' ');
    const int code = std::atoi(msg.substr(0, space).c_str());
    return result_ = Error{static_cast<ExitCode>(code),
                           space == std::string::npos ? std::string() : msg.substr(space + 1)};
  }
  // Died without a word: remove the temporary files it left (atomic_file.h's names).
  namespace fs = std::filesystem;
  for (const std::string& path : outputs_) {
    const fs::path p(path);
    const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
    const std::string prefix = fs::path(temp_prefix(path, pid)).filename().string();
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
      if (entry.path().filename().string().rfind(prefix, 0) == 0) fs::remove(entry.path(), ec);
    }
  }
  const std::string how = WIFSIGNALED(wstatus)
                              ? "was killed by signal " + std::to_string(WTERMSIG(wstatus))
                              : "exited with status " + std::to_string(WEXITSTATUS(wstatus));
  const std::string what = outputs_.empty() ? std::string("child job") : outputs_.front();
  return result_ = Error{ExitCode::kInternal, what + ": the writer process " + how};
}

}  // namespace bodyskin
