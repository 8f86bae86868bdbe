// libFuzzer entry point; built once per target with BODYSKIN_FUZZ_TARGET set to
// one of the functions of fuzz_targets.h (ply, pcd, text, obj, stl, reconstruct, ...).
#include <cstddef>
#include <cstdint>

#include "fuzz_targets.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  bodyskin::fuzz::BODYSKIN_FUZZ_TARGET(data, size);
  return 0;
}
