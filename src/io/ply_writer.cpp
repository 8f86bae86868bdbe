// write_ply: x y z as double, intensity as float when present; through
// AtomicOutput so the file appears complete or not at all.
#include "io/ply_writer.h"

#include <bit>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "core/atomic_file.h"

namespace bodyskin {
namespace {

constexpr std::size_t kFlushAt = std::size_t{1} << 20;

template <class T>
void put_binary(std::vector<char>& buf, T v, bool swap) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (swap) {
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  }
  buf.insert(buf.end(), b, b + sizeof(T));
}

// Shortest text that reads back to exactly the same value.
template <class T>
void put_text(std::vector<char>& buf, T v) {
  char b[64];
  const auto r = std::to_chars(b, b + sizeof b, v);
  buf.insert(buf.end(), b, r.ptr);
}

}  // namespace

Status write_ply(const std::string& path, const PointCloud& cloud, PlyEncoding encoding) {
  const bool with_i = cloud.has_intensity();
  if (with_i && cloud.intensity.size() != cloud.positions.size()) {
    return Error{ExitCode::kInternal, "writing " + path + ": the cloud has " +
                                          std::to_string(cloud.size()) + " points but " +
                                          std::to_string(cloud.intensity.size()) + " intensities"};
  }
  auto out = AtomicOutput::create(path);
  BODYSKIN_TRY(out);

  std::string header = "ply\nformat ";
  switch (encoding) {
    case PlyEncoding::kBinaryLittleEndian:
      header += "binary_little_endian";
      break;
    case PlyEncoding::kBinaryBigEndian:
      header += "binary_big_endian";
      break;
    case PlyEncoding::kAscii:
      header += "ascii";
      break;
  }
  header += " 1.0\ncomment written by bodyskin\nelement vertex " + std::to_string(cloud.size()) +
            "\nproperty double x\nproperty double y\nproperty double z\n";
  if (with_i) header += "property float intensity\n";
  header += "end_header\n";
  out->write(header);

  constexpr bool kBigHost = std::endian::native == std::endian::big;
  const bool swap = (encoding == PlyEncoding::kBinaryBigEndian) != kBigHost;
  std::vector<char> buf;
  buf.reserve(kFlushAt + 256);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d& p = cloud.positions[i];
    if (encoding == PlyEncoding::kAscii) {
      put_text(buf, p.x());
      buf.push_back(' ');
      put_text(buf, p.y());
      buf.push_back(' ');
      put_text(buf, p.z());
      if (with_i) {
        buf.push_back(' ');
        put_text(buf, cloud.intensity[i]);
      }
      buf.push_back('\n');
    } else {
      put_binary(buf, p.x(), swap);
      put_binary(buf, p.y(), swap);
      put_binary(buf, p.z(), swap);
      if (with_i) put_binary(buf, cloud.intensity[i], swap);
    }
    if (buf.size() >= kFlushAt) {
      out->write(buf.data(), buf.size());
      buf.clear();
    }
  }
  out->write(buf.data(), buf.size());
  return out->commit();
}

}  // namespace bodyskin
