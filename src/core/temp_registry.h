// The temporary files this process has open, and the signal handlers that remove them.
//
// AtomicOutput, AtomicPath and OutputSet (atomic_file.h) register every temporary they
// create, so that an interrupted run leaves none: on SIGINT, SIGTERM or SIGHUP the handler
// unlinks each registered file, writes one "error:" line and ends the process by the same
// signal (a shell shows exit status 128 + N: 130 Ctrl-C, 143 SIGTERM, 129 SIGHUP; a batch
// sees a worker killed by the signal). SIGXFSZ is ignored, so that a write beyond
// `ulimit -f` fails with EFBIG and is reported as an output error instead of killing the
// process without a word. A child forked by ChildJob inherits the handlers and the
// registry: it removes the same files and leaves the error line to its parent.
//
// The handler only calls async-signal-safe functions (unlink, write, sigaction, raise) and
// reads the registry through fixed-size slots, never through the heap.
#pragma once

#include <signal.h>

#include <string>

namespace bodyskin {

// At most this many temporaries at once in one process: a reconstruct run has one per
// output (-o, its glTF .bin, --report, the 10 --debug-dir files), far fewer than this.
inline constexpr int kMaxRegisteredTemps = 128;

// Registers `path`; returns its slot, or -1 when the registry is full or the path too long
// for a slot (the file is then not removed by a signal; callers refuse to create it).
int register_temp(const std::string& path);
// Forgets slot `slot` (from register_temp; -1 is ignored). Call after the file was renamed
// into place or removed.
void unregister_temp(int slot);

// A child process writing some of the temporaries (ChildJob): the handler kills and reaps
// it before it removes the files, so that the child cannot create one again after that.
// At most kMaxRegisteredChildren at once; register_child returns -1 beyond.
inline constexpr int kMaxRegisteredChildren = 8;
int register_child(pid_t pid);
void unregister_child(int slot);

// Installs the handlers described above for this process. `command` names the run in the
// error line: "error: reconstruct: interrupted by SIGINT; ...".
void install_interrupt_cleanup(const char* command);

// Blocks SIGINT, SIGTERM and SIGHUP while it lives (the renames of OutputSet::commit_all:
// a signal then would leave some outputs new and others old).
class InterruptsBlocked {
 public:
  InterruptsBlocked();
  ~InterruptsBlocked();
  InterruptsBlocked(const InterruptsBlocked&) = delete;
  InterruptsBlocked& operator=(const InterruptsBlocked&) = delete;

 private:
  sigset_t saved_;
};

}  // namespace bodyskin
