// detect_scan_format / read_scan: the format from the first bytes (and the size,
// for binary STL); the extension only breaks ties.
//
// By content, in this order:
//   "ply" first line                         -> PLY
//   "# .PCD" first line, or a first meaningful line starting with VERSION, FIELDS or
//   COLUMNS (the PCD header's keywords)      -> PCD
//   size == 84 + 50 * count (uint32 at 80)   -> STL (binary, whatever its header says)
//   starts with "solid"                      -> STL (ascii or binary: see stl_is_binary)
//   text whose first meaningful line starts with an OBJ keyword (v, vn, vt, f, o, g,
//   mtllib, usemtl)                          -> OBJ
//   text whose first meaningful line starts with "facet" -> STL
//   text whose first meaningful line starts with a number -> text columns
// Otherwise (a header line of names, or binary bytes) the extension decides:
// .ply .pcd .stl .obj as named, .xyz .asc .pts .csv .txt (and any other, for text) ->
// text columns; binary content with no PLY/PCD/STL extension is an error.
#include <algorithm>
#include <cstring>
#include <string>

#include "io/byte_source.h"
#include "io/io_internal.h"
#include "io/scan_reader.h"

namespace bodyskin {

const char* to_string(ScanFormat f) {
  switch (f) {
    case ScanFormat::kAuto:
      return "auto";
    case ScanFormat::kPly:
      return "ply";
    case ScanFormat::kText:
      return "text";
    case ScanFormat::kObj:
      return "obj";
    case ScanFormat::kStl:
      return "stl";
    case ScanFormat::kPcd:
      return "pcd";
  }
  return "unknown";
}

namespace {

constexpr std::size_t kHead = 4096;

ScanFormat by_extension(const std::string& ext) {
  if (ext == ".ply") return ScanFormat::kPly;
  if (ext == ".pcd") return ScanFormat::kPcd;
  if (ext == ".stl") return ScanFormat::kStl;
  if (ext == ".obj") return ScanFormat::kObj;
  if (ext == ".xyz" || ext == ".asc" || ext == ".pts" || ext == ".csv" || ext == ".txt")
    return ScanFormat::kText;
  return ScanFormat::kAuto;
}

// The first token of the first line that is neither blank nor a comment.
std::string_view first_token(std::string_view head) {
  while (!head.empty()) {
    const std::size_t nl = head.find('\n');
    std::string_view line = io::trim(head.substr(0, nl));
    head = nl == std::string_view::npos ? std::string_view() : head.substr(nl + 1);
    if (line.empty() || line[0] == '#' || (line.size() >= 2 && line[0] == '/' && line[1] == '/'))
      continue;
    io::Tokenizer tk(line);
    std::string_view tok;
    tk.next(tok);
    return tok;
  }
  return {};
}

bool is_obj_keyword(std::string_view t) {
  return t == "v" || t == "vn" || t == "vt" || t == "vp" || t == "f" || t == "o" || t == "g" ||
         t == "mtllib" || t == "usemtl";
}

// The keywords a PCD header starts with (the "# .PCD v0.7" comment is optional).
bool is_pcd_keyword(std::string_view t) {
  return t == "VERSION" || t == "FIELDS" || t == "COLUMNS";
}

}  // namespace

Result<ScanFormat> detect_scan_format(const std::string& path) {
  auto opened = io::ByteSource::open(path);
  BODYSKIN_TRY(opened);
  io::ByteSource& src = opened.value();
  const std::size_t want = static_cast<std::size_t>(std::min<std::uint64_t>(src.size(), kHead));
  if (!src.require(want))
    return src.failed() ? src.error() : io::offset_error(path, 0, "cannot read the file");
  const char* head = src.data();
  const std::size_t n = src.available() < kHead ? src.available() : kHead;
  std::string_view hv(head, n);
  if (hv.substr(0, 3) == "\xEF\xBB\xBF") hv.remove_prefix(3);  // UTF-8 byte-order mark (text files)
  const ScanFormat ext = by_extension(io::extension_of(path));

  if (hv.size() >= 3 && hv.substr(0, 3) == "ply" &&
      (hv.size() == 3 || hv[3] == '\n' || io::is_space(hv[3]))) {
    return ScanFormat::kPly;
  }
  if (hv.substr(0, 6) == "# .PCD" || is_pcd_keyword(first_token(hv))) return ScanFormat::kPcd;
  if (io::stl_binary_size_matches(head, n, src.size())) return ScanFormat::kStl;
  {
    std::size_t i = 0;
    while (i < hv.size() && io::is_space(hv[i])) ++i;
    if (hv.substr(i, 5) == "solid") return ScanFormat::kStl;
  }
  if (io::looks_like_text(head, n)) {
    const std::string_view tok = first_token(hv);
    if (is_obj_keyword(tok)) return ScanFormat::kObj;
    if (tok == "facet") return ScanFormat::kStl;
    double d;
    const std::string_view num = tok.substr(0, tok.find(','));
    if (!num.empty() && io::parse_number(num, d) == io::NumStatus::kOk) return ScanFormat::kText;
    // A header of names, or something unknown: the extension decides.
    return ext == ScanFormat::kAuto ? ScanFormat::kText : ext;
  }
  if (ext == ScanFormat::kPly || ext == ScanFormat::kPcd || ext == ScanFormat::kStl) return ext;
  return io::offset_error(path, 0,
                          "unrecognised scan format: binary content that is neither PLY, PCD nor "
                          "STL (supported: .ply .pcd .xyz .asc .pts .csv .txt .obj .stl)");
}

Result<PointCloud> read_scan(const std::string& path, ScanFormat format) {
  if (format == ScanFormat::kAuto) {
    auto detected = detect_scan_format(path);
    BODYSKIN_TRY(detected);
    format = detected.value();
  }
  switch (format) {
    case ScanFormat::kPly:
      return read_ply(path);
    case ScanFormat::kText:
      return read_text_columns(path);
    case ScanFormat::kObj:
      return read_obj_points(path);
    case ScanFormat::kStl:
      return read_stl_points(path);
    case ScanFormat::kPcd:
      return read_pcd(path);
    case ScanFormat::kAuto:
      break;
  }
  return Error{ExitCode::kInternal, path + ": no reader for the format"};
}

}  // namespace bodyskin
