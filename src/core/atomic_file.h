// Outputs written under a temporary name beside them and renamed into place only when
// complete (AtomicOutput, AtomicPath), all of a run's together (OutputSet), and the check
// that no output is an input or another output. Why and how: see the head of atomic_file.cpp.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/result.h"

namespace bodyskin {

// The prefix "<path>.tmp-<pid>-" of process `pid`'s temporaries for `path` (a counter follows).
std::string temp_prefix(const std::string& path, long pid);

// Within an open OutputSet holding `path`, writes the set's temporary and commit() leaves
// the rename to the set; otherwise renames its own. Temporaries are in temp_registry.h.
class AtomicOutput {
 public:
  // Creates "<path>.tmp-<pid>-<n>" beside `path`; kOutput when the directory is not writable.
  static Result<AtomicOutput> create(const std::string& path);

  AtomicOutput(AtomicOutput&& other) noexcept;
  AtomicOutput& operator=(AtomicOutput&&) = delete;
  AtomicOutput(const AtomicOutput&) = delete;
  ~AtomicOutput();  // removes the temporary file unless commit() succeeded

  // Buffered write; an error is remembered and reported by commit().
  void write(const void* data, std::size_t n);
  void write(const std::string& s) { write(s.data(), s.size()); }
  std::FILE* stream() { return file_; }

  // Flush, close, rename over `path`; kOutput (temporary removed) on any write error.
  Status commit();

  const std::string& path() const { return path_; }
  // Whether an OutputSet holds this output (commit() then leaves the rename to it).
  bool in_output_set() const { return in_set_; }

 private:
  AtomicOutput(std::string path, std::string tmp, std::FILE* f, int slot, bool in_set)
      : path_(std::move(path)), tmp_(std::move(tmp)), file_(f), slot_(slot), in_set_(in_set) {}
  void discard();

  std::string path_, tmp_;
  std::FILE* file_ = nullptr;
  int errno_ = 0;        // first write error
  int slot_ = -1;        // temp_registry slot (-1: none, or the set's)
  bool in_set_ = false;  // the temporary is an OutputSet's: it renames and removes it
};

// The same for writers that open the output by name (OpenCASCADE's STEP writer): they write
// temp_path(), created empty by create(); commit() renames it over `path`.
class AtomicPath {
 public:
  // Creates "<path>.tmp-<pid>-<n>" in the same directory; kOutput error when it cannot.
  static Result<AtomicPath> create(const std::string& path);

  AtomicPath(AtomicPath&& other) noexcept;
  AtomicPath& operator=(AtomicPath&&) = delete;
  AtomicPath(const AtomicPath&) = delete;
  ~AtomicPath();  // removes the temporary file unless commit() succeeded

  const std::string& path() const { return path_; }
  const std::string& temp_path() const { return tmp_; }

  // Renames temp_path() over `path` (kOutput, temporary removed, on failure). Call only
  // once the writer succeeded; otherwise let the AtomicPath go.
  Status commit();

 private:
  AtomicPath(std::string path, std::string tmp, int slot, bool in_set)
      : path_(std::move(path)), tmp_(std::move(tmp)), slot_(slot), in_set_(in_set) {}

  std::string path_, tmp_;
  int slot_ = -1;
  bool in_set_ = false;
};

// Every file one run writes, put in place together by commit_all() (writers fill open()'s
// temporaries through AtomicOutput / AtomicPath, here or in a forked child); the destructor
// removes the rest, previous files staying as they were. One set at a time per process.
class OutputSet {
 public:
  // kOutput error naming the first path whose temporary cannot be made (those made are
  // removed); kUsage when a path is given twice.
  static Result<std::unique_ptr<OutputSet>> open(const std::vector<std::string>& paths);
  ~OutputSet();
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  // The temporary of `path` (nullptr when the set does not hold it).
  const std::string* temp_of(const std::string& path) const;

  // Renames every temporary over its path, interrupts blocked; kOutput (naming the paths
  // already in place) when a directory is not writable, a path is a directory or a rename fails.
  Status commit_all();

  // The same for `paths` alone (each the set's, written by now; e.g. a failed run's report);
  // the others stay for the destructor. kInternal for a path not in the set.
  Status commit_only(const std::vector<std::string>& paths);

 private:
  struct Entry {
    std::string path, tmp;
    int slot = -1;
  };
  OutputSet() = default;
  Status commit_entries(const std::vector<Entry*>& entries);
  std::vector<Entry> entries_;
};

// The file `path` names, as its device and inode (symlinks followed); nullopt when it does
// not exist. Equal FileIds: one file (a hard link, a symlink, another spelling).
struct FileId {
  std::uint64_t dev = 0, ino = 0;
  auto operator<=>(const FileId&) const = default;
};
std::optional<FileId> file_id(const std::string& path);

// kUsage unless every output names its own file and none is an input (the same path, a
// hard link or a symlink to it); the message names the output by NamedOutput::option.
struct NamedOutput {
  std::string option;  // e.g. "-o", "--report", "the .bin of -o a.gltf"
  std::string path;
};
Status check_distinct_outputs(const std::vector<std::string>& inputs,
                              const std::vector<NamedOutput>& outputs);

}  // namespace bodyskin
