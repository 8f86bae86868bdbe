// read_pcd: the Point Cloud Library's PCD format, ascii, binary and binary_compressed.
//
// Format (PCL's pcd_io.cpp and its "PCD file format" page): a text header of keyword
// lines, '#' comments allowed,
//   VERSION 0.7 | FIELDS x y z ... | SIZE 4 4 4 ... | TYPE F F F ... | COUNT 1 1 1 ...
//   WIDTH w | HEIGHT h | VIEWPOINT tx ty tz qw qx qy qz | POINTS w*h | DATA <kind>
// and the data right after the DATA line:
//   ascii              one line per point, each field's COUNT values;
//   binary             w*h records of sum(SIZE*COUNT) bytes, little-endian, field by field
//                      inside a record (array of structures);
//   binary_compressed  uint32 compressed size, uint32 uncompressed size, then one LZF block
//                      (liblzf) that holds the fields one after the other, each for all
//                      points (structure of arrays); PCL leaves the "_" padding fields out.
// A field's TYPE is F (float), I (signed) or U (unsigned) and its SIZE 1, 2, 4 or 8 bytes.
// PCL writes NaN for the missing pixels of organized clouds (HEIGHT > 1): those points are
// dropped and counted (PcdStats::non_finite), not refused as the other readers refuse them.
//
// Sizes are checked against the file before anything is allocated: binary records against
// the bytes left, the LZF block against the file and against LZF's best ratio (88:1, a
// 3-byte back-reference that copies 264 bytes), so a header promising 10^12 points fails
// at once.
#include <lzf.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "io/byte_source.h"
#include "io/scan_reader.h"

namespace bodyskin {
// Named, inside the anonymous one: the io library is a unity build, and ply_reader.cpp's
// anonymous namespace has its own Header, Field and kMaxCount.
namespace pcd {
namespace {

using io::ByteSource;
using io::line_error;
using io::NumStatus;
using io::offset_error;
using io::parse_number;
using io::quoted;
using io::Tokenizer;

// Header counts (WIDTH, HEIGHT, POINTS) above this are refused, as PLY's are.
constexpr std::uint64_t kMaxCount = std::uint64_t{1} << 40;
// A field's COUNT: PCL's largest descriptors (e.g. SHOT, 1344 floats) with room to spare.
constexpr std::uint64_t kMaxFieldCount = std::uint64_t{1} << 20;
// The most bytes one byte of an LZF stream can decompress to (see the head comment).
constexpr std::uint64_t kLzfMaxRatio = 88;

enum class Scalar : std::uint8_t { kI8, kU8, kI16, kU16, kI32, kU32, kI64, kU64, kF32, kF64 };

// TYPE and SIZE as a scalar type; false for a pair no PCL type has (F1, F2), which is
// only skipped (PCL's own writer once emitted "_" fields as F 1).
bool scalar_of(char type, int size, Scalar& s) {
  switch (type) {
    case 'F':
      if (size == 4) s = Scalar::kF32;
      if (size == 8) s = Scalar::kF64;
      return size == 4 || size == 8;
    case 'I':
      s = size == 1   ? Scalar::kI8
          : size == 2 ? Scalar::kI16
          : size == 4 ? Scalar::kI32
                      : Scalar::kI64;
      return true;
    case 'U':
      s = size == 1   ? Scalar::kU8
          : size == 2 ? Scalar::kU16
          : size == 4 ? Scalar::kU32
                      : Scalar::kU64;
      return true;
  }
  return false;
}

struct Field {
  std::string name;
  char type = 'F';
  int size = 4;
  std::uint64_t count = 1;
  std::uint64_t bytes() const { return static_cast<std::uint64_t>(size) * count; }
};

enum class DataKind { kAscii, kBinary, kBinaryCompressed };

const char* data_name(DataKind d) {
  switch (d) {
    case DataKind::kAscii:
      return "ascii";
    case DataKind::kBinary:
      return "binary";
    case DataKind::kBinaryCompressed:
      return "binary_compressed";
  }
  return "";
}

struct Header {
  std::vector<Field> fields;
  std::uint64_t fields_line = 0;
  std::uint64_t width = 0, height = 0, points = 0;
  std::uint64_t data_line = 0;
  DataKind data = DataKind::kAscii;
};

// Where the reader's four fields are (indices into Header::fields) and their types.
struct Layout {
  int xyz[3] = {-1, -1, -1};
  int intensity = -1;
  Scalar type[4] = {Scalar::kF32, Scalar::kF32, Scalar::kF32, Scalar::kF32};  // x y z i
};

// ---- header -----------------------------------------------------------------

// One header line's state while the header is read.
struct HeaderParser {
  ByteSource& src;
  const std::string& path;
  Header h;
  std::uint64_t width_line = 0, height_line = 0, points_line = 0;
  bool have_size = false, have_type = false, have_count = false, have_version = false,
       have_viewpoint = false;

