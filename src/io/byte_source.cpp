#include "io/byte_source.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace bodyskin::io {

namespace {
std::string file_kind(mode_t mode) {
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a file";
}
}  // namespace

Result<ByteSource> ByteSource::open(const std::string& path) {
  // O_NONBLOCK: open() of a FIFO without a writer (or of some devices) blocks until one
  // comes, for ever; non-blocking, it returns at once and fstat() tells what it is. Only
  // a regular file is read, then in blocking mode again (a regular file's reads never
  // block, but the flag must not leak into them).
  int fd;
  do {
    fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  } while (fd < 0 && errno == EINTR);
  if (fd < 0) return input_error("cannot open " + path + ": " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int e = errno;
    ::close(fd);
    return input_error("cannot open " + path + ": " + std::strerror(e));
  }
  if (S_ISDIR(st.st_mode)) {
    ::close(fd);
    return input_error(path + ": is a directory, not a file");
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    return input_error(path + ": not a regular file (" + file_kind(st.st_mode) +
                       "): a scan must be a file that can be read to its end");
  }
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags < 0 || ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK) != 0) {
    const int e = errno;
    ::close(fd);
    return input_error("cannot open " + path + ": " + std::strerror(e));
  }
  if (st.st_size <= 0) {
    ::close(fd);
    return input_error(path + ": file is empty");
  }
  return ByteSource(path, fd, static_cast<std::uint64_t>(st.st_size));
}

ByteSource::ByteSource(std::string path, int fd, std::uint64_t size)
    : path_(std::move(path)), fd_(fd), size_(size) {
  // A small file gets a small buffer.
  cap_ = static_cast<std::size_t>(
      std::min<std::uint64_t>(kChunkSize, std::max<std::uint64_t>(size, 64)));
  buf_ = std::make_unique<char[]>(cap_);
}

ByteSource::ByteSource(ByteSource&& o) noexcept
    : path_(std::move(o.path_)),
      fd_(o.fd_),
      size_(o.size_),
      buf_(std::move(o.buf_)),
      cap_(o.cap_),
      pos_(o.pos_),
      end_(o.end_),
      file_pos_(o.file_pos_),
      line_(o.line_),
      eof_(o.eof_),
      no_lf_(o.no_lf_),
      error_(std::move(o.error_)) {
  o.fd_ = -1;
}

ByteSource::~ByteSource() {
  if (fd_ >= 0) ::close(fd_);
}

void ByteSource::fill() {
  if (pos_ > 0) {
    if (end_ > pos_) std::memmove(buf_.get(), buf_.get() + pos_, end_ - pos_);
    end_ -= pos_;
    pos_ = 0;
  }
  if (eof_ || end_ == cap_) return;
  for (;;) {
    const ssize_t n = ::read(fd_, buf_.get() + end_, cap_ - end_);
    if (n > 0) {
      end_ += static_cast<std::size_t>(n);
      no_lf_ = false;
      file_pos_ += static_cast<std::uint64_t>(n);
      return;
    }
    if (n == 0) {
      eof_ = true;
      return;
    }
    if (errno == EINTR) continue;
    error_ = path_ + ": byte offset " + std::to_string(file_pos_) +
             ": read error: " + std::strerror(errno);
    eof_ = true;
    return;
  }
}

bool ByteSource::grow(std::size_t min) {
  if (min > kMaxSpan) return false;
  std::size_t cap = cap_;
  while (cap < min) cap *= 2;
  cap = std::min(cap, kMaxSpan);
  auto nb = std::make_unique<char[]>(cap);
  if (end_ > pos_) std::memcpy(nb.get(), buf_.get() + pos_, end_ - pos_);
  end_ -= pos_;
  pos_ = 0;
  buf_ = std::move(nb);
  cap_ = cap;
  return true;
}

bool ByteSource::next_line(std::string_view& line) {
  std::size_t scanned = 0;  // bytes from pos_ already searched for a line end
  for (;;) {
    const char* base = buf_.get();
    const char* from = base + pos_ + scanned;
    const char* stop = base + end_;
    const char* lf =
        no_lf_ ? nullptr : static_cast<const char*>(std::memchr(from, '\n', stop - from));
    if (!lf) no_lf_ = true;  // [pos_, from) had no line end either
    // A '\r' before the '\n' ends the line: "\r\n", or a lone '\r' (old Mac files).
    const char* cr = static_cast<const char*>(std::memchr(from, '\r', (lf ? lf : stop) - from));
    const bool cr_at_end = cr && cr + 1 == stop && !eof_;  // its '\n' may not be read yet
    std::size_t len = 0, next = 0;
    if (cr && !cr_at_end) {
      len = static_cast<std::size_t>(cr - (base + pos_));
      next = pos_ + len + 1 + (cr + 1 < stop && cr[1] == '\n' ? 1 : 0);
    } else if (lf && !cr) {
      len = static_cast<std::size_t>(lf - (base + pos_));
      next = pos_ + len + 1;
    } else if (eof_) {
      if (pos_ == end_ || failed()) return false;
      len = end_ - pos_;
      next = end_;
    } else {
      scanned = cr_at_end ? static_cast<std::size_t>(cr - (base + pos_)) : end_ - pos_;
      if (pos_ == 0 && end_ == cap_) {
        if (!grow(cap_ * 2)) {
          error_ = path_ + ": line " + std::to_string(line_ + 1) + ": line is longer than " +
                   std::to_string(kMaxSpan) + " bytes";
          eof_ = true;
          return false;
        }
      }
      fill();
      if (failed()) return false;
      continue;
    }
    std::size_t skip_bom = 0;
    if (line_ == 0 && len >= 3 && std::memcmp(base + pos_, "\xEF\xBB\xBF", 3) == 0) skip_bom = 3;
    line = std::string_view(base + pos_ + skip_bom, len - skip_bom);
    pos_ = next;
    ++line_;
    return true;
  }
}

bool ByteSource::require(std::size_t n) {
  while (end_ - pos_ < n) {
    if (eof_) return false;
    if (n > cap_ && !grow(n)) {
      error_ = path_ + ": byte offset " + std::to_string(offset()) + ": a record of " +
               std::to_string(n) + " bytes is larger than the limit of " + std::to_string(kMaxSpan);
      eof_ = true;
      return false;
    }
    fill();
    if (failed()) return false;
  }
  return true;
}

bool ByteSource::skip(std::uint64_t n) {
  if (n <= available()) {
    pos_ += static_cast<std::size_t>(n);
    return true;
  }
  const std::uint64_t target = offset() + n;
  if (target > size_ || target < n) return false;
  if (::lseek(fd_, static_cast<off_t>(target), SEEK_SET) < 0) {
    error_ = path_ + ": byte offset " + std::to_string(offset()) +
             ": seek failed: " + std::strerror(errno);
    eof_ = true;
    return false;
  }
  pos_ = end_ = 0;
  no_lf_ = false;
  file_pos_ = target;
  eof_ = false;
  return true;
}

std::string quoted(std::string_view s) {
  static const char* hex = "0123456789abcdef";
  std::string out = "'";
  const std::size_t n = std::min<std::size_t>(s.size(), 40);
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  if (s.size() > n) out += "...";
  out += "'";
  return out;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return out;
}

std::string extension_of(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  const std::size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  return lower(std::string_view(path).substr(dot));
}

}  // namespace bodyskin::io
