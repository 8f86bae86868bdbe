// read_text_columns: XYZ / ASC / PTS / CSV / TXT point columns, streamed by line.
//
// Layout, decided once from the top of the file:
//   * blank lines and comment lines ('#' or '//') are skipped anywhere;
//   * a first line holding one whole number is a point count (PTS); it must
//     match the rows that follow. At the end of a block, another count line
//     may start the next block (Leica PTS files with several scans);
//   * an optional header of names (first field not a number) maps columns by
//     name: x, y, z required; intensity / confidence / scalar_intensity / quality
//     optional (first present wins); case-insensitive, quotes stripped;
//   * the first data row decides the separator: ',' if it has one, else blanks;
//     every row must then use it and have as many columns as that row;
//   * without a header: columns 0..2 are x y z, column 3 (if any) the intensity.
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "io/byte_source.h"
#include "io/scan_reader.h"

namespace bodyskin {
namespace {

using io::line_error;
using io::NumStatus;
using io::parse_number;
using io::quoted;

enum class Sep { kComma, kBlank };
enum Role : unsigned char { kOther = 0, kX = 1, kY = 2, kZ = 3, kIntensity = 4 };

bool is_comment(std::string_view line) {
  return line[0] == '#' || (line.size() >= 2 && line[0] == '/' && line[1] == '/');
}

// One whole number and nothing else (a PTS count line).
bool single_count(std::string_view line, std::uint64_t& n) {
  for (char c : line) {
    if (io::is_space(c) || c == ',') return false;
  }
  return parse_number(line, n) == NumStatus::kOk;
}

// Splits a row for the header / first-row analysis (not the hot path).
std::vector<std::string_view> split_fields(std::string_view line, Sep sep) {
  std::vector<std::string_view> out;
  if (sep == Sep::kComma) {
    std::size_t b = 0;
    for (;;) {
      const std::size_t c = line.find(',', b);
      out.push_back(
          io::trim(line.substr(b, c == std::string_view::npos ? std::string_view::npos : c - b)));
      if (c == std::string_view::npos) break;
      b = c + 1;
    }
  } else {
    io::Tokenizer tk(line);
    std::string_view tok;
    while (tk.next(tok)) out.push_back(tok);
  }
  return out;
}

std::string strip_quotes(std::string_view s) {
  if (s.size() >= 2 &&
      ((s.front() == '"' && s.back() == '"') || (s.front() == '\'' && s.back() == '\''))) {
    s = s.substr(1, s.size() - 2);
  }
  return io::lower(io::trim(s));
}

std::string sep_name(Sep s) { return s == Sep::kComma ? "','" : "blanks"; }

class ColumnReader {
 public:
  ColumnReader(io::ByteSource& src, PointCloud& cloud)
      : src_(src), path_(src.path()), cloud_(cloud) {}

  Status run();

 private:
  Status analyse_header(std::string_view line, std::uint64_t ln);
  Status start_rows(std::string_view line, std::uint64_t ln);
  Status row(std::string_view line, std::uint64_t ln);
  NumStatus field(std::string_view tok, std::size_t col, double* xyz, float& inten);
  Error bad_field(std::string_view tok, std::size_t col, std::uint64_t ln, NumStatus st) const;
  Error mixed(std::uint64_t ln) const {
    return line_error(path_, ln,
                      "mixed separators: expected " + sep_name(sep_) +
                          " between columns as on line " + std::to_string(first_row_line_));
  }

  io::ByteSource& src_;
  const std::string& path_;
  PointCloud& cloud_;

