// What a batch result is keyed on (docs/BATCH.md, "Resume"): the scan's absolute path,
// its size and a hash of its bytes. A rerun reuses an earlier result only when all three
// (and the options and outputs) are the same, never on file times or input order.
#pragma once

#include <cstdint>
#include <string>

#include "core/result.h"

namespace bodyskin::batch {

struct ScanKey {
  std::string path;         // absolute, lexically normal (symlinks not resolved)
  std::uintmax_t size = 0;  // bytes
  std::string hash;         // XXH3-64 of the bytes, 16 lowercase hex digits

  bool operator==(const ScanKey&) const = default;
};

// Reads `scan` once. Opened with O_NONBLOCK and refused unless fstat says it is a regular
// file, so a FIFO or a device is an error, never a wait. Errors (kInput): missing,
// unreadable, not a regular file; the message names the path.
Result<ScanKey> scan_key(const std::string& scan);

}  // namespace bodyskin::batch