  Error at(std::uint64_t ln, const std::string& what) const { return line_error(path, ln, what); }

  // The values of a SIZE / TYPE / COUNT line, one per field.
  Result<std::vector<std::string_view>> per_field(std::string_view kw, Tokenizer& tk,
                                                  std::uint64_t ln) const {
    if (h.fields.empty()) return at(ln, std::string(kw) + " line before the FIELDS line");
    std::vector<std::string_view> v;
    std::string_view tok;
    while (tk.next(tok)) v.push_back(tok);
    if (v.size() != h.fields.size()) {
      return at(ln, std::string(kw) + " has " + std::to_string(v.size()) +
                        " values but FIELDS on line " + std::to_string(h.fields_line) + " names " +
                        std::to_string(h.fields.size()) + " fields");
    }
    return v;
  }

  Status once(bool& seen, std::string_view kw, std::uint64_t ln) const {
    if (seen) return at(ln, "a second " + std::string(kw) + " line");
    seen = true;
    return ok_status();
  }

  Status count_line(std::string_view kw, Tokenizer& tk, std::uint64_t ln, std::uint64_t& value,
                    std::uint64_t& seen_line) const {
    if (seen_line != 0) return at(ln, "a second " + std::string(kw) + " line");
    std::string_view tok, extra;
    if (!tk.next(tok) || tk.next(extra)) {
      return at(ln, "bad " + std::string(kw) + " line (expected '" + std::string(kw) + " N')");
    }
    if (parse_number(tok, value) != NumStatus::kOk) {
      return at(ln, std::string(kw) + " " + quoted(tok) + " is not a whole number from 0 to 2^40");
    }
    if (value > kMaxCount) {
      return at(ln, std::string(kw) + " " + std::to_string(value) + " exceeds the limit of 2^40 (" +
                        std::to_string(kMaxCount) + ")");
    }
    seen_line = ln;
    return ok_status();
  }

