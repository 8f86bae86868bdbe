// Interrupts remove this process's temporaries (issue 11, 13): a child process of the test
// opens outputs as the commands do, is sent the signal, and the test looks at what is left.
#include "core/temp_registry.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>

#include "core/atomic_file.h"
#include "core/child_job.h"
#include "test_files.h"

namespace bodyskin {
namespace {

namespace fs = std::filesystem;
using test::files_in;
using test::scratch_dir;

// Forks a process that installs the handlers, opens an OutputSet of two outputs, writes
// one through AtomicOutput and one in a ChildJob (as IGES is written), then signals
// `ready_fd` and waits to be killed. Returns its wait status.
int interrupted_writer(const fs::path& d, int sig) {
  int ready[2];
  if (::pipe(ready) != 0) return -1;
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(ready[0]);
    install_interrupt_cleanup("test");
    auto set = OutputSet::open({(d / "a.stl").string(), (d / "b.igs").string()});
    if (!set.ok()) ::_exit(90);
    auto a = AtomicOutput::create((d / "a.stl").string());
    if (!a.ok()) ::_exit(91);
    a->write(std::string(1000, 'x'));
    // The "IGES" child: writes its output's temporary and then hangs, as a slow writer.
    ChildJob child(
        [&]() -> Status {
          auto b = AtomicPath::create((d / "b.igs").string());
          if (!b.ok()) return b.error();
          ::pause();
          return ok_status();
        },
        {(d / "b.igs").string()});
    if (::write(ready[1], "r", 1) != 1) ::_exit(92);
    for (;;) ::pause();
  }
  ::close(ready[1]);
  char c;
  if (::read(ready[0], &c, 1) != 1) return -1;
  ::close(ready[0]);
  ::usleep(50'000);  // the ChildJob has forked by now
  ::kill(pid, sig);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return status;
}

TEST(TempRegistry, SigtermRemovesEveryTemporaryAndEndsByTheSignal) {
  const fs::path d = scratch_dir("sigterm");
  const int status = interrupted_writer(d, SIGTERM);
  ASSERT_TRUE(WIFSIGNALED(status)) << status;
  EXPECT_EQ(WTERMSIG(status), SIGTERM);  // a shell shows 143; a batch sees the signal
  ::usleep(50'000);                      // the writer child is gone too (killed, reaped)
  EXPECT_EQ(files_in(d), 0u);
  fs::remove_all(d);
}

TEST(TempRegistry, SigintAndSighupToo) {
  for (int sig : {SIGINT, SIGHUP}) {
    const fs::path d = scratch_dir("sigint");
    const int status = interrupted_writer(d, sig);
    ASSERT_TRUE(WIFSIGNALED(status)) << status;
    EXPECT_EQ(WTERMSIG(status), sig);
    EXPECT_EQ(files_in(d), 0u) << sig;
    fs::remove_all(d);
  }
}

// ulimit -f: SIGXFSZ killed the command without a word and left the temporary; ignored,
// the write fails with EFBIG and commit() reports it.
TEST(TempRegistry, FileSizeLimitIsAWriteErrorNotADeath) {
  const fs::path d = scratch_dir("xfsz");
  const pid_t pid = ::fork();
  if (pid == 0) {
    install_interrupt_cleanup("test");
    const rlimit rl{4096, 4096};
    ::setrlimit(RLIMIT_FSIZE, &rl);
    auto f = AtomicOutput::create((d / "big.stl").string());
    if (!f.ok()) ::_exit(90);
    f->write(std::string(1 << 20, 'x'));
    Status s = f->commit();
    ::_exit(s.ok() ? 0 : s.error().message.find("File too large") != std::string::npos ? 4 : 5);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 4);
  EXPECT_EQ(files_in(d), 0u);
  fs::remove_all(d);
}

}  // namespace
}  // namespace bodyskin
