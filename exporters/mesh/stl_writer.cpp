#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <limits>

#include "core/atomic_file.h"
#include "exporters/mesh/mesh_export.h"

namespace bodyskin {

namespace {

// STL is little-endian; the records are copied from memory as they are.
static_assert(std::endian::native == std::endian::little, "binary STL needs a little-endian host");

constexpr std::size_t kHeaderBytes = 80;
constexpr std::size_t kRecordBytes = 50;  // normal, 3 vertices (12 float32), attribute (u16)

char* put_vector(char* out, const Eigen::Vector3d& v) {
  const float f[3] = {static_cast<float>(v.x()), static_cast<float>(v.y()),
                      static_cast<float>(v.z())};
  std::memcpy(out, f, sizeof f);
  return out + sizeof f;
}

}  // namespace

Status write_stl(const std::string& path, const Tessellation& tess, std::string_view solid_name) {
  const auto& tris = tess.mesh.triangles;
  const auto& x = tess.mesh.vertices;
  if (tris.size() > std::numeric_limits<std::uint32_t>::max()) {
    return output_error(path + ": too many triangles for binary STL (" +
                        std::to_string(tris.size()) + ")");
  }
  auto out = AtomicOutput::create(path);
  BODYSKIN_TRY(out);

  // Header: not starting with "solid", which would make readers take it for ASCII STL.
  std::string header = "bodyskin binary STL, mm: ";
  header += solid_name;
  header.resize(kHeaderBytes, ' ');
  out->write(header);
  const auto count = static_cast<std::uint32_t>(tris.size());
  out->write(&count, sizeof count);

  constexpr std::size_t kChunk = 4096;  // records per write
  std::string buf(kChunk * kRecordBytes, '\0');
  for (std::size_t first = 0; first < tris.size(); first += kChunk) {
    const std::size_t n = std::min(kChunk, tris.size() - first);
    char* p = buf.data();
    for (std::size_t i = first; i < first + n; ++i) {
      const auto& t = tris[i];
      const Eigen::Vector3d f = (x[t[1]] - x[t[0]]).cross(x[t[2]] - x[t[0]]);
      const double len = f.norm();
      p = put_vector(p, len > 0.0 ? Eigen::Vector3d(f / len) : Eigen::Vector3d::Zero());
      for (int k = 0; k < 3; ++k) p = put_vector(p, x[t[k]]);
      std::memset(p, 0, 2);  // attribute byte count: none
      p += 2;
    }
    out->write(buf.data(), n * kRecordBytes);
  }
  return out->commit();
}

}  // namespace bodyskin