  Status keyword(std::string_view kw, Tokenizer& tk, std::uint64_t ln);
  Status finish(std::uint64_t ln);
  Result<Header> run();
};

Status HeaderParser::keyword(std::string_view kw, Tokenizer& tk, std::uint64_t ln) {
  std::string_view tok;
  if (kw == "VERSION") return once(have_version, kw, ln);  // 0.5 to 0.7 read alike
  if (kw == "FIELDS" || kw == "COLUMNS") {                 // COLUMNS: PCD 0.5
    if (!h.fields.empty()) return at(ln, "a second FIELDS line");
    while (tk.next(tok)) h.fields.push_back(Field{std::string(tok)});
    if (h.fields.empty()) return at(ln, "FIELDS names no field");
    h.fields_line = ln;
    return ok_status();
  }
  if (kw == "SIZE") {
    BODYSKIN_RETURN_IF_ERROR(once(have_size, kw, ln));
    auto v = per_field(kw, tk, ln);
    BODYSKIN_TRY(v);
    for (std::size_t i = 0; i < v->size(); ++i) {
      const std::string_view s = (*v)[i];
      if (s != "1" && s != "2" && s != "4" && s != "8") {
        return at(ln, "field '" + h.fields[i].name + "' has SIZE " + quoted(s) +
                          " (expected 1, 2, 4 or 8 bytes)");
      }
      h.fields[i].size = s[0] - '0';
    }
    return ok_status();
  }
  if (kw == "TYPE") {
    BODYSKIN_RETURN_IF_ERROR(once(have_type, kw, ln));
    auto v = per_field(kw, tk, ln);
    BODYSKIN_TRY(v);
    for (std::size_t i = 0; i < v->size(); ++i) {
      const std::string_view t = (*v)[i];
      if (t != "F" && t != "I" && t != "U") {
        return at(
            ln, "field '" + h.fields[i].name + "' has TYPE " + quoted(t) + " (expected F, I or U)");
      }
      h.fields[i].type = t[0];
    }
    return ok_status();
  }
  if (kw == "COUNT") {
    BODYSKIN_RETURN_IF_ERROR(once(have_count, kw, ln));
    auto v = per_field(kw, tk, ln);
    BODYSKIN_TRY(v);
    for (std::size_t i = 0; i < v->size(); ++i) {
      std::uint64_t n = 0;
      if (parse_number((*v)[i], n) != NumStatus::kOk || n == 0 || n > kMaxFieldCount) {
        return at(ln, "field '" + h.fields[i].name + "' has COUNT " + quoted((*v)[i]) +
                          " (expected a whole number from 1 to 2^20)");
      }
      h.fields[i].count = n;
    }
    return ok_status();
  }
  if (kw == "WIDTH") return count_line(kw, tk, ln, h.width, width_line);
  if (kw == "HEIGHT") return count_line(kw, tk, ln, h.height, height_line);
  if (kw == "POINTS") return count_line(kw, tk, ln, h.points, points_line);
  if (kw == "VIEWPOINT") {  // the sensor pose; PCL does not apply it to the points either
    BODYSKIN_RETURN_IF_ERROR(once(have_viewpoint, kw, ln));
    int n = 0;
    double d;
    while (tk.next(tok)) {
      if (parse_number(tok, d) != NumStatus::kOk)
        return at(ln, "VIEWPOINT value " + quoted(tok) + " is not a number");
      ++n;
    }
    if (n != 7)
      return at(
          ln, "VIEWPOINT has " + std::to_string(n) + " values (expected 7: tx ty tz qw qx qy qz)");
    return ok_status();
  }
  return at(ln, "unknown header keyword " + quoted(kw));
}

// The DATA line on `ln` ends the header: the sizes must agree.
Status HeaderParser::finish(std::uint64_t ln) {
  h.data_line = ln;
  if (h.fields.empty()) return at(ln, "the header has no FIELDS line");
  if (!have_size) return at(ln, "the header has no SIZE line");
  if (!have_type) return at(ln, "the header has no TYPE line");
  // As PCL: no WIDTH/HEIGHT means an unorganized cloud of POINTS points; no HEIGHT, one row.
  if (width_line == 0 && height_line != 0) return at(height_line, "HEIGHT given but no WIDTH line");
  if (width_line == 0 && points_line == 0) return at(ln, "the header has neither WIDTH nor POINTS");
  if (width_line == 0) h.width = h.points;
  if (height_line == 0) h.height = 1;
  const bool overflow = h.height != 0 && h.width > kMaxCount / h.height;
  const std::uint64_t product = overflow ? 0 : h.width * h.height;
  if (points_line == 0) {
    if (overflow) return at(height_line, "WIDTH x HEIGHT exceeds the limit of 2^40 points");
    h.points = product;
  } else if (overflow || product != h.points) {
    return at(points_line, "POINTS " + std::to_string(h.points) + " but WIDTH x HEIGHT is " +
                               std::to_string(h.width) + " x " + std::to_string(h.height) +
                               (overflow ? "" : " = " + std::to_string(product)));
  }
  return ok_status();
}

Result<Header> HeaderParser::run() {
  std::string_view line;
  while (src.next_line(line)) {
    const std::uint64_t ln = src.line_number();
    Tokenizer tk(line);
    std::string_view kw;
    if (!tk.next(kw) || kw[0] == '#') continue;  // blank line or comment
    if (kw == "DATA") {
      std::string_view kind, extra;
      if (!tk.next(kind) || tk.next(extra)) {
        return at(ln, "bad DATA line " + quoted(line) +
                          " (expected 'DATA ascii|binary|binary_compressed')");
      }
      if (kind == "ascii") {
        h.data = DataKind::kAscii;
      } else if (kind == "binary") {
        h.data = DataKind::kBinary;
      } else if (kind == "binary_compressed") {
        h.data = DataKind::kBinaryCompressed;
      } else {
        return at(ln, "unknown DATA kind " + quoted(kind) +
                          " (expected ascii, binary or binary_compressed)");
      }
      BODYSKIN_RETURN_IF_ERROR(finish(ln));
      return h;
    }
    if (ln == 1 && kw != "VERSION" && kw != "FIELDS" && kw != "COLUMNS") {
      return at(ln, "not a PCD file: the first line is " + quoted(line) +
                        ", expected a '#' comment, VERSION or FIELDS");
    }
    BODYSKIN_RETURN_IF_ERROR(keyword(kw, tk, ln));
  }
  if (src.failed()) return src.error();
  return at(src.line_number(), "missing DATA line: the file ends inside the header");
}

Result<Layout> layout_of(const std::string& path, const Header& h) {
  Layout lay;
  auto find = [&](std::string_view name) {
    for (std::size_t i = 0; i < h.fields.size(); ++i) {
      if (h.fields[i].name == name) return static_cast<int>(i);
    }
    return -1;
  };
  static const char* kAxes[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    const int i = find(kAxes[a]);
    if (i < 0) {
      return line_error(
          path, h.fields_line,
          std::string("FIELDS has no '") + kAxes[a] + "' (a PCD scan needs x, y and z)");
    }
    const Field& f = h.fields[i];
    if (f.count != 1) {
      return line_error(path, h.fields_line,
                        std::string("field '") + kAxes[a] + "' has COUNT " +
                            std::to_string(f.count) + " (expected 1)");
    }
    if (!scalar_of(f.type, f.size, lay.type[a])) {
      return line_error(path, h.fields_line,
                        std::string("field '") + kAxes[a] + "' is " + f.type +
                            std::to_string(f.size) + ", not a number type (F4, F8, I1-I8, U1-U8)");
    }
    lay.xyz[a] = i;
  }
  for (const char* name : {"intensity", "confidence", "scalar_intensity", "quality"}) {
    const int i = find(name);
    if (i >= 0 && h.fields[i].count == 1 &&
        scalar_of(h.fields[i].type, h.fields[i].size, lay.type[3])) {
      lay.intensity = i;
      break;
    }
  }
  return lay;
}

// ---- values -------------------------------------------------------------------

template <class T>
inline T load_le(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) {
    if constexpr (sizeof(T) == 2) v = __builtin_bswap16(v);
    if constexpr (sizeof(T) == 4) v = __builtin_bswap32(v);
    if constexpr (sizeof(T) == 8) v = __builtin_bswap64(v);
  }
  return v;
}

inline double load_as_double(const char* p, Scalar s) {
  switch (s) {
    case Scalar::kI8:
      return static_cast<std::int8_t>(*p);
    case Scalar::kU8:
      return static_cast<std::uint8_t>(*p);
    case Scalar::kI16:
      return static_cast<std::int16_t>(load_le<std::uint16_t>(p));
    case Scalar::kU16:
      return load_le<std::uint16_t>(p);
    case Scalar::kI32:
      return static_cast<std::int32_t>(load_le<std::uint32_t>(p));
    case Scalar::kU32:
      return load_le<std::uint32_t>(p);
    case Scalar::kI64:
      return static_cast<double>(static_cast<std::int64_t>(load_le<std::uint64_t>(p)));
    case Scalar::kU64:
      return static_cast<double>(load_le<std::uint64_t>(p));
    case Scalar::kF32:
      return std::bit_cast<float>(load_le<std::uint32_t>(p));
    case Scalar::kF64:
      return std::bit_cast<double>(load_le<std::uint64_t>(p));
  }
  return 0.0;
}

// Intensity keeps float precision exactly when stored as float.
inline float load_as_float(const char* p, Scalar s) {
  if (s == Scalar::kF32) return std::bit_cast<float>(load_le<std::uint32_t>(p));
  return static_cast<float>(load_as_double(p, s));
}

// Appends one point unless a coordinate is non-finite (then counted).
struct Sink {
  PointCloud& cloud;
  bool want_i;
  std::uint64_t non_finite = 0;

