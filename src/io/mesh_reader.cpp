// read_mesh: OBJ or STL into an indexed TriMesh, through the same tokenizers as
// the point readers (io_internal.h).
#include "io/mesh_reader.h"

#include "io/byte_source.h"
#include "io/io_internal.h"
#include "io/scan_reader.h"

namespace bodyskin {

Result<TriMesh> read_mesh(const std::string& path) {
  auto format = detect_scan_format(path);
  BODYSKIN_TRY(format);
  if (format.value() != ScanFormat::kObj && format.value() != ScanFormat::kStl) {
    return input_error(path + ": not a mesh: the content reads as " +
                       std::string(to_string(format.value())) +
                       ", and meshes are read from OBJ or STL");
  }
  auto opened = io::ByteSource::open(path);
  BODYSKIN_TRY(opened);
  io::ByteSource& src = opened.value();
  TriMesh mesh;
  if (format.value() == ScanFormat::kObj) {
    Status st = io::parse_obj(src, mesh.vertices, &mesh.triangles);
    BODYSKIN_TRY(st);
    if (mesh.triangles.empty()) {
      return io::line_error(path, src.line_number(), "no faces: a mesh needs 'f' lines");
    }
  } else {
    Status st = io::parse_stl(src, mesh.vertices, &mesh.triangles);
    BODYSKIN_TRY(st);
  }
  return mesh;
}

}  // namespace bodyskin
