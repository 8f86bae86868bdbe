// Writes the sample body as glTF for the node check (check_gltf.mjs): plain and Draco,
// .glb and .gltf + .bin, tessellated at the export default (ExportOptions).
// Usage: write_sample_gltf OUTDIR
#include <cstdio>
#include <filesystem>

#include "exporters/gltf/gltf_export.h"
#include "io/scan_reader.h"
#include "reconstruct/reconstruct.h"

int main(int argc, char** argv) {
  using namespace bodyskin;
  if (argc != 2) {
    std::fprintf(stderr, "usage: write_sample_gltf OUTDIR\n");
    return 2;
  }
  const std::filesystem::path dir(argv[1]);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  auto scan = read_scan(BODYSKIN_SAMPLES_DIR "/neutral_scan.ply");
  if (!scan.ok()) {
    std::fprintf(stderr, "error: %s\n", scan.error().message.c_str());
    return 1;
  }
  auto rec = reconstruct(std::move(scan).value(), {});
  if (!rec.ok()) {
    std::fprintf(stderr, "error: %s\n", rec.error().message.c_str());
    return 1;
  }
  const ExportOptions defaults;
  const PatchSurface& surface = rec->patches.surface;
  const Tessellation tess = tessellate_adaptive(surface, defaults.tolerance_mm);
  const ExportInput input{&surface, &rec->measures, "neutral_scan", {}};
  struct File {
    const char* name;
    bool binary, draco;
  };
  for (const File& f : {File{"plain.glb", true, false}, File{"plain.gltf", false, false},
                        File{"draco.glb", true, true}, File{"draco.gltf", false, true}}) {
    const std::string path = (dir / f.name).string();
    const Status s =
        write_gltf(path, tess, surface, input, {f.binary, f.draco, defaults.draco_bits});
    if (!s.ok()) {
      std::fprintf(stderr, "error: %s\n", s.error().message.c_str());
      return 1;
    }
    std::printf("%s: %ju bytes\n", path.c_str(),
                static_cast<std::uintmax_t>(std::filesystem::file_size(path)));
  }
  return 0;
}
