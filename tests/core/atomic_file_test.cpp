#include "core/atomic_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "test_files.h"

namespace bodyskin {
namespace {

namespace fs = std::filesystem;
using test::files_in;
using test::scratch_dir;

TEST(AtomicOutput, CommitPutsTheWholeFileInPlace) {
  fs::path d = scratch_dir("commit");
  const std::string path = (d / "out.txt").string();
  {
    auto f = AtomicOutput::create(path);
    ASSERT_TRUE(f.ok());
    f->write("hello ");
    EXPECT_FALSE(fs::exists(path));  // nothing under the final name until commit
    f->write("world");
    ASSERT_TRUE(f->commit().ok());
  }
  std::ifstream in(path);
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(s, "hello world");
  EXPECT_EQ(files_in(d), 1u);  // no temporary left
}

TEST(AtomicOutput, AbandonedWriteLeavesNothing) {
  fs::path d = scratch_dir("abandon");
  {
    auto f = AtomicOutput::create((d / "out.bin").string());
    ASSERT_TRUE(f.ok());
    f->write("partial");
  }
  EXPECT_EQ(files_in(d), 0u);
}

TEST(AtomicOutput, MissingDirectoryIsAnOutputError) {
  fs::path d = scratch_dir("missing");
  auto f = AtomicOutput::create((d / "no" / "such" / "out.ply").string());
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.error().code, ExitCode::kOutput);
  EXPECT_NE(f.error().message.find("out.ply"), std::string::npos);
  EXPECT_NE(f.error().message.find("No such file"), std::string::npos);
}

TEST(AtomicOutput, ReadOnlyDirectoryIsAnOutputError) {
  // Root writes through permission bits, so for root use sysfs, which refuses new
  // files to everyone (EACCES); otherwise a directory made read-only here.
  fs::path d = scratch_dir("readonly");
  std::string path = (d / "out.ply").string();
  if (::geteuid() == 0) {
    ASSERT_TRUE(fs::exists("/sys")) << "need sysfs for the root case";
    path = "/sys/bodyskin_out.ply";
  } else {
    fs::permissions(d, fs::perms::owner_read | fs::perms::owner_exec);
  }
  auto f = AtomicOutput::create(path);
  fs::permissions(d, fs::perms::owner_all);
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.error().code, ExitCode::kOutput);
  EXPECT_NE(f.error().message.find("out.ply"), std::string::npos);
  EXPECT_FALSE(fs::exists(path));
}

TEST(AtomicOutput, FailedWriteIsReportedAtCommitAndNothingIsLeft) {
  // A file-size limit makes the kernel fail writes past 4 KiB (EFBIG), as a full
  // disk fails them with ENOSPC: the same path through fwrite/fflush/fclose.
  fs::path d = scratch_dir("full");
  Status s = ok_status();
  {
    const test::FileSizeLimit limit(4096);
    ASSERT_TRUE(limit.ok());
    auto f = AtomicOutput::create((d / "big.bin").string());
    ASSERT_TRUE(f.ok());
    const std::string chunk(1 << 16, 'x');
    for (int i = 0; i < 4; ++i) f->write(chunk);
    s = f->commit();
  }
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ExitCode::kOutput);
  EXPECT_NE(s.error().message.find("big.bin"), std::string::npos);
  EXPECT_EQ(files_in(d), 0u);
}

TEST(AtomicPath, CommitRenamesTheTemporaryFileIntoPlace) {
  fs::path d = scratch_dir("path_commit");
  const std::string path = (d / "out.step").string();
  {
    auto p = AtomicPath::create(path);
    ASSERT_TRUE(p.ok());
    EXPECT_TRUE(fs::exists(p->temp_path()));  // reserved at once, in the same directory
    EXPECT_EQ(fs::path(p->temp_path()).parent_path(), d);
    std::ofstream(p->temp_path()) << "ISO-10303-21;";
    EXPECT_FALSE(fs::exists(path));
    ASSERT_TRUE(p->commit().ok());
  }
  std::ifstream in(path);
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(s, "ISO-10303-21;");
  EXPECT_EQ(files_in(d), 1u);
}

TEST(AtomicPath, AbandonedWriteLeavesNothing) {
  fs::path d = scratch_dir("path_abandon");
  {
    auto p = AtomicPath::create((d / "out.igs").string());
    ASSERT_TRUE(p.ok());
    std::ofstream(p->temp_path()) << "partial";
  }
  EXPECT_EQ(files_in(d), 0u);
}

