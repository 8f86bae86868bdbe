// Scan readers: every point-cloud format body scanners write, into one PointCloud.
//
// Readers stream the file in fixed-size chunks (memory is the PointCloud, not the
// file), parse numbers with std::from_chars, and fail with an Error (kInput) whose
// message names the file and the line (text) or byte offset (binary) at fault.
// Coordinates are returned as stored in the file (input units, input up axis);
// core/axes.h converts them.
#pragma once

#include <string>
#include <string_view>

#include "core/point_cloud.h"
#include "core/result.h"

namespace bodyskin {

enum class ScanFormat {
  kAuto,  // by content, the extension breaking ties
  kPly,   // ascii, binary_little_endian, binary_big_endian
  kText,  // XYZ / ASC / PTS / CSV / TXT columns
  kObj,   // `v` lines; faces ignored
  kStl,   // ascii or binary; vertices deduplicated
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

}  // namespace bodyskin
