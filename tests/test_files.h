// Scratch folders and file helpers shared by the tests that write files.
#pragma once

#include <sys/resource.h>
#include <unistd.h>

#include <csignal>
#include <cstddef>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>
#include <vector>

namespace bodyskin::test {

// Sets an environment variable for the life of the object (the programs a test starts
// inherit it), then unsets it, also when an ASSERT leaves the test early.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) { ::setenv(name, value, 1); }
  ~ScopedEnv() { ::unsetenv(name_); }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
};

// The scratch folders this test program made, removed when it exits (each test runs in a
// process of its own under ctest, so a run leaves nothing in <tmp>).
class ScratchDirs {
 public:
  static void add(const std::filesystem::path& d) {
    static ScratchDirs dirs;
    dirs.paths_.push_back(d);
  }
  ~ScratchDirs() {
    for (const auto& d : paths_) {
      std::error_code ec;
      std::filesystem::permissions(d, std::filesystem::perms::owner_all,
                                   std::filesystem::perm_options::add, ec);
      std::filesystem::remove_all(d, ec);
    }
  }

 private:
  std::vector<std::filesystem::path> paths_;
};

// A fresh, empty folder "<tmp>/bodyskin_<name>_<pid>", removed when the program exits.
inline std::filesystem::path scratch_dir(const std::string& name) {
  std::filesystem::path d = std::filesystem::temp_directory_path() /
                            ("bodyskin_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  ScratchDirs::add(d);
  return d;
}

inline std::size_t files_in(const std::filesystem::path& d) {
  return static_cast<std::size_t>(
      std::distance(std::filesystem::directory_iterator(d), std::filesystem::directory_iterator()));
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// While alive, the kernel fails writes past `bytes` with EFBIG, as a full disk fails them
// with ENOSPC (SIGXFSZ ignored, so the write returns the error instead of killing us): the
// tests' disk-full case. ok() says whether the limit was set.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    ok_ = ::getrlimit(RLIMIT_FSIZE, &old_) == 0;
    handler_ = std::signal(SIGXFSZ, SIG_IGN);
    struct rlimit small = old_;
    small.rlim_cur = bytes;
    ok_ = ok_ && ::setrlimit(RLIMIT_FSIZE, &small) == 0;
  }
  ~FileSizeLimit() {
    ::setrlimit(RLIMIT_FSIZE, &old_);
    std::signal(SIGXFSZ, handler_);
  }
  FileSizeLimit(const FileSizeLimit&) = delete;
  FileSizeLimit& operator=(const FileSizeLimit&) = delete;
  bool ok() const { return ok_; }

 private:
  struct rlimit old_ {};
  void (*handler_)(int) = SIG_DFL;
  bool ok_ = false;
};

}  // namespace bodyskin::test
