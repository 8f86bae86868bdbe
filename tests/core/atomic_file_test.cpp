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

}  // namespace
}  // namespace bodyskin
