#include "core/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>

namespace bodyskin {

namespace {
std::atomic<unsigned> g_counter{0};
std::string describe_errno(int e) { return std::strerror(e); }
std::string temp_name(const std::string& path) {
  return temp_prefix(path, ::getpid()) + std::to_string(g_counter.fetch_add(1));
}
}  // namespace

std::string temp_prefix(const std::string& path, long pid) {
  return path + ".tmp-" + std::to_string(pid) + "-";
}

Result<AtomicOutput> AtomicOutput::create(const std::string& path) {
  std::string tmp = temp_name(path);
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) return output_error("cannot create " + path + ": " + describe_errno(errno));
  return AtomicOutput(path, std::move(tmp), f);
}

AtomicOutput::AtomicOutput(AtomicOutput&& o) noexcept
    : path_(std::move(o.path_)), tmp_(std::move(o.tmp_)), file_(o.file_), errno_(o.errno_) {
  o.file_ = nullptr;
  o.tmp_.clear();
}

AtomicOutput::~AtomicOutput() { discard(); }

void AtomicOutput::discard() {
  if (file_) std::fclose(file_);
  file_ = nullptr;
  if (!tmp_.empty()) std::remove(tmp_.c_str());
  tmp_.clear();
}

void AtomicOutput::write(const void* data, std::size_t n) {
  if (!file_ || errno_ != 0 || n == 0) return;
  if (std::fwrite(data, 1, n, file_) != n) errno_ = errno ? errno : EIO;
}

Status AtomicOutput::commit() {
  if (!file_) return output_error("writing " + path_ + ": output already closed");
  if (errno_ == 0 && std::ferror(file_)) errno_ = EIO;
  if (errno_ == 0 && std::fflush(file_) != 0) errno_ = errno;
  const int close_rc = std::fclose(file_);
  file_ = nullptr;
  if (errno_ == 0 && close_rc != 0) errno_ = errno;
  if (errno_ != 0) {
    const int e = errno_;
    discard();
    return output_error("writing " + path_ + ": " + describe_errno(e));
  }
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
    const int e = errno;
    discard();
    return output_error("cannot move the finished file into place at " + path_ + ": " +
                        describe_errno(e));
  }
  tmp_.clear();
  return ok_status();
}

Result<AtomicPath> AtomicPath::create(const std::string& path) {
  std::string tmp = temp_name(path);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) return output_error("cannot create " + path + ": " + describe_errno(errno));
  ::close(fd);
  return AtomicPath(path, std::move(tmp));
}

AtomicPath::AtomicPath(AtomicPath&& o) noexcept
    : path_(std::move(o.path_)), tmp_(std::move(o.tmp_)) {
  o.tmp_.clear();
}

AtomicPath::~AtomicPath() {
  if (!tmp_.empty()) std::remove(tmp_.c_str());
}

Status AtomicPath::commit() {
  if (tmp_.empty()) return output_error("writing " + path_ + ": output already closed");
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
    const int e = errno;
    std::remove(tmp_.c_str());
    tmp_.clear();
    return output_error("cannot move the finished file into place at " + path_ + ": " +
                        describe_errno(e));
  }
  tmp_.clear();
  return ok_status();
}

}  // namespace bodyskin
