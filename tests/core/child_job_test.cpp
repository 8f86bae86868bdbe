#include "core/child_job.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>

#include "core/atomic_file.h"
#include "test_files.h"

namespace bodyskin {
namespace {

namespace fs = std::filesystem;
using test::files_in;
using test::scratch_dir;
using test::slurp;

TEST(ChildJob, RunsInAnotherProcessAndItsFileIsThere) {
  const fs::path d = scratch_dir("child_ok");
  const std::string path = (d / "out.txt").string();
  const pid_t parent = ::getpid();
  ChildJob job(
      [&]() -> Status {
        if (::getpid() == parent) return Error{ExitCode::kInternal, "ran in the parent"};
        auto f = AtomicOutput::create(path);
        if (!f.ok()) return f.error();
        f->write("from the child");
        return f->commit();
      },
      {path});
  const Status s = job.wait();
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(slurp(path), "from the child");
  EXPECT_EQ(files_in(d), 1u);
  EXPECT_TRUE(job.wait().ok());  // the same answer again
}

TEST(ChildJob, BringsBackTheErrorCodeAndMessage) {
  ChildJob job([] { return Status(Error{ExitCode::kOutput, "x.igs: disk full, say"}); }, {"x.igs"});
  const Status s = job.wait();
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ExitCode::kOutput);
  EXPECT_EQ(s.error().message, "x.igs: disk full, say");
}

TEST(ChildJob, AChildThatDiesIsAnInternalErrorAndItsTemporaryFileIsRemoved) {
  const fs::path d = scratch_dir("child_dies");
  const std::string path = (d / "body.igs").string();
  ChildJob job(
      [&]() -> Status {
        auto f = AtomicPath::create(path);  // the temporary file exists now
        if (!f.ok()) return f.error();
        std::signal(SIGABRT, SIG_DFL);
        std::abort();  // dies mid-write, no destructor runs
      },
      {path});
  const Status s = job.wait();
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ExitCode::kInternal);
  EXPECT_NE(s.error().message.find("body.igs: the writer process was killed by signal " +
                                   std::to_string(SIGABRT)),
            std::string::npos)
      << s.error().message;
  EXPECT_EQ(files_in(d), 0u);
}

TEST(ChildJob, DiesWithItsParentAndPutsNothingInPlace) {
  const fs::path d = scratch_dir("child_orphan");
  const std::string path = (d / "late.txt").string();
  const pid_t parent = ::fork();  // the parent of the job, killed while the job runs
  ASSERT_GE(parent, 0);
  if (parent == 0) {
    ChildJob job(
        [&]() -> Status {
          ::usleep(500000);
          auto f = AtomicOutput::create(path);
          if (!f.ok()) return f.error();
          f->write("too late");
          return f->commit();
        },
        {path});
    ::pause();
    ::_exit(0);
  }
  ::usleep(100000);
  ::kill(parent, SIGKILL);
  int status = 0;
  ::waitpid(parent, &status, 0);
  ::usleep(1000000);  // twice the job's sleep
  EXPECT_EQ(files_in(d), 0u);
}

TEST(ChildJob, ParentOutputBufferedBeforeTheForkIsNotWrittenTwice) {
  const fs::path d = scratch_dir("child_stdio");
  const fs::path log = d / "log.txt";
  std::FILE* f = std::fopen(log.c_str(), "w");
  ASSERT_NE(f, nullptr);
  std::fputs("once", f);  // buffered, not flushed
  {
    ChildJob job([] { return ok_status(); }, {});
    EXPECT_TRUE(job.wait().ok());
  }
  std::fclose(f);
  EXPECT_EQ(slurp(log), "once");
}

}  // namespace
}  // namespace bodyskin