TEST(AtomicPath, MissingDirectoryIsAnOutputError) {
  fs::path d = scratch_dir("path_missing");
  auto p = AtomicPath::create((d / "no" / "out.step").string());
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.error().code, ExitCode::kOutput);
  EXPECT_NE(p.error().message.find("out.step"), std::string::npos);
  EXPECT_NE(p.error().message.find("No such file"), std::string::npos);
}

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
void put(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

// Issue 11, 14: every output is committed together, or none is.
TEST(OutputSet, CommitAllPutsEveryOutputInPlaceTogether) {
  const fs::path d = scratch_dir("set_commit");
  const std::string a = (d / "a.txt").string(), b = (d / "b.txt").string();
  {
    auto set = OutputSet::open({a, b});
    ASSERT_TRUE(set.ok()) << set.error().message;
    EXPECT_EQ(files_in(d), 2u);  // both temporaries exist from the start
    auto fa = AtomicOutput::create(a);
    ASSERT_TRUE(fa.ok());
    fa->write("new a");
    ASSERT_TRUE(fa->commit().ok());
    EXPECT_FALSE(fs::exists(a));  // complete, but not in place before commit_all
    auto fb = AtomicPath::create(b);
    ASSERT_TRUE(fb.ok());
    EXPECT_EQ(fb->temp_path(), *(*set)->temp_of(b));
    put(fb->temp_path(), "new b");
    ASSERT_TRUE(fb->commit().ok());
    ASSERT_TRUE((*set)->commit_all().ok());
  }
  EXPECT_EQ(read_all(a), "new a");
  EXPECT_EQ(read_all(b), "new b");
  EXPECT_EQ(files_in(d), 2u);
}

TEST(OutputSet, AFailedOutputLeavesEveryPreviousFileAsItWas) {
  const fs::path d = scratch_dir("set_fail");
  const std::string a = (d / "a.txt").string(), b = (d / "b.txt").string();
  put(a, "old a");
  put(b, "old b");
  {
    auto set = OutputSet::open({a, b});
    ASSERT_TRUE(set.ok());
    auto fa = AtomicOutput::create(a);
    fa->write("new a");
    ASSERT_TRUE(fa->commit().ok());  // a is done; b's writer fails: no commit_all
    auto fb = AtomicOutput::create(b);
    fb->write("half of b");
  }
  EXPECT_EQ(read_all(a), "old a");
  EXPECT_EQ(read_all(b), "old b");
  EXPECT_EQ(files_in(d), 2u);  // no temporary left
}

// Issue 13, 7: a failed run puts its report (and debug files) in place alone; every other
// output stays as it was.
TEST(OutputSet, CommitOnlyPutsThoseInPlaceAndTheOthersStayAsTheyWere) {
  const fs::path d = scratch_dir("set_only");
  const std::string a = (d / "a.txt").string(), b = (d / "b.txt").string(),
                    r = (d / "r.json").string();
  put(a, "old a");
  put(r, "old report");
  {
    auto set = OutputSet::open({a, b, r});
    ASSERT_TRUE(set.ok()) << set.error().message;
    for (const std::string& path : {a, r}) {
      auto f = AtomicOutput::create(path);
      ASSERT_TRUE(f.ok());
      f->write("new " + fs::path(path).filename().string());
      ASSERT_TRUE(f->commit().ok());
    }
    Status stranger = (*set)->commit_only({(d / "c.txt").string()});
    ASSERT_FALSE(stranger.ok());
    EXPECT_EQ(stranger.error().code, ExitCode::kInternal);
    ASSERT_TRUE((*set)->commit_only({r}).ok());
    EXPECT_EQ(read_all(r), "new r.json");
    EXPECT_FALSE((*set)->commit_only({r}).ok());  // in place already: not the set's now
  }
  EXPECT_EQ(read_all(a), "old a");
  EXPECT_FALSE(fs::exists(b));
  EXPECT_EQ(read_all(r), "new r.json");
  EXPECT_EQ(files_in(d), 2u);  // no temporary left
}

TEST(OutputSet, AnUnwritableOutputFailsAtOpenAndLeavesNothing) {
  const fs::path d = scratch_dir("set_open");
  auto set = OutputSet::open({(d / "a.txt").string(), (d / "missing" / "r.json").string()});
  ASSERT_FALSE(set.ok());
  EXPECT_EQ(set.error().code, ExitCode::kOutput);
  EXPECT_NE(set.error().message.find("missing/r.json"), std::string::npos);
  EXPECT_EQ(files_in(d), 0u);
}

// Issue 11, 2: an output must never be the input.
TEST(CheckDistinctOutputs, SamePathHardLinkAndSymlinkToTheInputAreUsageErrors) {
  const fs::path d = scratch_dir("distinct");
  const std::string scan = (d / "scan.bin").string();
  put(scan, "points");
  fs::create_hard_link(scan, d / "hard.stl");
  fs::create_symlink(scan, d / "soft.stl");
  for (const std::string& out : {scan, (d / "." / "scan.bin").string(), (d / "hard.stl").string(),
                                 (d / "soft.stl").string()}) {
    Status s = check_distinct_outputs({scan}, {{"-o", (d / "new.stl").string()}, {"-o", out}});
    ASSERT_FALSE(s.ok()) << out;
    EXPECT_EQ(s.error().code, ExitCode::kUsage);
    EXPECT_NE(s.error().message.find("-o " + out + ": is the input " + scan), std::string::npos)
        << s.error().message;
  }
  EXPECT_TRUE(check_distinct_outputs({scan}, {{"-o", (d / "new.stl").string()}}).ok());
  // Two outputs of one file, existing or not yet.
  Status twice = check_distinct_outputs(
      {scan}, {{"-o", (d / "a.stl").string()}, {"--report", (d / "." / "a.stl").string()}});
  ASSERT_FALSE(twice.ok());
  EXPECT_NE(twice.error().message.find("is the same file as -o"), std::string::npos);
  EXPECT_EQ(read_all(scan), "points");
}

}  // namespace
}  // namespace bodyskin
