// read_ply: ascii, binary_little_endian and binary_big_endian PLY, streamed.
//
// The header is read as lines; the body is read element by element up to and
// including `vertex`, or, when a `face` element with a vertex_indices (vertex_index) list
// follows it, up to and including that face element (the faces of a mesh; polygons
// fan-triangulated). Elements before them are skipped, those after them never read, and a
// face element before the vertex element is skipped like any other.
// Binary records of fixed size are checked against the file size before anything
// is allocated, so a header promising 10^11 vertices fails at once.
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "io/byte_source.h"
#include "io/scan_reader.h"

namespace bodyskin {
namespace {

using io::ByteSource;
using io::line_error;
using io::NumStatus;
using io::offset_error;
using io::parse_number;
using io::quoted;
using io::Tokenizer;

enum class PlyType : std::uint8_t {
  kInt8,
  kUint8,
  kInt16,
  kUint16,
  kInt32,
  kUint32,
  kFloat32,
  kFloat64
};

bool parse_type(std::string_view s, PlyType& t) {
  struct Entry {
    std::string_view name;
    PlyType type;
  };
  static constexpr Entry kTypes[] = {
      {"char", PlyType::kInt8},       {"int8", PlyType::kInt8},       {"uchar", PlyType::kUint8},
      {"uint8", PlyType::kUint8},     {"short", PlyType::kInt16},     {"int16", PlyType::kInt16},
      {"ushort", PlyType::kUint16},   {"uint16", PlyType::kUint16},   {"int", PlyType::kInt32},
      {"int32", PlyType::kInt32},     {"uint", PlyType::kUint32},     {"uint32", PlyType::kUint32},
      {"float", PlyType::kFloat32},   {"float32", PlyType::kFloat32}, {"double", PlyType::kFloat64},
      {"float64", PlyType::kFloat64},
  };
  for (const Entry& e : kTypes) {
    if (e.name == s) {
      t = e.type;
      return true;
    }
  }
  return false;
}

std::size_t type_size(PlyType t) {
  switch (t) {
    case PlyType::kInt8:
    case PlyType::kUint8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUint16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 1;
}

bool is_integer(PlyType t) { return t != PlyType::kFloat32 && t != PlyType::kFloat64; }

enum class Encoding { kAscii, kBinaryLE, kBinaryBE };

struct Property {
  std::string name;
  PlyType type = PlyType::kFloat32;
  bool list = false;
  PlyType count_type = PlyType::kUint8;
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::uint64_t line = 0;  // header line of `element`
  std::vector<Property> props;

  bool fixed_size() const {
    return std::none_of(props.begin(), props.end(), [](const Property& p) { return p.list; });
  }
  // Bytes of one item when fixed_size(); for a list, its count only (the minimum).
  std::uint64_t min_record_size() const {
    std::uint64_t n = 0;
    for (const Property& p : props) n += type_size(p.list ? p.count_type : p.type);
    return n;
  }
};

struct Header {
  Encoding encoding = Encoding::kAscii;
  std::vector<Element> elements;
  std::uint64_t end_line = 0;
};

constexpr std::uint64_t kMaxCount = std::uint64_t{1} << 40;

// Names a count of items: "12 vertices", "1 vertex", "3 'face' items".
std::string items(std::uint64_t n, const std::string& element) {
  if (element == "vertex") return std::to_string(n) + (n == 1 ? " vertex" : " vertices");
  return std::to_string(n) + " '" + element + (n == 1 ? "' item" : "' items");
}

bool looks_like_data(std::string_view tok, std::string_view line) {
  for (char c : line) {
    const auto u = static_cast<unsigned char>(c);
    if ((u < 0x20 && c != '\t' && c != '\r') || u >= 0x7f) return true;
  }
  const char c = tok.empty() ? ' ' : tok.front();
  return (c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.';
}

Result<Header> parse_header(ByteSource& src) {
  const std::string& path = src.path();
  std::string_view line;
  if (!src.next_line(line)) {
    if (src.failed()) return src.error();
    return line_error(path, 1, "not a PLY file: the file does not start with 'ply'");
  }
  if (io::trim(line) != "ply") {
    return line_error(path, 1,
                      "not a PLY file: the first line is " + quoted(line) + ", expected 'ply'");
  }
  Header h;
  bool have_format = false;
  while (src.next_line(line)) {
    const std::uint64_t ln = src.line_number();
    Tokenizer tk(line);
    std::string_view kw, a, b, c, extra;
    if (!tk.next(kw)) continue;  // blank header line: tolerated
    if (kw == "comment" || kw == "obj_info") continue;
    if (kw == "format") {
      if (have_format) return line_error(path, ln, "a second format line");
      if (!tk.next(a) || !tk.next(b) || tk.next(extra)) {
        return line_error(
            path, ln,
            "bad format line " + quoted(line) +
                " (expected 'format ascii|binary_little_endian|binary_big_endian 1.0')");
      }
      if (a == "ascii") {
        h.encoding = Encoding::kAscii;
      } else if (a == "binary_little_endian") {
        h.encoding = Encoding::kBinaryLE;
      } else if (a == "binary_big_endian") {
        h.encoding = Encoding::kBinaryBE;
      } else {
        return line_error(path, ln,
                          "unknown PLY format " + quoted(a) +
                              " (expected ascii, binary_little_endian or binary_big_endian)");
      }
      if (b != "1.0")
        return line_error(path, ln, "unsupported PLY version " + quoted(b) + " (expected 1.0)");
      have_format = true;
      continue;
    }
    if (kw == "element") {
      if (!tk.next(a) || !tk.next(b) || tk.next(extra)) {
        return line_error(path, ln,
                          "bad element line " + quoted(line) + " (expected 'element NAME COUNT')");
      }
      std::uint64_t count = 0;
      if (parse_number(b, count) != NumStatus::kOk) {
        return line_error(path, ln,
                          "element " + quoted(a) + " has a bad count " + quoted(b) +
                              " (expected a whole number from 0 to 2^40)");
      }
      if (count > kMaxCount) {
        return line_error(path, ln,
                          "element " + quoted(a) + " count " + std::to_string(count) +
                              " exceeds the limit of 2^40 (" + std::to_string(kMaxCount) + ")");
      }
      h.elements.push_back(Element{std::string(a), count, ln, {}});
      continue;
    }
    if (kw == "property") {
      if (h.elements.empty()) return line_error(path, ln, "property line before any element line");
      Property p;
      if (!tk.next(a)) {
        return line_error(path, ln, "bad property line (expected 'property TYPE NAME')");
      }
      if (a == "list") {
        if (!tk.next(a) || !tk.next(b) || !tk.next(c) || tk.next(extra)) {
          return line_error(path, ln,
                            "bad list property line " + quoted(line) +
                                " (expected 'property list COUNT_TYPE ITEM_TYPE NAME')");
        }
        if (!parse_type(a, p.count_type))
          return line_error(path, ln, "unknown property type " + quoted(a));
        if (!is_integer(p.count_type)) {
          return line_error(path, ln, "list count type " + quoted(a) + " is not an integer type");
        }
        if (!parse_type(b, p.type))
          return line_error(path, ln, "unknown property type " + quoted(b));
        p.list = true;
        p.name = std::string(c);
      } else {
        if (!tk.next(b) || tk.next(extra)) {
          return line_error(
              path, ln, "bad property line " + quoted(line) + " (expected 'property TYPE NAME')");
        }
        if (!parse_type(a, p.type))
          return line_error(path, ln, "unknown property type " + quoted(a));
        p.name = std::string(b);
      }
      h.elements.back().props.push_back(std::move(p));
      continue;
    }
    if (kw == "end_header") {
      if (!have_format) return line_error(path, ln, "the header has no format line");
      h.end_line = ln;
      return h;
    }
    if (looks_like_data(kw, line)) {
      return line_error(path, ln, "missing end_header: data begins before the header ends");
    }
    return line_error(path, ln, "unknown header keyword " + quoted(kw));
  }
  if (src.failed()) return src.error();
  return line_error(path, src.line_number(), "missing end_header: the file ends inside the header");
}

// The vertex element's fields the reader keeps.
struct VertexLayout {
  int x = -1, y = -1, z = -1, intensity = -1;  // property indices
};

Result<VertexLayout> vertex_layout(const std::string& path, const Element& v) {
  VertexLayout lay;
  auto find = [&](std::string_view name) {
    for (std::size_t i = 0; i < v.props.size(); ++i) {
      if (v.props[i].name == name) return static_cast<int>(i);
    }
    return -1;
  };
  lay.x = find("x");
  lay.y = find("y");
  lay.z = find("z");
  for (const char* name : {"x", "y", "z"}) {
    const int i = find(name);
    if (i < 0)
      return line_error(path, v.line,
                        std::string("element 'vertex' has no property '") + name + "'");
    if (v.props[i].list) {
      return line_error(path, v.line,
                        std::string("vertex property '") + name + "' is a list, not a number");
    }
  }
  for (const char* name : {"intensity", "confidence", "scalar_intensity", "quality"}) {
    const int i = find(name);
    if (i >= 0 && !v.props[i].list) {
      lay.intensity = i;
      break;
    }
  }
  return lay;
}

// ---- binary ---------------------------------------------------------------

template <bool kSwap>
inline std::uint16_t load16(const char* p) {
  std::uint16_t v;
  std::memcpy(&v, p, 2);
  if constexpr (kSwap) v = __builtin_bswap16(v);
  return v;
}
template <bool kSwap>
inline std::uint32_t load32(const char* p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);
  if constexpr (kSwap) v = __builtin_bswap32(v);
  return v;
}
template <bool kSwap>
inline std::uint64_t load64(const char* p) {
  std::uint64_t v;
  std::memcpy(&v, p, 8);
  if constexpr (kSwap) v = __builtin_bswap64(v);
  return v;
}

template <bool kSwap>
inline double load_as_double(const char* p, PlyType t) {
  switch (t) {
    case PlyType::kInt8:
      return static_cast<std::int8_t>(*p);
    case PlyType::kUint8:
      return static_cast<std::uint8_t>(*p);
    case PlyType::kInt16:
      return static_cast<std::int16_t>(load16<kSwap>(p));
    case PlyType::kUint16:
      return load16<kSwap>(p);
    case PlyType::kInt32:
      return static_cast<std::int32_t>(load32<kSwap>(p));
    case PlyType::kUint32:
      return load32<kSwap>(p);
    case PlyType::kFloat32:
      return std::bit_cast<float>(load32<kSwap>(p));
    case PlyType::kFloat64:
      return std::bit_cast<double>(load64<kSwap>(p));
  }
  return 0.0;
}

// Intensity keeps float precision exactly when stored as float.
template <bool kSwap>
inline float load_as_float(const char* p, PlyType t) {
  if (t == PlyType::kFloat32) return std::bit_cast<float>(load32<kSwap>(p));
  return static_cast<float>(load_as_double<kSwap>(p, t));
}

// A list count: false when negative.
template <bool kSwap>
inline bool load_count(const char* p, PlyType t, std::uint64_t& n) {
  const double d = load_as_double<kSwap>(p, t);
  if (d < 0) return false;
  n = static_cast<std::uint64_t>(d);
  return true;
}

std::string ends_at(const ByteSource& src) {
  return "the file ends at byte offset " + std::to_string(src.size());
}

// Skips one element (before the vertex element) in a binary body.
template <bool kSwap>
Status skip_binary_element(ByteSource& src, const Element& el) {
  const std::string& path = src.path();
  const std::uint64_t start = src.offset();
  if (el.fixed_size()) {
    const std::uint64_t rec = el.min_record_size();
    const bool overflow = rec != 0 && el.count > std::numeric_limits<std::uint64_t>::max() / rec;
    const std::uint64_t bytes = overflow ? 0 : el.count * rec;
    if (overflow || bytes > src.size() - start || !src.skip(bytes)) {
      if (src.failed()) return src.error();
      return offset_error(path, start,
                          "header promises " + items(el.count, el.name) + " (" +
                              (overflow ? std::string("more than 2^64") : std::to_string(bytes)) +
                              " bytes from byte offset " + std::to_string(start) + ") but " +
                              ends_at(src));
    }
    return ok_status();
  }
  for (std::uint64_t i = 0; i < el.count; ++i) {
    const std::uint64_t item_start = src.offset();
    for (const Property& p : el.props) {
      const std::size_t cs = type_size(p.list ? p.count_type : p.type);
      if (!src.require(cs)) {
        if (src.failed()) return src.error();
        return offset_error(path, item_start,
                            "'" + el.name + "' item " + std::to_string(i) + " of " +
                                std::to_string(el.count) + " is truncated: " + ends_at(src));
      }
      if (!p.list) {
        src.consume(cs);
        continue;
      }
      std::uint64_t n = 0;
      if (!load_count<kSwap>(src.data(), p.count_type, n)) {
        return offset_error(path, src.offset(),
                            "'" + el.name + "' item " + std::to_string(i) +
                                ": negative list count for '" + p.name + "'");
      }
      src.consume(cs);
      if (!src.skip(n * type_size(p.type))) {
        if (src.failed()) return src.error();
        return offset_error(path, item_start,
                            "'" + el.name + "' item " + std::to_string(i) + " of " +
                                std::to_string(el.count) + " is truncated: its list '" + p.name +
                                "' has " + std::to_string(n) + " entries but " + ends_at(src));
      }
    }
  }
  return ok_status();
}

// Where x, y, z (and intensity) sit in a fixed-size vertex record.
struct Fields {
  std::size_t ox = 0, oy = 0, oz = 0, oi = 0;
  PlyType tx = PlyType::kFloat32, ty = PlyType::kFloat32, tz = PlyType::kFloat32,
          ti = PlyType::kFloat32;
};

enum class CoordKind { kGeneric, kAllFloat, kAllDouble };
enum class IntensityKind { kNone, kFloat, kGeneric };

// Decodes n records into pos (and inten); returns the index of the first record
// with a non-finite coordinate, or n. Specialised for the common layouts.
template <bool kSwap, CoordKind kC, IntensityKind kI>
std::size_t decode_records(const char* p, std::size_t n, std::size_t rec, const Fields& f,
                           Eigen::Vector3d* pos, float* inten) {
  for (std::size_t k = 0; k < n; ++k, p += rec) {
    double x, y, z;
    if constexpr (kC == CoordKind::kAllDouble) {
      x = std::bit_cast<double>(load64<kSwap>(p + f.ox));
      y = std::bit_cast<double>(load64<kSwap>(p + f.oy));
      z = std::bit_cast<double>(load64<kSwap>(p + f.oz));
    } else if constexpr (kC == CoordKind::kAllFloat) {
      x = std::bit_cast<float>(load32<kSwap>(p + f.ox));
      y = std::bit_cast<float>(load32<kSwap>(p + f.oy));
      z = std::bit_cast<float>(load32<kSwap>(p + f.oz));
    } else {
      x = load_as_double<kSwap>(p + f.ox, f.tx);
      y = load_as_double<kSwap>(p + f.oy, f.ty);
      z = load_as_double<kSwap>(p + f.oz, f.tz);
    }
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) [[unlikely]]
      return k;
    pos[k] = Eigen::Vector3d(x, y, z);
    if constexpr (kI == IntensityKind::kFloat) {
      inten[k] = std::bit_cast<float>(load32<kSwap>(p + f.oi));
    } else if constexpr (kI == IntensityKind::kGeneric) {
      inten[k] = load_as_float<kSwap>(p + f.oi, f.ti);
    }
  }
  return n;
}

template <bool kSwap>
using DecodeFn = std::size_t (*)(const char*, std::size_t, std::size_t, const Fields&,
                                 Eigen::Vector3d*, float*);

template <bool kSwap, CoordKind kC>
DecodeFn<kSwap> pick_intensity(const Fields& f, bool want_i) {
  if (!want_i) return &decode_records<kSwap, kC, IntensityKind::kNone>;
  if (f.ti == PlyType::kFloat32) return &decode_records<kSwap, kC, IntensityKind::kFloat>;
  return &decode_records<kSwap, kC, IntensityKind::kGeneric>;
}

template <bool kSwap>
DecodeFn<kSwap> pick_decoder(const Fields& f, bool want_i) {
  if (f.tx == f.ty && f.ty == f.tz) {
    if (f.tx == PlyType::kFloat64) return pick_intensity<kSwap, CoordKind::kAllDouble>(f, want_i);
    if (f.tx == PlyType::kFloat32) return pick_intensity<kSwap, CoordKind::kAllFloat>(f, want_i);
  }
  return pick_intensity<kSwap, CoordKind::kGeneric>(f, want_i);
}

template <bool kSwap>
Status read_binary_vertices(ByteSource& src, const Element& el, const VertexLayout& lay,
                            PointCloud& cloud) {
  const std::string& path = src.path();
  const std::uint64_t start = src.offset();
  const std::uint64_t remaining = src.size() - start;
  const PlyType tx = el.props[lay.x].type, ty = el.props[lay.y].type, tz = el.props[lay.z].type;
  const PlyType ti = lay.intensity >= 0 ? el.props[lay.intensity].type : PlyType::kFloat32;
  const bool want_i = lay.intensity >= 0;

  if (el.fixed_size()) {
    const std::uint64_t rec64 = el.min_record_size();
    const bool overflow = el.count > std::numeric_limits<std::uint64_t>::max() / rec64;
    const std::uint64_t bytes = overflow ? 0 : el.count * rec64;
    if (overflow || bytes > remaining) {
      return offset_error(path, start,
                          "header promises " + items(el.count, el.name) + " (" +
                              (overflow ? std::string("more than 2^64") : std::to_string(bytes)) +
                              " bytes from byte offset " + std::to_string(start) + ") but " +
                              ends_at(src));
    }
    if (rec64 > io::kMaxSpan) {
      return offset_error(path, start,
                          "a vertex record of " + std::to_string(rec64) + " bytes is too large");
    }
    const std::size_t rec = static_cast<std::size_t>(rec64);
    // Field offsets inside a record.
    std::vector<std::size_t> off(el.props.size());
    std::size_t o = 0;
    for (std::size_t i = 0; i < el.props.size(); ++i) {
      off[i] = o;
      o += type_size(el.props[i].type);
    }
    Fields f;
    f.ox = off[lay.x];
    f.oy = off[lay.y];
    f.oz = off[lay.z];
    f.oi = want_i ? off[lay.intensity] : 0;
    f.tx = tx;
    f.ty = ty;
    f.tz = tz;
    f.ti = ti;
    const DecodeFn<kSwap> decode = pick_decoder<kSwap>(f, want_i);
    const std::size_t n_total = static_cast<std::size_t>(el.count);
    // Sized up front (the count is bounded by the file size above) and filled in place.
    cloud.positions.resize(n_total);
    if (want_i) cloud.intensity.resize(n_total);
    std::size_t done = 0;
    while (done < n_total) {
      if (!src.require(rec)) {
        if (src.failed()) return src.error();
        return offset_error(
            path, src.offset(),
            "the file ends in vertex " + std::to_string(done) + " (it shrank while being read)");
      }
      const std::size_t n = std::min(n_total - done, src.available() / rec);
      const std::size_t good = decode(src.data(), n, rec, f, cloud.positions.data() + done,
                                      want_i ? cloud.intensity.data() + done : nullptr);
      if (good != n) [[unlikely]] {
        return offset_error(
            path, start + (done + good) * rec64,
            "vertex " + std::to_string(done + good) + " has a non-finite coordinate");
      }
      src.consume(n * rec);
      done += n;
    }
    return ok_status();
  }

  // Vertex records with list properties: item by item.
  const std::uint64_t min_rec = std::max<std::uint64_t>(el.min_record_size(), 1);
  const std::uint64_t n_max = std::min<std::uint64_t>(el.count, remaining / min_rec);
  cloud.positions.reserve(static_cast<std::size_t>(n_max));
  if (want_i) cloud.intensity.reserve(static_cast<std::size_t>(n_max));
  for (std::uint64_t i = 0; i < el.count; ++i) {
    const std::uint64_t item_start = src.offset();
    double xyz[3] = {0, 0, 0};
    float inten = 0.0f;
    for (std::size_t pi = 0; pi < el.props.size(); ++pi) {
      const Property& p = el.props[pi];
      const std::size_t cs = type_size(p.list ? p.count_type : p.type);
      if (!src.require(cs)) {
        if (src.failed()) return src.error();
        return offset_error(path, item_start,
                            "header promises " + items(el.count, el.name) +
                                " but the file ends in vertex " + std::to_string(i) +
                                " at byte offset " + std::to_string(src.size()));
      }
      if (p.list) {
        std::uint64_t n = 0;
        if (!load_count<kSwap>(src.data(), p.count_type, n)) {
          return offset_error(
              path, src.offset(),
              "vertex " + std::to_string(i) + ": negative list count for '" + p.name + "'");
        }
        src.consume(cs);
        if (!src.skip(n * type_size(p.type))) {
          if (src.failed()) return src.error();
          return offset_error(path, item_start,
                              "header promises " + items(el.count, el.name) +
                                  " but the file ends in vertex " + std::to_string(i) +
                                  " at byte offset " + std::to_string(src.size()));
        }
        continue;
      }
      const int ipi = static_cast<int>(pi);
      if (ipi == lay.x) xyz[0] = load_as_double<kSwap>(src.data(), p.type);
      if (ipi == lay.y) xyz[1] = load_as_double<kSwap>(src.data(), p.type);
      if (ipi == lay.z) xyz[2] = load_as_double<kSwap>(src.data(), p.type);
      if (ipi == lay.intensity) inten = load_as_float<kSwap>(src.data(), p.type);
      src.consume(cs);
    }
    if (!std::isfinite(xyz[0]) || !std::isfinite(xyz[1]) || !std::isfinite(xyz[2])) {
      return offset_error(path, item_start,
                          "vertex " + std::to_string(i) + " has a non-finite coordinate");
    }
    cloud.positions.emplace_back(xyz[0], xyz[1], xyz[2]);
    if (want_i) cloud.intensity.push_back(inten);
  }
  return ok_status();
}

// Where the faces are: the element and its index list (read_ply finds them).
struct FaceLayout {
  std::size_t element = 0;
  int indices = -1;  // property index; -1: no faces
};

// The index list of a face element, or -1.
int face_index_property(const Element& el) {
  if (el.name != "face") return -1;
  for (std::size_t i = 0; i < el.props.size(); ++i) {
    const Property& p = el.props[i];
    if (p.list && (p.name == "vertex_indices" || p.name == "vertex_index"))
      return static_cast<int>(i);
  }
  return -1;
}

// One face's corners into triangles (a fan from the first corner); the corners are checked.
std::string add_face(const std::vector<double>& corners, std::uint64_t face, std::size_t nverts,
                     std::vector<std::array<int, 3>>& triangles) {
  if (corners.size() < 3) {
    return "face " + std::to_string(face) + " has " + std::to_string(corners.size()) +
           (corners.size() == 1 ? " corner" : " corners") + ", needs at least 3";
  }
  for (std::size_t k = 0; k < corners.size(); ++k) {
    const double v = corners[k];
    // Also below 2^31: TriMesh and PointCloud index with int.
    const double limit = std::min(static_cast<double>(nverts), 2147483648.0);
    if (!(v >= 0 && v < limit) || v != std::floor(v)) {
      std::string shown = std::isfinite(v) ? std::to_string(static_cast<long long>(v)) : "?";
      return "face " + std::to_string(face) + ": corner " + std::to_string(k) +
             " refers to vertex " + shown + " but the file has " + items(nverts, "vertex");
    }
  }
  for (std::size_t k = 1; k + 1 < corners.size(); ++k) {
    triangles.push_back({static_cast<int>(corners[0]), static_cast<int>(corners[k]),
                         static_cast<int>(corners[k + 1])});
  }
  return {};
}

// The face element of a binary body, item by item (lists have no fixed size).
template <bool kSwap>
Status read_binary_faces(ByteSource& src, const Element& el, int index_prop, std::size_t nverts,
                         std::vector<std::array<int, 3>>& triangles) {
  const std::string& path = src.path();
  const std::uint64_t min_rec = std::max<std::uint64_t>(el.min_record_size(), 1);
  triangles.reserve(static_cast<std::size_t>(
      std::min<std::uint64_t>(el.count, (src.size() - src.offset()) / min_rec)));
  std::vector<double> corners;
  for (std::uint64_t i = 0; i < el.count; ++i) {
    const std::uint64_t item_start = src.offset();
    const auto truncated = [&](const std::string& what) -> Status {
      if (src.failed()) return src.error();
      return offset_error(path, item_start,
                          "face " + std::to_string(i) + " of " + std::to_string(el.count) +
                              " is truncated" + what + ": " + ends_at(src));
    };
    for (std::size_t pi = 0; pi < el.props.size(); ++pi) {
      const Property& p = el.props[pi];
      const std::size_t cs = type_size(p.list ? p.count_type : p.type);
      if (!src.require(cs)) return truncated("");
      if (!p.list) {
        src.consume(cs);
        continue;
      }
      std::uint64_t n = 0;
      if (!load_count<kSwap>(src.data(), p.count_type, n)) {
        return offset_error(
            path, src.offset(),
            "face " + std::to_string(i) + ": negative list count for '" + p.name + "'");
      }
      src.consume(cs);
      const std::size_t es = type_size(p.type);
      if (static_cast<int>(pi) != index_prop) {
        if (!src.skip(n * es)) return truncated(" (its list '" + p.name + "')");
        continue;
      }
      if (n > (src.size() - src.offset()) / es) return truncated(" (its list '" + p.name + "')");
      corners.clear();
      for (std::uint64_t k = 0; k < n; ++k) {
        if (!src.require(es)) return truncated(" (its list '" + p.name + "')");
        corners.push_back(load_as_double<kSwap>(src.data(), p.type));
        src.consume(es);
      }
      if (std::string problem = add_face(corners, i, nverts, triangles); !problem.empty())
        return offset_error(path, item_start, problem);
    }
  }
  return ok_status();
}

template <bool kSwap>
Status read_binary_body(ByteSource& src, const Header& h, std::size_t vi, const VertexLayout& lay,
                        const FaceLayout& faces, PointCloud& cloud) {
  for (std::size_t e = 0; e < vi; ++e)
    BODYSKIN_RETURN_IF_ERROR(skip_binary_element<kSwap>(src, h.elements[e]));
  BODYSKIN_RETURN_IF_ERROR(read_binary_vertices<kSwap>(src, h.elements[vi], lay, cloud));
  if (faces.indices < 0) return ok_status();
  for (std::size_t e = vi + 1; e < faces.element; ++e)
    BODYSKIN_RETURN_IF_ERROR(skip_binary_element<kSwap>(src, h.elements[e]));
  return read_binary_faces<kSwap>(src, h.elements[faces.element], faces.indices,
                                  cloud.positions.size(), cloud.triangles);
}

// ---- ascii ----------------------------------------------------------------

// Next non-blank line; false at the end (or on a read error).
bool next_data_line(ByteSource& src, std::string_view& line) {
  while (src.next_line(line)) {
    if (!io::trim(line).empty()) return true;
  }
  return false;
}

// Skips the lines of elements [first, last).
Status skip_ascii_elements(ByteSource& src, const Header& h, std::size_t first, std::size_t last) {
  std::string_view line;
  for (std::size_t e = first; e < last; ++e) {
    const Element& el = h.elements[e];
    for (std::uint64_t i = 0; i < el.count; ++i) {
      if (!next_data_line(src, line)) {
        if (src.failed()) return src.error();
        return line_error(src.path(), src.line_number(),
                          "header promises " + items(el.count, el.name) +
                              " but the file ends after " + std::to_string(i));
      }
    }
  }
  return ok_status();
}

// The face element of an ascii body: one face per line.
Status read_ascii_faces(ByteSource& src, const Element& el, int index_prop, std::size_t nverts,
                        std::vector<std::array<int, 3>>& triangles) {
  const std::string& path = src.path();
  triangles.reserve(
      static_cast<std::size_t>(std::min<std::uint64_t>(el.count, (src.size() - src.offset()) / 8)));
  std::string_view line, tok;
  std::vector<double> corners;
  for (std::uint64_t i = 0; i < el.count; ++i) {
    if (!next_data_line(src, line)) {
      if (src.failed()) return src.error();
      return line_error(path, src.line_number(),
                        "header promises " + std::to_string(el.count) +
                            " faces but the file has only " + std::to_string(i) + " face lines");
    }
    const std::uint64_t ln = src.line_number();
    Tokenizer tk(line);
    int column = 0;
    auto missing = [&](const std::string& what) {
      return line_error(
          path, ln, "face " + std::to_string(i) + " has too few values: " + what + " is missing");
    };
    for (std::size_t pi = 0; pi < el.props.size(); ++pi) {
      const Property& p = el.props[pi];
      if (!tk.next(tok))
        return missing((p.list ? "the count of list '" : "property '") + p.name + "'");
      ++column;
      if (!p.list) continue;
      std::uint64_t n = 0;
      if (parse_number(tok, n) != NumStatus::kOk) {
        return line_error(path, ln,
                          "column " + std::to_string(column) + " (list count of '" + p.name +
                              "'): " + quoted(tok) + " is not a whole number");
      }
      const bool indices = static_cast<int>(pi) == index_prop;
      if (indices) corners.clear();
      for (std::uint64_t j = 0; j < n; ++j) {
        if (!tk.next(tok))
          return missing("entry " + std::to_string(j) + " of list '" + p.name + "'");
        ++column;
        if (!indices) continue;
        long long v = 0;
        if (parse_number(tok, v) != NumStatus::kOk) {
          return line_error(path, ln,
                            "column " + std::to_string(column) + " (list '" + p.name +
                                "'): " + quoted(tok) + " is not a vertex index");
        }
        corners.push_back(static_cast<double>(v));
      }
      if (indices) {
        if (std::string problem = add_face(corners, i, nverts, triangles); !problem.empty())
          return line_error(path, ln, problem);
      }
    }
    if (tk.next(tok)) {
      return line_error(path, ln,
                        "face " + std::to_string(i) + " has more values than the header's " +
                            std::to_string(el.props.size()) + " properties");
    }
  }
  return ok_status();
}

Status read_ascii_vertices(ByteSource& src, const Element& el, const VertexLayout& lay,
                           PointCloud& cloud);

Status read_ascii_body(ByteSource& src, const Header& h, std::size_t vi, const VertexLayout& lay,
                       const FaceLayout& faces, PointCloud& cloud) {
  BODYSKIN_RETURN_IF_ERROR(skip_ascii_elements(src, h, 0, vi));
  BODYSKIN_RETURN_IF_ERROR(read_ascii_vertices(src, h.elements[vi], lay, cloud));
  if (faces.indices < 0) return ok_status();
  BODYSKIN_RETURN_IF_ERROR(skip_ascii_elements(src, h, vi + 1, faces.element));
  return read_ascii_faces(src, h.elements[faces.element], faces.indices, cloud.positions.size(),
                          cloud.triangles);
}

Status read_ascii_vertices(ByteSource& src, const Element& el, const VertexLayout& lay,
                           PointCloud& cloud) {
  const std::string& path = src.path();
  std::string_view line;
  const bool want_i = lay.intensity >= 0;
  const std::uint64_t cap = std::min<std::uint64_t>(el.count, src.size() / 6);
  cloud.positions.reserve(static_cast<std::size_t>(cap));
  if (want_i) cloud.intensity.reserve(static_cast<std::size_t>(cap));
  const int nprops = static_cast<int>(el.props.size());

  for (std::uint64_t k = 0; k < el.count; ++k) {
    if (!next_data_line(src, line)) {
      if (src.failed()) return src.error();
      return line_error(path, src.line_number(),
                        "header promises " + items(el.count, el.name) + " but the file has only " +
                            std::to_string(k) + " vertex lines");
    }
    const std::uint64_t ln = src.line_number();
    Tokenizer tk(line);
    std::string_view tok;
    double xyz[3] = {0, 0, 0};
    float inten = 0.0f;
    int column = 0;
    auto missing = [&](const std::string& what) {
      return line_error(
          path, ln, "vertex " + std::to_string(k) + " has too few values: " + what + " is missing");
    };
    for (int pi = 0; pi < nprops; ++pi) {
      const Property& p = el.props[pi];
      if (p.list) {
        if (!tk.next(tok)) return missing("the count of list '" + p.name + "'");
        ++column;
        std::uint64_t n = 0;
        if (parse_number(tok, n) != NumStatus::kOk) {
          return line_error(path, ln,
                            "column " + std::to_string(column) + " (list count of '" + p.name +
                                "'): " + quoted(tok) + " is not a whole number");
        }
        for (std::uint64_t j = 0; j < n; ++j) {
          if (!tk.next(tok))
            return missing("entry " + std::to_string(j) + " of list '" + p.name + "'");
          ++column;
          double d;
          const NumStatus st = parse_number(tok, d);
          if (st != NumStatus::kOk) {
            return line_error(path, ln,
                              "column " + std::to_string(column) + " (list '" + p.name +
                                  "'): " + io::number_problem(tok, st));
          }
        }
        continue;
      }
      if (!tk.next(tok)) return missing("property '" + p.name + "'");
      ++column;
      NumStatus st;
      double d = 0.0;
      float f = 0.0f;
      if (p.type == PlyType::kFloat32) {
        st = parse_number(tok, f);
        d = f;
      } else {
        st = parse_number(tok, d);
        f = static_cast<float>(d);
      }
      if (st != NumStatus::kOk) {
        return line_error(path, ln,
                          "column " + std::to_string(column) + " (property '" + p.name +
                              "'): " + io::number_problem(tok, st));
      }
      if (pi == lay.x) xyz[0] = d;
      if (pi == lay.y) xyz[1] = d;
      if (pi == lay.z) xyz[2] = d;
      if (pi == lay.intensity) inten = f;
    }
    if (tk.next(tok)) {
      return line_error(path, ln,
                        "vertex " + std::to_string(k) + " has more values than the header's " +
                            std::to_string(nprops) + " properties");
    }
    if (!std::isfinite(xyz[0]) || !std::isfinite(xyz[1]) || !std::isfinite(xyz[2])) {
      return line_error(path, ln, "vertex " + std::to_string(k) + " has a non-finite coordinate");
    }
    cloud.positions.emplace_back(xyz[0], xyz[1], xyz[2]);
    if (want_i) cloud.intensity.push_back(inten);
  }
  return ok_status();
}

}  // namespace

Result<PointCloud> read_ply(const std::string& path) {
  auto opened = ByteSource::open(path);
  BODYSKIN_TRY(opened);
  ByteSource& src = opened.value();

  auto header = parse_header(src);
  BODYSKIN_TRY(header);
  const Header& h = header.value();

  std::size_t vi = h.elements.size();
  for (std::size_t e = 0; e < h.elements.size(); ++e) {
    if (h.elements[e].name == "vertex") {
      vi = e;
      break;
    }
  }
  if (vi == h.elements.size())
    return line_error(path, h.end_line, "the header has no 'vertex' element");
  auto layout = vertex_layout(path, h.elements[vi]);
  BODYSKIN_TRY(layout);
  if (h.elements[vi].count == 0) {
    return line_error(path, h.elements[vi].line,
                      "element 'vertex' has 0 vertices: the scan has no points");
  }

  // The faces: the first face element after the vertices, when it has an index list.
  FaceLayout faces;
  for (std::size_t e = vi + 1; e < h.elements.size(); ++e) {
    if (h.elements[e].name != "face") continue;
    faces.element = e;
    faces.indices = face_index_property(h.elements[e]);
    if (faces.indices >= 0 && !is_integer(h.elements[e].props[faces.indices].type)) {
      return line_error(path, h.elements[e].line,
                        "face property '" + h.elements[e].props[faces.indices].name +
                            "' has non-integer entries (vertex indices are whole numbers)");
    }
    break;
  }

  PointCloud cloud;
  Status st = ok_status();
  constexpr bool kBigHost = std::endian::native == std::endian::big;
  switch (h.encoding) {
    case Encoding::kAscii:
      st = read_ascii_body(src, h, vi, layout.value(), faces, cloud);
      break;
    case Encoding::kBinaryLE:
      st = read_binary_body<kBigHost>(src, h, vi, layout.value(), faces, cloud);
      break;
    case Encoding::kBinaryBE:
      st = read_binary_body<!kBigHost>(src, h, vi, layout.value(), faces, cloud);
      break;
  }
  BODYSKIN_TRY(st);
  return cloud;
}

}  // namespace bodyskin
