// ChildJob: one job run in a child process (fork), concurrently with the caller, its
// Status brought back through a pipe.
//
// For work that cannot share the caller's threads: OpenCASCADE's STEP and IGES
// translators keep process-wide state (Interface_Static parameters, the default
// messenger), so exporters/export.cpp writes IGES in a child while STEP is written in
// the parent. The child has a copy of everything the parent had at the fork and no
// thread but its own; start threads after the ChildJob, not before.
//
// The child's outputs go through AtomicOutput / AtomicPath like any writer's. If it dies
// without reporting (a signal, an abort), wait() removes the temporary files it left
// beside the `outputs` it was given (named after its pid, see atomic_file.h) and returns
// a kInternal error saying how it ended. The child is killed when its parent dies (a
// batch worker killed mid-write leaves no job behind to put its output in place). Where
// fork() is not available the job runs in wait(), in this process.
#pragma once

#include <sys/types.h>

#include <functional>
#include <string>
#include <vector>

#include "core/result.h"

namespace bodyskin {

class ChildJob {
 public:
  // Starts `job` in a child at once. `outputs`: the final paths the job writes.
  ChildJob(std::function<Status()> job, std::vector<std::string> outputs);
  ~ChildJob();  // waits for the child if wait() was not called
  ChildJob(const ChildJob&) = delete;
  ChildJob& operator=(const ChildJob&) = delete;

  // The job's Status, once it has ended; later calls return the same.
  Status wait();

 private:
  std::vector<std::string> outputs_;
  std::function<Status()> fallback_;
  pid_t pid_ = -1;
  int fd_ = -1;
  int child_slot_ = -1;  // temp_registry's register_child
  Status result_ = ok_status();
};

}  // namespace bodyskin