  void add(double x, double y, double z, float inten) {
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) [[unlikely]] {
      ++non_finite;
      return;
    }
    cloud.positions.emplace_back(x, y, z);
    if (want_i) cloud.intensity.push_back(inten);
  }
};

std::string ends_at(const ByteSource& src) {
  return "the file ends at byte offset " + std::to_string(src.size());
}

// "header promises N points (B bytes from byte offset O) but the file ends at ...".
Error promises_more(const ByteSource& src, const Header& h, std::uint64_t start, bool overflow,
                    std::uint64_t bytes, const std::string& what) {
  return offset_error(src.path(), start,
                      "header promises " + std::to_string(h.points) + " points (" +
                          (overflow ? std::string("more than 2^64") : std::to_string(bytes)) +
                          " bytes of " + what + " from byte offset " + std::to_string(start) +
                          ") but " + ends_at(src));
}

// ---- ascii --------------------------------------------------------------------

Status read_ascii(ByteSource& src, const Header& h, const Layout& lay, Sink& sink) {
  const std::string& path = src.path();
  // Which value of a row each kept field is: its column (fields before it may have COUNT > 1).
  std::vector<int> role;  // per column: 0 x, 1 y, 2 z, 3 intensity, -1 skipped
  std::vector<int> column_field;
  for (std::size_t fi = 0; fi < h.fields.size(); ++fi) {
    int r = -1;
    for (int k = 0; k < 3; ++k) r = lay.xyz[k] == static_cast<int>(fi) ? k : r;
    if (lay.intensity == static_cast<int>(fi)) r = 3;
    for (std::uint64_t c = 0; c < h.fields[fi].count; ++c) {
      role.push_back(r);
      column_field.push_back(static_cast<int>(fi));
    }
  }
  const std::size_t ncols = role.size();
  const std::uint64_t cap = std::min<std::uint64_t>(h.points, src.size() / 6);  // "0 0 0\n"
  sink.cloud.positions.reserve(static_cast<std::size_t>(cap));
  if (sink.want_i) sink.cloud.intensity.reserve(static_cast<std::size_t>(cap));

  std::string_view line, tok;
  std::uint64_t k = 0;
  while (src.next_line(line)) {
    const std::uint64_t ln = src.line_number();
    Tokenizer tk(line);
    if (!tk.next(tok)) continue;  // blank line
    if (k == h.points) {
      return line_error(path, ln,
                        "more data lines than the " + std::to_string(h.points) +
                            " points the header promises (POINTS / WIDTH x HEIGHT)");
    }
    double v[3] = {0, 0, 0};
    float inten = 0.0f;
    std::size_t col = 0;
    do {
      if (col == ncols) {
        std::size_t n = col + 1;
        while (tk.next(tok)) ++n;
        return line_error(path, ln,
                          "point " + std::to_string(k) + " has " + std::to_string(n) +
                              " values, more than the header's " + std::to_string(ncols));
      }
      const int r = role[col];
      NumStatus st;
      if (r == 3 || (r >= 0 && lay.type[r] == Scalar::kF32)) {
        float f = 0.0f;
        st = parse_number(tok, f);
        if (r == 3)
          inten = f;
        else
          v[r] = f;
      } else {
        double d = 0.0;
        st = parse_number(tok, d);
        if (r >= 0) v[r] = d;
      }
      if (st != NumStatus::kOk) [[unlikely]] {
        return line_error(path, ln,
                          "column " + std::to_string(col + 1) + " (field '" +
                              h.fields[column_field[col]].name +
                              "'): " + io::number_problem(tok, st));
      }
      ++col;
    } while (tk.next(tok));
    if (col != ncols) {
      return line_error(path, ln,
                        "point " + std::to_string(k) + " has too few values: field '" +
                            h.fields[column_field[col]].name + "' is missing (" +
                            std::to_string(col) + " of " + std::to_string(ncols) + " values)");
    }
    sink.add(v[0], v[1], v[2], inten);
    ++k;
  }
  if (src.failed()) return src.error();
  if (k != h.points) {
    return line_error(path, src.line_number(),
                      "header promises " + std::to_string(h.points) +
                          " points but the file has only " + std::to_string(k) + " data lines");
  }
  return ok_status();
}

// ---- binary -------------------------------------------------------------------

// Byte offsets of the kept fields inside a record (binary) or a block (compressed).
struct Offsets {
  std::uint64_t at[4] = {0, 0, 0, 0};  // x y z intensity
};

Status read_binary(ByteSource& src, const Header& h, const Layout& lay, Sink& sink) {
  std::uint64_t rec64 = 0;
  Offsets off;
  for (std::size_t fi = 0; fi < h.fields.size(); ++fi) {
    for (int k = 0; k < 3; ++k) {
      if (lay.xyz[k] == static_cast<int>(fi)) off.at[k] = rec64;
    }
    if (lay.intensity == static_cast<int>(fi)) off.at[3] = rec64;
    rec64 += h.fields[fi].bytes();
  }
  const std::uint64_t start = src.offset();
  const bool overflow = h.points > std::numeric_limits<std::uint64_t>::max() / rec64;
  const std::uint64_t bytes = overflow ? 0 : h.points * rec64;
  if (overflow || bytes > src.size() - start) {
    return promises_more(src, h, start, overflow, bytes, std::to_string(rec64) + "-byte records");
  }
  if (rec64 > io::kMaxSpan) {
    return offset_error(src.path(), start,
                        "a point record of " + std::to_string(rec64) + " bytes is too large");
  }
  const std::size_t rec = static_cast<std::size_t>(rec64);
  sink.cloud.positions.reserve(static_cast<std::size_t>(h.points));
  if (sink.want_i) sink.cloud.intensity.reserve(static_cast<std::size_t>(h.points));
  std::uint64_t done = 0;
  while (done < h.points) {
    if (!src.require(rec)) {
      if (src.failed()) return src.error();
      return offset_error(
          src.path(), src.offset(),
          "the file ends in point " + std::to_string(done) + " (it shrank while being read)");
    }
    const std::uint64_t n = std::min<std::uint64_t>(h.points - done, src.available() / rec);
    const char* p = src.data();
    for (std::uint64_t i = 0; i < n; ++i, p += rec) {
      sink.add(load_as_double(p + off.at[0], lay.type[0]),
               load_as_double(p + off.at[1], lay.type[1]),
               load_as_double(p + off.at[2], lay.type[2]),
               sink.want_i ? load_as_float(p + off.at[3], lay.type[3]) : 0.0f);
    }
    src.consume(static_cast<std::size_t>(n) * rec);
    done += n;
  }
  return ok_status();
}

// Copies n bytes of the file into out (chunk by chunk: ByteSource holds at most kMaxSpan).
Status read_bytes(ByteSource& src, std::uint64_t n, char* out) {
  while (n > 0) {
    const std::size_t want = static_cast<std::size_t>(std::min<std::uint64_t>(n, io::kChunkSize));
    if (!src.require(want)) {
      if (src.failed()) return src.error();
      return offset_error(src.path(), src.offset(),
                          "the file ends early (it shrank while being read)");
    }
    std::memcpy(out, src.data(), want);
    src.consume(want);
    out += want;
    n -= want;
  }
  return ok_status();
}

Status read_compressed(ByteSource& src, const Header& h, const Layout& lay, Sink& sink) {
  const std::string& path = src.path();
  const std::uint64_t start = src.offset();
  if (!src.require(8)) {
    if (src.failed()) return src.error();
    return offset_error(path, start,
                        "binary_compressed data needs 8 bytes of sizes (compressed, uncompressed) "
                        "but " +
                            ends_at(src));
  }
  const std::uint64_t csize = load_le<std::uint32_t>(src.data());
  const std::uint64_t usize = load_le<std::uint32_t>(src.data() + 4);
  src.consume(8);

  // The blocks, field by field; PCL's "_" padding is not stored.
  std::uint64_t point_bytes = 0;
  for (const Field& f : h.fields) point_bytes += f.name == "_" ? 0 : f.bytes();
  const bool overflow = h.points > std::numeric_limits<std::uint64_t>::max() /
                                       std::max<std::uint64_t>(point_bytes, 1);
  const std::uint64_t expected = overflow ? 0 : h.points * point_bytes;
  if (overflow || usize != expected) {
    return offset_error(path, start + 4,
                        "uncompressed size " + std::to_string(usize) +
                            " does not match the header's " + std::to_string(h.points) +
                            " points of " + std::to_string(point_bytes) + " bytes" +
                            (overflow ? "" : " (" + std::to_string(expected) + ")"));
  }
  if (usize > kMaxPcdUncompressed) {
    return offset_error(path, start + 4,
                        "uncompressed size " + std::to_string(usize) +
                            " bytes exceeds the reader's limit for binary_compressed data (" +
                            std::to_string(kMaxPcdUncompressed) +
                            " bytes, 1 GiB; it is decompressed as a whole): save the cloud as "
                            "DATA binary");
  }
  if (csize == 0) return offset_error(path, start, "compressed size 0: no LZF data");
  if (csize > src.size() - src.offset()) {
    return offset_error(path, start,
                        "compressed size " + std::to_string(csize) + " bytes from byte offset " +
                            std::to_string(src.offset()) + " but " + ends_at(src));
  }
  if (usize > csize * kLzfMaxRatio) {
    return offset_error(path, start,
                        "uncompressed size " + std::to_string(usize) + " is more than " +
                            std::to_string(kLzfMaxRatio) + " times the compressed size " +
                            std::to_string(csize) + ": not LZF data");
  }
  std::vector<char> packed(static_cast<std::size_t>(csize));
  BODYSKIN_RETURN_IF_ERROR(read_bytes(src, csize, packed.data()));
  std::vector<char> blocks(static_cast<std::size_t>(usize));
  const unsigned got = lzf_decompress(packed.data(), static_cast<unsigned>(csize), blocks.data(),
                                      static_cast<unsigned>(usize));
  if (got != usize) {
    return offset_error(path, start + 8,
                        "LZF data does not decompress to the " + std::to_string(usize) +
                            " bytes the sizes promise" +
                            (got == 0 ? std::string(" (corrupt, or longer)")
                                      : " (" + std::to_string(got) + " bytes)"));
  }
  packed = {};

  Offsets off;  // start of each kept field's block
  std::uint64_t o = 0;
  for (std::size_t fi = 0; fi < h.fields.size(); ++fi) {
    for (int k = 0; k < 3; ++k) {
      if (lay.xyz[k] == static_cast<int>(fi)) off.at[k] = o;
    }
    if (lay.intensity == static_cast<int>(fi)) off.at[3] = o;
    if (h.fields[fi].name != "_") o += h.fields[fi].bytes() * h.points;
  }
  const char* b = blocks.data();
  const std::size_t sx = h.fields[lay.xyz[0]].size, sy = h.fields[lay.xyz[1]].size,
                    sz = h.fields[lay.xyz[2]].size,
                    si = sink.want_i ? h.fields[lay.intensity].size : 0;
  sink.cloud.positions.reserve(static_cast<std::size_t>(h.points));
  if (sink.want_i) sink.cloud.intensity.reserve(static_cast<std::size_t>(h.points));
  for (std::size_t i = 0; i < h.points; ++i) {
    sink.add(load_as_double(b + off.at[0] + i * sx, lay.type[0]),
             load_as_double(b + off.at[1] + i * sy, lay.type[1]),
             load_as_double(b + off.at[2] + i * sz, lay.type[2]),
             sink.want_i ? load_as_float(b + off.at[3] + i * si, lay.type[3]) : 0.0f);
  }
  return ok_status();
}

Result<PointCloud> read(const std::string& path, PcdStats* stats) {
  auto opened = ByteSource::open(path);
  BODYSKIN_TRY(opened);
  ByteSource& src = opened.value();

  HeaderParser parser{src, path, {}};
  auto header = parser.run();
  BODYSKIN_TRY(header);
  const Header& h = header.value();
  auto layout = layout_of(path, h);
  BODYSKIN_TRY(layout);
  if (h.points == 0)
    return line_error(path, h.data_line, "the header promises 0 points: the scan has no points");

  PointCloud cloud;
  Sink sink{cloud, layout->intensity >= 0};
  Status st = ok_status();
  switch (h.data) {
    case DataKind::kAscii:
      st = read_ascii(src, h, *layout, sink);
      break;
    case DataKind::kBinary:
      st = read_binary(src, h, *layout, sink);
      break;
    case DataKind::kBinaryCompressed:
      st = read_compressed(src, h, *layout, sink);
      break;
  }
  BODYSKIN_TRY(st);
  if (cloud.empty()) {
    return line_error(path, h.data_line,
                      "all " + std::to_string(h.points) +
                          " points have a non-finite coordinate: the scan has no points");
  }
  if (stats) {
    stats->data = data_name(h.data);
    stats->width = h.width;
    stats->height = h.height;
    stats->points_in_file = h.points;
    stats->non_finite = sink.non_finite;
  }
  return cloud;
}

}  // namespace
}  // namespace pcd

Result<PointCloud> read_pcd(const std::string& path, PcdStats* stats) {
  return pcd::read(path, stats);
}

}  // namespace bodyskin
