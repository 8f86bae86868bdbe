// AtomicOutput: write a file under a temporary name beside it and rename it into
// place only when complete, so that a failed or interrupted run never leaves a
// half-written output (DESIGN.md, "Errors").
#pragma once

#include <cstddef>
#include <cstdio>
#include <string>

#include "core/result.h"

namespace bodyskin {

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

}  // namespace bodyskin
