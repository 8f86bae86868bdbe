// STL, ascii and binary: the one tokenizer / decoder, used by read_stl_points
// (deduplicated corners) and read_mesh (the same corners plus indexed triangles).
#include <algorithm>
#include <bit>
#include <climits>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "io/byte_source.h"
#include "io/io_internal.h"
#include "io/scan_reader.h"

namespace bodyskin {
namespace io {

namespace {

constexpr std::uint64_t kStlHeader = 84;
constexpr std::uint64_t kStlRecord = 50;
constexpr std::size_t kSniff = 512;

std::uint32_t load_le32(const char* p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);
  if constexpr (std::endian::native == std::endian::big) v = __builtin_bswap32(v);
  return v;
}

bool starts_with_solid(const char* head, std::size_t n) {
  std::size_t i =
      n >= 3 && std::memcmp(head, "\xEF\xBB\xBF", 3) == 0 ? 3 : 0;  // UTF-8 byte-order mark
  while (i < n && is_space(head[i])) ++i;
  return n - i >= 5 && std::memcmp(head + i, "solid", 5) == 0;
}

// Corners merged when their coordinates are bitwise equal; first-seen order.
class VertexDedup {
 public:
  VertexDedup(std::vector<Eigen::Vector3d>& out, std::size_t expected) : out_(out) {
    std::size_t cap = 1024;
    while (cap < 2 * expected && cap < (std::size_t{1} << 31)) cap *= 2;
    slots_.assign(cap, -1);
    for (const auto& p : out_) place(static_cast<int>(&p - out_.data()), p);
  }

  // Index of (x, y, z) in `out`, appending it when new; -1 past INT_MAX points.
  int insert(double x, double y, double z) {
    const std::uint64_t bx = std::bit_cast<std::uint64_t>(x);
    const std::uint64_t by = std::bit_cast<std::uint64_t>(y);
    const std::uint64_t bz = std::bit_cast<std::uint64_t>(z);
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t i = hash(bx, by, bz) & mask;; i = (i + 1) & mask) {
      const int s = slots_[i];
      if (s < 0) {
        if (out_.size() >= static_cast<std::size_t>(INT_MAX)) return -1;
        const int id = static_cast<int>(out_.size());
        out_.emplace_back(x, y, z);
        slots_[i] = id;
        if (2 * out_.size() > slots_.size()) rehash();
        return id;
      }
      const Eigen::Vector3d& p = out_[s];
      if (std::bit_cast<std::uint64_t>(p.x()) == bx && std::bit_cast<std::uint64_t>(p.y()) == by &&
          std::bit_cast<std::uint64_t>(p.z()) == bz) {
        return s;
      }
    }
  }

 private:
  static std::size_t hash(std::uint64_t a, std::uint64_t b, std::uint64_t c) {
    std::uint64_t h = a * 0x9E3779B97F4A7C15ull;
    h ^= (b + 0x632BE59BD9B4E019ull) * 0xC2B2AE3D27D4EB4Full;
    h ^= (c + 0x85EBCA77C2B2AE63ull) * 0x165667B19E3779F9ull;
    h ^= h >> 29;
    h *= 0xBF58476D1CE4E5B9ull;
    h ^= h >> 32;
    return static_cast<std::size_t>(h);
  }
  void place(int id, const Eigen::Vector3d& p) {
    const std::size_t mask = slots_.size() - 1;
    std::size_t i = hash(std::bit_cast<std::uint64_t>(p.x()), std::bit_cast<std::uint64_t>(p.y()),
                         std::bit_cast<std::uint64_t>(p.z())) &
                    mask;
    while (slots_[i] >= 0) i = (i + 1) & mask;
    slots_[i] = id;
  }
  void rehash() {
    slots_.assign(slots_.size() * 2, -1);
    for (std::size_t k = 0; k < out_.size(); ++k) place(static_cast<int>(k), out_[k]);
  }

