#include "core/temp_registry.h"

#include <limits.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>

namespace bodyskin {

namespace {

constexpr int kInterrupts[] = {SIGINT, SIGTERM, SIGHUP};

// A slot is kFree, kFilling (its path being copied in: the handler skips it) or kLive.
enum SlotState : int { kFree = 0, kFilling = 1, kLive = 2 };
struct Slot {
  std::atomic<int> state{kFree};
  char path[PATH_MAX];
};
Slot g_slots[kMaxRegisteredTemps];
std::atomic<pid_t> g_children[kMaxRegisteredChildren];  // 0: free

const char* g_command = "bodyskin";
pid_t g_main_pid = 0;  // the process that installed the handlers writes the error line

void put(const char* s) {
  std::size_t n = std::strlen(s);
  while (n > 0) {
    const ssize_t w = ::write(STDERR_FILENO, s, n);
    if (w <= 0) return;
    s += w;
    n -= static_cast<std::size_t>(w);
  }
}

const char* signal_name(int sig) {
  switch (sig) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    case SIGHUP:
      return "SIGHUP";
    default:
      return "a signal";
  }
}

void on_interrupt(int sig) {
  for (std::atomic<pid_t>& c : g_children) {
    const pid_t pid = c.load();
    if (pid <= 0) continue;
    ::kill(pid, SIGKILL);
    while (::waitpid(pid, nullptr, 0) < 0 && errno == EINTR) {
    }
  }
  for (Slot& s : g_slots) {
    if (s.state.load() == kLive) ::unlink(s.path);
  }
  if (::getpid() == g_main_pid) {
    put("error: ");
    put(g_command);
    put(": interrupted by ");
    put(signal_name(sig));
    put("; its temporary files are removed, no output was written or changed\n");
  }
  // Die by the same signal, as if there were no handler (exit status 128 + sig).
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  ::sigaction(sig, &dfl, nullptr);
  sigset_t unblock;
  sigemptyset(&unblock);
  sigaddset(&unblock, sig);
  ::sigprocmask(SIG_UNBLOCK, &unblock, nullptr);
  ::raise(sig);
  ::_exit(128 + sig);
}

}  // namespace

int register_temp(const std::string& path) {
  if (path.size() >= PATH_MAX) return -1;
  for (int i = 0; i < kMaxRegisteredTemps; ++i) {
    int expected = kFree;
    if (!g_slots[i].state.compare_exchange_strong(expected, kFilling)) continue;
    std::memcpy(g_slots[i].path, path.c_str(), path.size() + 1);
    g_slots[i].state.store(kLive);
    return i;
  }
  return -1;
}

void unregister_temp(int slot) {
  if (slot >= 0 && slot < kMaxRegisteredTemps) g_slots[slot].state.store(kFree);
}

int register_child(pid_t pid) {
  for (int i = 0; i < kMaxRegisteredChildren; ++i) {
    pid_t expected = 0;
    if (g_children[i].compare_exchange_strong(expected, pid)) return i;
  }
  return -1;
}

void unregister_child(int slot) {
  if (slot >= 0 && slot < kMaxRegisteredChildren) g_children[slot].store(0);
}

void install_interrupt_cleanup(const char* command) {
  g_command = command;
  g_main_pid = ::getpid();
  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  for (int sig : kInterrupts) sigaddset(&sa.sa_mask, sig);  // one handler at a time
  for (int sig : kInterrupts) ::sigaction(sig, &sa, nullptr);
  struct sigaction ign {};
  ign.sa_handler = SIG_IGN;
  sigemptyset(&ign.sa_mask);
  ::sigaction(SIGXFSZ, &ign, nullptr);
}

InterruptsBlocked::InterruptsBlocked() {
  sigset_t block;
  sigemptyset(&block);
  for (int sig : kInterrupts) sigaddset(&block, sig);
  ::pthread_sigmask(SIG_BLOCK, &block, &saved_);
}

InterruptsBlocked::~InterruptsBlocked() { ::pthread_sigmask(SIG_SETMASK, &saved_, nullptr); }

}  // namespace bodyskin
