// The ranges of the options that `bodyskin reconstruct`, `bodyskin batch` and the batch's
// manifests share, in one place: each checks its own input against them (the workbench's
// PATCH_SIZE_RANGE_MM is checked against report.schema.json's, which states the same range).
#pragma once

namespace bodyskin {

inline constexpr double kMinPatchSizeMm = 5.0, kMaxPatchSizeMm = 200.0;   // --patch-size
inline constexpr double kMinToleranceMm = 0.001, kMaxToleranceMm = 10.0;  // --tolerance

}  // namespace bodyskin