  std::vector<Eigen::Vector3d>& out_;
  std::vector<int> slots_;
};

Status parse_binary_stl(ByteSource& src, std::vector<Eigen::Vector3d>& vertices,
                        std::vector<std::array<int, 3>>* triangles) {
  const std::string& path = src.path();
  const std::uint64_t size = src.size();
  if (size < kStlHeader) {
    return offset_error(path, size,
                        "a binary STL needs an 84-byte header but the file has only " +
                            std::to_string(size) + " bytes");
  }
  if (!src.require(kStlHeader))
    return src.failed() ? src.error() : offset_error(path, 0, "cannot read the header");
  const std::uint64_t count = load_le32(src.data() + 80);
  src.consume(kStlHeader);
  const std::uint64_t expected = kStlHeader + kStlRecord * count;
  if (size < expected) {
    return offset_error(path, kStlHeader,
                        "header promises " + std::to_string(count) + " triangles (" +
                            std::to_string(kStlRecord * count) +
                            " bytes from byte offset 84) but the file ends at byte offset " +
                            std::to_string(size));
  }
  if (size > expected) {
    return offset_error(path, expected,
                        "the file goes on past the " + std::to_string(count) +
                            " triangles its header promises (file size " + std::to_string(size) +
                            ", expected " + std::to_string(expected) + ")");
  }
  if (count == 0) return offset_error(path, 80, "the binary STL has 0 triangles");

  VertexDedup dedup(vertices, static_cast<std::size_t>(count / 2 + 16));
  if (triangles) triangles->reserve(triangles->size() + static_cast<std::size_t>(count));
  std::uint64_t t = 0;
  while (t < count) {
    if (!src.require(kStlRecord)) {
      if (src.failed()) return src.error();
      return offset_error(path, src.offset(), "the file ends in triangle " + std::to_string(t));
    }
    const std::uint64_t n = std::min<std::uint64_t>(count - t, src.available() / kStlRecord);
    const char* rec = src.data();
    for (std::uint64_t k = 0; k < n; ++k, rec += kStlRecord) {
      std::array<int, 3> tri;
      for (int c = 0; c < 3; ++c) {
        const char* p = rec + 12 + 12 * c;
        const float x = std::bit_cast<float>(load_le32(p));
        const float y = std::bit_cast<float>(load_le32(p + 4));
        const float z = std::bit_cast<float>(load_le32(p + 8));
        if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) [[unlikely]] {
          return offset_error(path, kStlHeader + kStlRecord * (t + k),
                              "triangle " + std::to_string(t + k) + " has a non-finite coordinate");
        }
        tri[c] = dedup.insert(x, y, z);
        if (tri[c] < 0)
          return offset_error(path, kStlHeader + kStlRecord * (t + k),
                              "more than 2^31 - 1 vertices");
      }
      if (triangles) triangles->push_back(tri);
    }
    src.consume(static_cast<std::size_t>(n * kStlRecord));
    t += n;
  }
  return ok_status();
}

