// AtomicOutput: write a file under a temporary name beside it and rename it into
// place only when complete, so that a failed or interrupted run never leaves a
// half-written output (DESIGN.md, "Errors").
#pragma once

#include <cstddef>
#include <cstdio>
#include <string>

#include "core/result.h"

namespace bodyskin {

// What the temporary names that process `pid` gives `path` begin with: "<path>.tmp-<pid>-"
// (a counter follows), e.g. to remove what a writer that died left behind.
std::string temp_prefix(const std::string& path, long pid);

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

 private:
  AtomicOutput(std::string path, std::string tmp, std::FILE* f)
      : path_(std::move(path)), tmp_(std::move(tmp)), file_(f) {}
  void discard();

  std::string path_, tmp_;
  std::FILE* file_ = nullptr;
  int errno_ = 0;  // first write error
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
  AtomicPath(std::string path, std::string tmp) : path_(std::move(path)), tmp_(std::move(tmp)) {}

  std::string path_, tmp_;
};

}  // namespace bodyskin
