// Scan readers: every point-cloud format body scanners write, into one PointCloud.
//
// Readers stream the file in fixed-size chunks (memory is the PointCloud, not the
// file), parse numbers with std::from_chars, and fail with an Error (kInput) whose
// message names the file and the line (text) or byte offset (binary) at fault.
// Coordinates are returned as stored in the file (input units, input up axis);
// core/axes.h converts them.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "core/point_cloud.h"
#include "core/result.h"

namespace bodyskin {

enum class ScanFormat {
  kAuto,  // by content, the extension breaking ties
  kPly,   // ascii, binary_little_endian, binary_big_endian; a `face` element as faces
  kText,  // XYZ / ASC / PTS / CSV / TXT columns
  kObj,   // `v` lines, and `f` lines as faces
  kStl,   // ascii or binary; vertices deduplicated, facets as faces
  kPcd,   // PCL's Point Cloud Data: ascii, binary, binary_compressed (LZF)
};

const char* to_string(ScanFormat f);

// The format of `path` judged by its first bytes (and size, for binary STL), the
// extension deciding only where the content is ambiguous.
Result<ScanFormat> detect_scan_format(const std::string& path);

// Read any supported scan. With kAuto the format is detected first.
Result<PointCloud> read_scan(const std::string& path, ScanFormat format = ScanFormat::kAuto);

Result<PointCloud> read_ply(const std::string& path);
Result<PointCloud> read_text_columns(const std::string& path);
Result<PointCloud> read_obj_points(const std::string& path);
Result<PointCloud> read_stl_points(const std::string& path);

// What read_pcd saw beyond the points it returns.
struct PcdStats {
  std::string data;                     // "ascii", "binary" or "binary_compressed"
  std::uint64_t width = 0, height = 0;  // HEIGHT > 1: an organized (image-shaped) cloud
  std::uint64_t points_in_file = 0;     // WIDTH x HEIGHT
  std::uint64_t non_finite = 0;         // points dropped for a NaN or infinite x, y or z
};

// PCD (PCL's format, v0.5-0.7): x y z of any numeric TYPE/SIZE (COUNT 1), and the first
// of the fields intensity / confidence / scalar_intensity / quality (COUNT 1) as the
// intensity. rgb / rgba are colour, not intensity: ignored, like every other field
// (COUNT > 1 fields and PCL's "_" padding skipped). Binary data is little-endian.
// Unlike the other readers, a point with a non-finite coordinate is dropped, not an
// error: PCL marks the missing pixels of organized clouds (KinectFusion, depth cameras)
// with NaN; the organization itself (WIDTH x HEIGHT) is not kept. binary_compressed
// data is decompressed as a whole (its LZF block has no chunks): refused above
// kMaxPcdUncompressed bytes. Errors (kInput) name the file and the line or byte offset.
inline constexpr std::uint64_t kMaxPcdUncompressed = std::uint64_t{1} << 30;  // 1 GiB
Result<PointCloud> read_pcd(const std::string& path, PcdStats* stats = nullptr);

}  // namespace bodyskin
