#include <array>
#include <charconv>
#include <vector>

#include "core/atomic_file.h"
#include "exporters/mesh/mesh_export.h"

namespace bodyskin {

namespace {

// Six decimals: 1 nm on positions in mm, 1e-6 on unit normals; far below any
// tessellation tolerance, and correctly rounded by to_chars.
constexpr int kDecimals = 6;

class LineBuffer {
 public:
  explicit LineBuffer(AtomicOutput& out) : out_(out) {}
  ~LineBuffer() { flush(); }
  LineBuffer(const LineBuffer&) = delete;
  LineBuffer& operator=(const LineBuffer&) = delete;

  void text(std::string_view s) {
    reserve(s.size());
    buf_.append(s);
  }
  void number(double d) {
    reserve(kMaxNumber);
    char tmp[kMaxNumber];
    const auto r = std::to_chars(tmp, tmp + kMaxNumber, d, std::chars_format::fixed, kDecimals);
    buf_.append(tmp, r.ptr);
  }
  void index(std::size_t i) {
    reserve(kMaxNumber);
    char tmp[kMaxNumber];
    const auto r = std::to_chars(tmp, tmp + kMaxNumber, i);
    buf_.append(tmp, r.ptr);
  }
  void flush() {
    out_.write(buf_);
    buf_.clear();
  }

 private:
  // Fixed notation of a double with 6 decimals needs at most 309 + 1 + 6 + sign digits;
  // coordinates here are finite and small, but the bound is cheap.
  static constexpr std::size_t kMaxNumber = 330;
  static constexpr std::size_t kFlushBytes = 1 << 16;
  void reserve(std::size_t n) {
    if (buf_.size() + n > kFlushBytes) flush();
  }
  AtomicOutput& out_;
  std::string buf_;
};

}  // namespace

Status write_obj(const std::string& path, const Tessellation& tess, const PatchSurface& surface) {
  auto out = AtomicOutput::create(path);
  BODYSKIN_TRY(out);
  const auto& x = tess.mesh.vertices;
  const auto& tris = tess.mesh.triangles;
  {
    LineBuffer b(*out);
    b.text("# bodyskin OBJ: ");
    b.index(x.size());
    b.text(" vertices, ");
    b.index(tris.size());
    b.text(" triangles, millimetres, one group per body segment\n");
    for (const Eigen::Vector3d& p : x) {
      b.text("v ");
      b.number(p.x());
      b.text(" ");
      b.number(p.y());
      b.text(" ");
      b.number(p.z());
      b.text("\n");
    }
    for (const Eigen::Vector3d& n : tess.normals) {
      b.text("vn ");
      b.number(n.x());
      b.text(" ");
      b.number(n.y());
      b.text(" ");
      b.number(n.z());
      b.text("\n");
    }
    std::array<std::vector<std::size_t>, kSegmentCount> by_segment;
    for (std::size_t t = 0; t < tris.size(); ++t) {
      const Segment s = surface.patches[static_cast<std::size_t>(tess.triangle_patch[t])].segment;
      by_segment[static_cast<std::size_t>(index_of(s))].push_back(t);
    }
    for (Segment s : kAllSegments) {
      const auto& list = by_segment[static_cast<std::size_t>(index_of(s))];
      if (list.empty()) continue;
      b.text("o ");
      b.text(to_string(s));
      b.text("\ng ");
      b.text(to_string(s));
      b.text("\n");
      for (std::size_t t : list) {
        b.text("f");
        for (int k = 0; k < 3; ++k) {
          const std::size_t v = static_cast<std::size_t>(tris[t][k]) + 1;  // OBJ counts from 1
          b.text(" ");
          b.index(v);
          b.text("//");
          b.index(v);
        }
        b.text("\n");
      }
    }
  }
  return out->commit();
}

}  // namespace bodyskin
