// ByteSource: the one way the readers see a file (private to bodyskin_io).
//
// A file is read in fixed-size chunks into one buffer (1 MiB, grown only for a
// single line or record longer than that, up to kMaxSpan), so memory never
// depends on the file's size. Two views of the same stream:
//   * lines (text formats and the PLY header), numbered from 1;
//   * bytes (binary bodies), with the absolute file offset of the next byte.
// Also here: the number parsers (std::from_chars), the whitespace tokenizer and
// the error-message helpers every reader shares, so that all messages look alike:
//   "<path>: line N: <what>"  or  "<path>: byte offset N: <what>".
#pragma once

#include <charconv>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>

#include "core/result.h"

namespace bodyskin::io {

inline constexpr std::size_t kChunkSize = std::size_t{1} << 20;  // 1 MiB
inline constexpr std::size_t kMaxSpan = std::size_t{16} << 20;   // longest line / record

class ByteSource {
 public:
  // Opens a regular, non-empty file. Errors (kInput):
  //   "cannot open <path>: <strerror>", "<path>: is a directory, not a file",
  //   "<path>: not a regular file (a FIFO): ...", "<path>: file is empty".
  // Never blocks in open(): a FIFO or device is refused, not waited on.
  static Result<ByteSource> open(const std::string& path);

  ByteSource(ByteSource&& other) noexcept;
  ByteSource& operator=(ByteSource&&) = delete;
  ByteSource(const ByteSource&) = delete;
  ~ByteSource();

  const std::string& path() const { return path_; }
  std::uint64_t size() const { return size_; }
  // File offset of the next unread byte.
  std::uint64_t offset() const { return file_pos_ - (end_ - pos_); }
  // Number of the line last returned by next_line (1-based; 0 before the first).
  std::uint64_t line_number() const { return line_; }

  // The next line without its end: "\n", "\r\n" or a lone "\r" (old Mac files). Returns false
  // at the end of the file, or on a read error / over-long line (then failed()).
  // A UTF-8 byte-order mark before the first line is dropped.
  // The view stays valid until the next call that reads.
  bool next_line(std::string_view& line);

  // Binary access: the bytes buffered from offset() on.
  std::size_t available() const { return end_ - pos_; }
  const char* data() const { return buf_.get() + pos_; }
  void consume(std::size_t n) { pos_ += n; }
  // Makes at least n bytes available (n <= kMaxSpan). False when the file ends
  // first, or on a read error (then failed()).
  bool require(std::size_t n);
  // Skips n bytes. False (nothing skipped) when fewer than n bytes remain.
  bool skip(std::uint64_t n);

  bool failed() const { return !error_.empty(); }
  Error error() const { return input_error(error_); }

 private:
  ByteSource(std::string path, int fd, std::uint64_t size);
  void fill();                 // compact, then one read() into the free space
  bool grow(std::size_t min);  // enlarge the buffer (up to kMaxSpan)

  std::string path_;
  int fd_ = -1;
  std::uint64_t size_ = 0;
  std::unique_ptr<char[]> buf_;
  std::size_t cap_ = 0, pos_ = 0, end_ = 0;
  std::uint64_t file_pos_ = 0;  // bytes of the file consumed into the buffer
  std::uint64_t line_ = 0;
  bool eof_ = false;
  // No '\n' in buf_[pos_, end_): set when a search found none, cleared when bytes come in,
  // so that a file of lone-'\r' lines is not searched to the buffer's end for every line.
  bool no_lf_ = false;
  std::string error_;  // full message once failed
};

// ---- messages -------------------------------------------------------------

inline Error line_error(const std::string& path, std::uint64_t line, const std::string& what) {
  return input_error(path + ": line " + std::to_string(line) + ": " + what);
}
inline Error offset_error(const std::string& path, std::uint64_t offset, const std::string& what) {
  return input_error(path + ": byte offset " + std::to_string(offset) + ": " + what);
}
// A token for a message: in quotes, at most 40 characters, non-printables escaped.
std::string quoted(std::string_view s);

// ---- tokens and numbers ---------------------------------------------------

inline bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}
inline std::string_view trim(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && is_space(s[b])) ++b;
  while (e > b && is_space(s[e - 1])) --e;
  return s.substr(b, e - b);
}

// Splits a line at runs of blanks.
class Tokenizer {
 public:
  explicit Tokenizer(std::string_view s) : p_(s.data()), e_(s.data() + s.size()) {}
  bool next(std::string_view& tok) {
    while (p_ < e_ && is_space(*p_)) ++p_;
    if (p_ == e_) return false;
    const char* b = p_;
    while (p_ < e_ && !is_space(*p_)) ++p_;
    tok = std::string_view(b, static_cast<std::size_t>(p_ - b));
    return true;
  }
  std::string_view rest() const { return std::string_view(p_, static_cast<std::size_t>(e_ - p_)); }

 private:
  const char* p_;
  const char* e_;
};

enum class NumStatus { kOk, kNotNumber, kOutOfRange };

// Whole-token parses with from_chars; a leading '+' is accepted (not "+-1").
template <class T>
inline NumStatus parse_number(std::string_view tok, T& v) {
  const char* b = tok.data();
  const char* e = b + tok.size();
  if (b != e && *b == '+') {
    ++b;
    if (b != e && (*b == '-' || *b == '+')) return NumStatus::kNotNumber;
  }
  if (b == e) return NumStatus::kNotNumber;
  std::from_chars_result r;
  if constexpr (std::is_floating_point_v<T>) {
    r = std::from_chars(b, e, v, std::chars_format::general);
  } else {
    r = std::from_chars(b, e, v);
  }
  if (r.ec == std::errc::result_out_of_range)
    return r.ptr == e ? NumStatus::kOutOfRange : NumStatus::kNotNumber;
  if (r.ec != std::errc() || r.ptr != e) return NumStatus::kNotNumber;
  return NumStatus::kOk;
}

// "is not a number" / "is out of range" for a token that failed to parse.
inline std::string number_problem(std::string_view tok, NumStatus st) {
  return quoted(tok) + (st == NumStatus::kOutOfRange ? " is out of range" : " is not a number");
}

// Lower-cased copy (ASCII).
std::string lower(std::string_view s);

// Lower-cased extension with the dot (".ply"), or "" when none.
std::string extension_of(const std::string& path);

}  // namespace bodyskin::io
