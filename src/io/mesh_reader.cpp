// read_mesh: OBJ or STL into an indexed TriMesh, through the same tokenizers as
// the point readers (io_internal.h).
#include "io/mesh_reader.h"

#include "io/byte_source.h"
#include "io/io_internal.h"
#include "io/scan_reader.h"

namespace bodyskin {

Result<TriMesh> read_mesh(const std::string& path) {
  auto format = detect_scan_format(path);
  if (!format.ok()) return format.error();
  if (format.value() != ScanFormat::kObj && format.value() != ScanFormat::kStl) {
    return input_error(path + ": not a mesh: the content reads as " +
                       std::string(to_string(format.value())) +
                       ", and meshes are read from OBJ or STL");
  }
  auto opened = io::ByteSource::open(path);
  if (!opened.ok()) return opened.error();
  io::ByteSource& src = opened.value();
  TriMesh mesh;
  if (format.value() == ScanFormat::kObj) {
    Status st = io::parse_obj(src, mesh.vertices, &mesh.triangles);
    if (!st.ok()) return st.error();
    if (mesh.triangles.empty()) {
      return io::line_error(path, src.line_number(), "no faces: a mesh needs 'f' lines");
    }
  } else {
    Status st = io::parse_stl(src, mesh.vertices, &mesh.triangles);
    if (!st.ok()) return st.error();
  }
  return mesh;
}

}  // namespace bodyskin
