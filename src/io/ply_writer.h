// PLY writer for scans: `x y z` as double and, when present, `intensity` as float.
#pragma once

#include <string>

#include "core/point_cloud.h"
#include "core/result.h"

namespace bodyskin {

enum class PlyEncoding { kBinaryLittleEndian, kBinaryBigEndian, kAscii };

// Writes through AtomicOutput: the file appears complete or not at all.
Status write_ply(const std::string& path, const PointCloud& cloud,
                 PlyEncoding encoding = PlyEncoding::kBinaryLittleEndian);

}  // namespace bodyskin
