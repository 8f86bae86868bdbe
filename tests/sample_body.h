// The bundled sample scan reconstructed with default options: the body every exporter
// suite writes (about 5,000 patches, 0.2 s).
#pragma once

#include <stdexcept>
#include <utility>

#include "core/patch_surface.h"
#include "io/scan_reader.h"
#include "measure/measure.h"
#include "reconstruct/reconstruct.h"

namespace bodyskin::test {

struct SampleSurface {
  PatchSurface surface;
  SurfaceMeasures measures;
};

// Throws when the sample cannot be read or reconstructed (the test then fails with it).
// `patch_size_mm` > 0 overrides the default 25 mm (50 mm: about a quarter of the patches).
inline SampleSurface reconstruct_sample(double patch_size_mm = 0) {
  auto scan = read_scan(BODYSKIN_SAMPLES_DIR "/neutral_scan.ply");
  if (!scan.ok()) throw std::runtime_error(scan.error().message);
  ReconstructOptions options;
  if (patch_size_mm > 0) options.join.patch_size_mm = patch_size_mm;
  auto rec = reconstruct(std::move(scan).value(), options);
  if (!rec.ok()) throw std::runtime_error(rec.error().message);
  return {std::move(rec->patches.surface), rec->measures};
}

}  // namespace bodyskin::test