  bool seen_line_ = false;
  bool have_count_ = false;
  std::uint64_t promised_ = 0, count_line_ = 0, block_points_ = 0;
  bool have_header_ = false;
  std::uint64_t header_line_ = 0;
  std::vector<std::string> names_;
  bool rows_started_ = false;
  Sep sep_ = Sep::kBlank;
  std::size_t ncols_ = 0;
  std::uint64_t first_row_line_ = 0;
  std::vector<Role> roles_;
  bool want_i_ = false;
};

Status ColumnReader::analyse_header(std::string_view line, std::uint64_t ln) {
  const Sep sep = line.find(',') != std::string_view::npos ? Sep::kComma : Sep::kBlank;
  const auto fields = split_fields(line, sep);
  names_.clear();
  for (std::string_view f : fields) names_.push_back(strip_quotes(f));
  roles_.assign(names_.size(), kOther);
  auto find = [&](std::string_view n) -> int {
    for (std::size_t i = 0; i < names_.size(); ++i) {
      if (names_[i] == n) return static_cast<int>(i);
    }
    return -1;
  };
  const char* axis[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    const int i = find(axis[a]);
    if (i < 0) {
      return line_error(path_, ln,
                        "the header " + quoted(line) + " names no '" + axis[a] +
                            "' column (a header needs x, y and z)");
    }
    roles_[i] = static_cast<Role>(kX + a);
  }
  for (const char* n : {"intensity", "confidence", "scalar_intensity", "quality"}) {
    const int i = find(n);
    if (i >= 0) {
      roles_[i] = kIntensity;
      want_i_ = true;
      break;
    }
  }
  have_header_ = true;
  header_line_ = ln;
  return ok_status();
}

Status ColumnReader::start_rows(std::string_view line, std::uint64_t ln) {
  sep_ = line.find(',') != std::string_view::npos ? Sep::kComma : Sep::kBlank;
  ncols_ = split_fields(line, sep_).size();
  first_row_line_ = ln;
  if (ncols_ < 3) {
    return line_error(path_, ln,
                      std::to_string(ncols_) + (ncols_ == 1 ? " column" : " columns") +
                          ": a point needs at least 3 (x y z)");
  }
  if (have_header_) {
    if (ncols_ != names_.size()) {
      return line_error(path_, ln,
                        std::to_string(ncols_) + " columns but the header on line " +
                            std::to_string(header_line_) + " names " +
                            std::to_string(names_.size()));
    }
  } else {
    roles_.assign(ncols_, kOther);
    roles_[0] = kX;
    roles_[1] = kY;
    roles_[2] = kZ;
    if (ncols_ >= 4) {
      roles_[3] = kIntensity;
      want_i_ = true;
    }
  }
  // Reserve no more than the file could hold (a row is at least 6 bytes: "0 0 0\n").
  std::uint64_t cap = src_.size() / 6;
  if (have_count_ && promised_ < cap) cap = promised_;
  cloud_.positions.reserve(static_cast<std::size_t>(cap));
  if (want_i_) cloud_.intensity.reserve(static_cast<std::size_t>(cap));
  rows_started_ = true;
  return ok_status();
}

Error ColumnReader::bad_field(std::string_view tok, std::size_t col, std::uint64_t ln,
                              NumStatus st) const {
  std::string name;
  if (have_header_ && col < names_.size()) {
    name = " (" + names_[col] + ")";
  } else if (col < roles_.size() && roles_[col] != kOther) {
    static const char* kNames[] = {"", "x", "y", "z", "intensity"};
    name = std::string(" (") + kNames[roles_[col]] + ")";
  }
  if (tok.empty())
    return line_error(path_, ln, "column " + std::to_string(col + 1) + name + " is empty");
  return line_error(
      path_, ln, "column " + std::to_string(col + 1) + name + ": " + io::number_problem(tok, st));
}

inline NumStatus ColumnReader::field(std::string_view tok, std::size_t col, double* xyz,
                                     float& inten) {
  const Role r = roles_[col];
  if (r == kIntensity) return parse_number(tok, inten);
  double d = 0.0;
  const NumStatus st = parse_number(tok, d);
  if (r != kOther) xyz[r - kX] = d;
  return st;
}

Status ColumnReader::row(std::string_view line, std::uint64_t ln) {
  double xyz[3] = {0, 0, 0};
  float inten = 0.0f;
  std::size_t col = 0;
  auto count_error = [&](std::size_t got) {
    return line_error(path_, ln,
                      std::to_string(got) + (got == 1 ? " column" : " columns") + ", expected " +
                          std::to_string(ncols_) + " as on line " +
                          std::to_string(first_row_line_));
  };
  if (sep_ == Sep::kBlank) {
    if (std::memchr(line.data(), ',', line.size()) != nullptr) [[unlikely]] {
      return line_error(path_, ln,
                        "mixed separators: expected blanks between columns as on line " +
                            std::to_string(first_row_line_) + ", found ','");
    }
    io::Tokenizer tk(line);
    std::string_view tok;
    while (tk.next(tok)) {
      if (col >= ncols_) [[unlikely]] {
        std::size_t n = col + 1;
        while (tk.next(tok)) ++n;
        return count_error(n);
      }
      const NumStatus st = field(tok, col, xyz, inten);
      if (st != NumStatus::kOk) [[unlikely]]
        return bad_field(tok, col, ln, st);
      ++col;
    }
    if (col != ncols_) [[unlikely]]
      return count_error(col);
  } else {
    const char* p = line.data();
    const char* e = p + line.size();
    if (std::memchr(p, ',', line.size()) == nullptr) [[unlikely]]
      return mixed(ln);
    for (;;) {
      const char* c =
          static_cast<const char*>(std::memchr(p, ',', static_cast<std::size_t>(e - p)));
      const char* fe = c ? c : e;
      std::string_view tok = io::trim(std::string_view(p, static_cast<std::size_t>(fe - p)));
      for (char ch : tok) {
        if (io::is_space(ch)) [[unlikely]]
          return mixed(ln);
      }
      if (col >= ncols_) [[unlikely]] {
        std::size_t n = col + 1;
        for (const char* q = fe; q < e; ++q) n += *q == ',';
        return count_error(n);
      }
      const NumStatus st = field(tok, col, xyz, inten);
      if (st != NumStatus::kOk) [[unlikely]]
        return bad_field(tok, col, ln, st);
      ++col;
      if (!c) break;
      p = c + 1;
    }
    if (col != ncols_) [[unlikely]]
      return count_error(col);
  }
  if (!std::isfinite(xyz[0]) || !std::isfinite(xyz[1]) || !std::isfinite(xyz[2])) [[unlikely]] {
    return line_error(
        path_, ln,
        "point " + std::to_string(cloud_.positions.size()) + " has a non-finite coordinate");
  }
  cloud_.positions.emplace_back(xyz[0], xyz[1], xyz[2]);
  if (want_i_) cloud_.intensity.push_back(inten);
  ++block_points_;
  return ok_status();
}

Status ColumnReader::run() {
  std::string_view raw;
  while (src_.next_line(raw)) {
    const std::string_view line = io::trim(raw);
    if (line.empty() || is_comment(line)) continue;
    const std::uint64_t ln = src_.line_number();
    std::uint64_t n = 0;
    if (!seen_line_) {
      seen_line_ = true;
      if (single_count(line, n)) {
        have_count_ = true;
        promised_ = n;
        count_line_ = ln;
        continue;
      }
    }
    if (have_count_ && block_points_ == promised_ && rows_started_) {
      // A complete block: only a new count line may follow.
      if (single_count(line, n)) {
        promised_ = n;
        count_line_ = ln;
        block_points_ = 0;
        continue;
      }
      return line_error(path_, ln,
                        "more points than the " + std::to_string(promised_) +
                            " promised by the count on line " + std::to_string(count_line_));
    }
    if (!rows_started_) {
      const Sep sep = line.find(',') != std::string_view::npos ? Sep::kComma : Sep::kBlank;
      const auto fields = split_fields(line, sep);
      double d;
      if (!have_header_ && !fields.empty() && parse_number(fields[0], d) == NumStatus::kNotNumber) {
        BODYSKIN_RETURN_IF_ERROR(analyse_header(line, ln));
        continue;
      }
      BODYSKIN_RETURN_IF_ERROR(start_rows(line, ln));
      if (have_count_ && promised_ == 0) {
        return line_error(
            path_, ln,
            "more points than the 0 promised by the count on line " + std::to_string(count_line_));
      }
    }
    BODYSKIN_RETURN_IF_ERROR(row(line, ln));
  }
  if (src_.failed()) return src_.error();
  const std::uint64_t last = src_.line_number();
  if (have_count_ && block_points_ != promised_) {
    return line_error(path_, last,
                      "the count on line " + std::to_string(count_line_) + " promises " +
                          std::to_string(promised_) + " points but the file ends after " +
                          std::to_string(block_points_));
  }
  if (cloud_.positions.empty()) {
    return line_error(path_, last,
                      have_header_ ? "a header but no points" : "the file has no points");
  }
  return ok_status();
}

}  // namespace

Result<PointCloud> read_text_columns(const std::string& path) {
  auto opened = io::ByteSource::open(path);
  BODYSKIN_TRY(opened);
  PointCloud cloud;
  ColumnReader reader(opened.value(), cloud);
  Status st = reader.run();
  BODYSKIN_TRY(st);
  return cloud;
}

}  // namespace bodyskin
