// OBJ: the one tokenizer for `v` and `f` lines, used by read_obj_points (points
// only) and read_mesh (points and faces).
#include <climits>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "io/byte_source.h"
#include "io/io_internal.h"
#include "io/scan_reader.h"

namespace bodyskin {
namespace io {

namespace {

// The vertex index of one face corner "i", "i/t", "i//n" or "i/t/n", 0-based.
// Returns an empty string on success, else the problem.
std::string corner_index(std::string_view tok, std::size_t nverts, int& out) {
  const std::size_t slash = tok.find('/');
  const std::string_view num = tok.substr(0, slash);
  long long i = 0;
  if (parse_number(num, i) != NumStatus::kOk)
    return "face corner " + quoted(tok) + " has no vertex index";
  if (i == 0) return "face corner " + quoted(tok) + ": vertex index 0 (OBJ indices start at 1)";
  const long long n = static_cast<long long>(nverts);
  const long long idx = i > 0 ? i - 1 : n + i;
  if (idx < 0 || idx >= n) {
    return "face corner " + quoted(tok) + " refers to vertex " + std::to_string(i) + " but " +
           std::to_string(n) + (n == 1 ? " vertex is" : " vertices are") + " defined so far";
  }
  out = static_cast<int>(idx);
  return {};
}

}  // namespace

Status parse_obj(ByteSource& src, std::vector<Eigen::Vector3d>& vertices,
                 std::vector<std::array<int, 3>>* triangles) {
  const std::string& path = src.path();
  std::string_view line;
  std::vector<int> corners;
  // A face before any vertex: an error, unless the file turns out to have no vertex at all,
  // which is the error to name then.
  std::optional<Error> face_before_vertices;
  while (src.next_line(line)) {
    Tokenizer tk(line);
    std::string_view kw;
    if (!tk.next(kw)) continue;
    if (kw == "v") {
      const std::uint64_t ln = src.line_number();
      double c[3];
      std::string_view tok;
      int n = 0;
      while (tk.next(tok)) {
        double d;
        const NumStatus st = parse_number(tok, d);
        if (st != NumStatus::kOk) {
          return line_error(
              path, ln, "vertex value " + std::to_string(n + 1) + ": " + number_problem(tok, st));
        }
        if (n < 3) c[n] = d;
        ++n;
      }
      if (n < 3) {
        return line_error(
            path, ln,
            "vertex has " + std::to_string(n) + (n == 1 ? " value" : " values") + ", needs x y z");
      }
      if (!std::isfinite(c[0]) || !std::isfinite(c[1]) || !std::isfinite(c[2])) {
        return line_error(
            path, ln,
            "vertex " + std::to_string(vertices.size() + 1) + " has a non-finite coordinate");
      }
      if (vertices.size() >= static_cast<std::size_t>(INT_MAX)) {
        return line_error(path, ln, "more than 2^31 - 1 vertices");
      }
      vertices.emplace_back(c[0], c[1], c[2]);
      continue;
    }
    if (kw == "f" && triangles != nullptr) {
      const std::uint64_t ln = src.line_number();
      if (vertices.empty()) {
        std::string_view tok;
        int idx = 0;
        if (!face_before_vertices) {
          face_before_vertices = line_error(
              path, ln,
              tk.next(tok) ? corner_index(tok, 0, idx) : "face has 0 corners, needs at least 3");
        }
        continue;
      }
      corners.clear();
      std::string_view tok;
      while (tk.next(tok)) {
        int idx = 0;
        const std::string problem = corner_index(tok, vertices.size(), idx);
        if (!problem.empty()) return line_error(path, ln, problem);
        corners.push_back(idx);
      }
      if (corners.size() < 3) {
        return line_error(path, ln,
                          "face has " + std::to_string(corners.size()) +
                              (corners.size() == 1 ? " corner" : " corners") +
                              ", needs at least 3");
      }
      for (std::size_t k = 1; k + 1 < corners.size(); ++k) {
        triangles->push_back({corners[0], corners[k], corners[k + 1]});
      }
    }
    // Everything else (vn, vt, o, g, s, usemtl, mtllib, l, p, ...) is ignored.
  }
  if (src.failed()) return src.error();
  if (vertices.empty()) {
    return line_error(path, src.line_number(), "no vertices: an OBJ scan needs 'v x y z' lines");
  }
  if (face_before_vertices) return *face_before_vertices;
  return ok_status();
}

}  // namespace io

Result<PointCloud> read_obj_points(const std::string& path) {
  auto opened = io::ByteSource::open(path);
  BODYSKIN_TRY(opened);
  PointCloud cloud;
  Status st = io::parse_obj(opened.value(), cloud.positions, &cloud.triangles);
  BODYSKIN_TRY(st);
  return cloud;
}

}  // namespace bodyskin