Status parse_ascii_stl(ByteSource& src, std::vector<Eigen::Vector3d>& vertices,
                       std::vector<std::array<int, 3>>* triangles) {
  const std::string& path = src.path();
  VertexDedup dedup(vertices,
                    static_cast<std::size_t>(std::min<std::uint64_t>(src.size() / 200, 1u << 24)));
  std::string_view line;
  bool in_loop = false;
  std::uint64_t loop_line = 0;
  int nv = 0;
  std::array<int, 3> tri{};
  std::uint64_t ntri = 0;
  while (src.next_line(line)) {
    Tokenizer tk(line);
    std::string_view kw;
    if (!tk.next(kw)) continue;
    const std::uint64_t ln = src.line_number();
    if (kw == "vertex") {
      if (!in_loop) return line_error(path, ln, "'vertex' outside an 'outer loop'");
      if (nv == 3) return line_error(path, ln, "a facet with more than 3 vertices");
      double c[3];
      std::string_view tok;
      int n = 0;
      while (tk.next(tok)) {
        if (n == 3) return line_error(path, ln, "'vertex' with more than 3 coordinates");
        const NumStatus st = parse_number(tok, c[n]);
        if (st != NumStatus::kOk) {
          return line_error(
              path, ln,
              "vertex coordinate " + std::to_string(n + 1) + ": " + number_problem(tok, st));
        }
        ++n;
      }
      if (n < 3)
        return line_error(path, ln, "'vertex' with " + std::to_string(n) + " coordinates, needs 3");
      if (!std::isfinite(c[0]) || !std::isfinite(c[1]) || !std::isfinite(c[2])) {
        return line_error(path, ln, "vertex has a non-finite coordinate");
      }
      tri[nv] = dedup.insert(c[0], c[1], c[2]);
      if (tri[nv] < 0) return line_error(path, ln, "more than 2^31 - 1 vertices");
      ++nv;
    } else if (kw == "outer") {
      if (in_loop) return line_error(path, ln, "'outer loop' inside a loop");
      in_loop = true;
      loop_line = ln;
      nv = 0;
    } else if (kw == "endloop") {
      if (!in_loop) return line_error(path, ln, "'endloop' without 'outer loop'");
      if (nv != 3) {
        return line_error(path, ln, "a facet with " + std::to_string(nv) + " vertices, expected 3");
      }
      in_loop = false;
      ++ntri;
      if (triangles) triangles->push_back(tri);
    } else if (kw == "solid" || kw == "facet" || kw == "endfacet" || kw == "endsolid") {
      if (in_loop)
        return line_error(path, ln, quoted(kw) + " inside a facet's loop (missing 'endloop')");
    } else {
      return line_error(path, ln, "unexpected " + quoted(kw) + " in an ascii STL");
    }
  }
  if (src.failed()) return src.error();
  if (in_loop) {
    return line_error(path, src.line_number(),
                      "the file ends inside the facet begun on line " + std::to_string(loop_line));
  }
  if (ntri == 0) return line_error(path, src.line_number(), "the ascii STL has no facets");
  return ok_status();
}

}  // namespace

bool looks_like_text(const char* head, std::size_t n) {
  std::size_t odd = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(head[i]);
    if (c == 0) return false;
    if (c < 0x20 && !is_space(static_cast<char>(c)) && c != '\n') ++odd;
  }
  return odd * 100 <= n;
}

bool stl_binary_size_matches(const char* head, std::size_t n, std::uint64_t size) {
  if (n < kStlHeader || size < kStlHeader) return false;
  return size == kStlHeader + kStlRecord * std::uint64_t{load_le32(head + 80)};
}

bool stl_is_binary(const char* head, std::size_t n, std::uint64_t size) {
  if (stl_binary_size_matches(head, n, size)) return true;
  if (!starts_with_solid(head, n)) return true;
  const std::string_view sniff(head, std::min(n, kSniff));
  if (sniff.find("facet") != std::string_view::npos) return false;
  return !looks_like_text(sniff.data(), sniff.size());
}

Status parse_stl(ByteSource& src, std::vector<Eigen::Vector3d>& vertices,
                 std::vector<std::array<int, 3>>* triangles) {
  const std::size_t want = static_cast<std::size_t>(std::min<std::uint64_t>(src.size(), kSniff));
  if (!src.require(want))
    return src.failed() ? src.error() : offset_error(src.path(), 0, "cannot read the file");
  if (stl_is_binary(src.data(), src.available(), src.size()))
    return parse_binary_stl(src, vertices, triangles);
  return parse_ascii_stl(src, vertices, triangles);
}

}  // namespace io

Result<PointCloud> read_stl_points(const std::string& path) {
  auto opened = io::ByteSource::open(path);
  BODYSKIN_TRY(opened);
  PointCloud cloud;
  Status st = io::parse_stl(opened.value(), cloud.positions, &cloud.triangles);
  BODYSKIN_TRY(st);
  return cloud;
}

}  // namespace bodyskin
