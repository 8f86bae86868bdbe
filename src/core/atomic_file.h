// AtomicOutput: write a file under a temporary name beside it and rename it into
// place only when complete, so that a failed or interrupted run never leaves a
// half-written output (DESIGN.md, "Errors").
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

// What the temporary names that process `pid` gives `path` begin with: "<path>.tmp-<pid>-"
// (a counter follows), e.g. to remove what a writer that died left behind.
std::string temp_prefix(const std::string& path, long pid);

// While an OutputSet (below) that holds `path` is open, AtomicOutput and AtomicPath of
// `path` write the temporary the set made and their commit() only completes it: the set
// renames it, with all the others, in commit_all(). Otherwise each renames its own file.
// Every temporary is registered for the signal handlers (temp_registry.h).
class AtomicOutput {
 public:
  // Creates "<path>.tmp-<pid>-<n>" in the same directory. Fails (kOutput) when the
  // directory is missing or not writable.
  static Result<AtomicOutput> create(const std::string& path);

  AtomicOutput(AtomicOutput&& other) noexcept;
  AtomicOutput& operator=(AtomicOutput&&) = delete;
  AtomicOutput(const AtomicOutput&) = delete;
  ~AtomicOutput();  // removes the temporary file unless commit() succeeded

  // Buffered write; an error is remembered and reported by commit().
  void write(const void* data, std::size_t n);
  void write(const std::string& s) { write(s.data(), s.size()); }
  std::FILE* stream() { return file_; }

  // Flush, close and rename over `path`. Fails (kOutput) on any write error
  // (e.g. disk full); the temporary file is removed then.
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

// AtomicPath: the same guarantee for writers that open the output by name themselves
// (OpenCASCADE's STEP writer): they write to temp_path(), commit() renames it over
// `path`. The temporary file is created (empty) at once, so a missing or read-only
// directory fails in create(), before any work.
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

  // Renames the temporary file over `path` (kOutput error, temporary removed, on failure).
  // The caller has checked that its writer succeeded; otherwise let the AtomicPath go.
  Status commit();

 private:
  AtomicPath(std::string path, std::string tmp, int slot, bool in_set)
      : path_(std::move(path)), tmp_(std::move(tmp)), slot_(slot), in_set_(in_set) {}

  std::string path_, tmp_;
  int slot_ = -1;
  bool in_set_ = false;
};

// OutputSet: every file one run writes, put in place together (DESIGN.md, "Errors"; the
// README's "Reliability"). open() creates each path's temporary at once, so that a
// missing or read-only directory, or a full disk's inode table, fails before any work.
// The writers then write those temporaries through AtomicOutput / AtomicPath (in this
// process or in a child forked from it, which writes the same files). commit_all(),
// called once every writer has succeeded, renames them all; otherwise the destructor
// removes them all, and every previous file at those paths stays as it was.
// One set at a time per process.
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

  // Renames every temporary over its path, with the interrupt signals blocked. Before the
  // first rename it checks that every directory is still writable and no path has become
  // a directory, the failures a rename can meet there; one that fails anyway is reported
  // with the paths already in place.
  Status commit_all();

  // The same for `paths` alone (each one of the set's; written by now): a failed run's
  // evidence, its report and the debug files of the stages that ran. The other
  // temporaries stay, for the destructor to remove: their previous files stay as they were.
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
// not exist. Two names with the same FileId are one file: a hard link, a symlink, another
// spelling of the path. The rule check_distinct_outputs and the batch's input guard share.
struct FileId {
  std::uint64_t dev = 0, ino = 0;
  auto operator<=>(const FileId&) const = default;
};
std::optional<FileId> file_id(const std::string& path);

// check_distinct_outputs: kUsage unless every output names its own file, and no
// output is one of the inputs: the same path, a hard link to it (same st_dev, st_ino) or a
// symlink to it. Checked before any work: an output must never overwrite what is read.
// NamedOutput::option names each output in the message.
struct NamedOutput {
  std::string option;  // e.g. "-o", "--report", "the .bin of -o a.gltf"
  std::string path;
};
Status check_distinct_outputs(const std::vector<std::string>& inputs,
                              const std::vector<NamedOutput>& outputs);

}  // namespace bodyskin
