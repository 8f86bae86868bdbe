#include "exporters/gltf/gltf_export.h"

#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/mesh/mesh.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "core/atomic_file.h"
#include "core/json_text.h"
#include "exporters/output_files.h"

namespace bodyskin {

namespace {

using Json = nlohmann::ordered_json;

// GLB and the buffers are little-endian; arrays are copied from memory as they are.
static_assert(std::endian::native == std::endian::little, "glTF buffers need a little-endian host");

constexpr double kMetresPerMm = 1e-3;
constexpr int kFloat = 5126, kUnsignedShort = 5123, kUnsignedInt = 5125;  // componentType
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;          // bufferView target
constexpr int kTriangles = 4;
// Draco's speed setting (0 smallest .. 10 fastest): 5 is its default balance; the
// smaller settings save a few per cent for several times the encoding time.
constexpr int kDracoSpeed = 5;

// One segment's triangles with their own vertex numbering.
struct Primitive {
  Segment segment;
  std::vector<float> positions;  // metres, xyz per vertex
  std::vector<float> normals;    // unit, xyz per vertex
  std::vector<std::uint32_t> indices;
  std::array<float, 3> min, max;  // of positions
};

std::vector<Primitive> split_by_segment(const Tessellation& tess, const PatchSurface& surface) {
  std::vector<Primitive> out;
  std::vector<int> local(tess.mesh.vertices.size());
  for (Segment seg : kAllSegments) {
    Primitive p{seg, {}, {}, {}, {}, {}};
    std::fill(local.begin(), local.end(), -1);
    for (std::size_t t = 0; t < tess.mesh.triangles.size(); ++t) {
      if (surface.patches[static_cast<std::size_t>(tess.triangle_patch[t])].segment != seg)
        continue;
      for (int v : tess.mesh.triangles[t]) {
        int& l = local[static_cast<std::size_t>(v)];
        if (l < 0) {
          l = static_cast<int>(p.positions.size() / 3);
          for (int c = 0; c < 3; ++c) {
            p.positions.push_back(static_cast<float>(
                tess.mesh.vertices[static_cast<std::size_t>(v)][c] * kMetresPerMm));
            p.normals.push_back(static_cast<float>(tess.normals[static_cast<std::size_t>(v)][c]));
          }
        }
        p.indices.push_back(static_cast<std::uint32_t>(l));
      }
    }
    if (p.indices.empty()) continue;
    p.min.fill(std::numeric_limits<float>::infinity());
    p.max.fill(-std::numeric_limits<float>::infinity());
    for (std::size_t i = 0; i < p.positions.size(); ++i) {
      p.min[i % 3] = std::min(p.min[i % 3], p.positions[i]);
      p.max[i % 3] = std::max(p.max[i % 3], p.positions[i]);
    }
    out.push_back(std::move(p));
  }
  return out;
}

// The binary buffer, every view starting on a 4-byte boundary (accessor alignment).
class BinBuilder {
 public:
  int add(const void* data, std::size_t n, std::optional<int> target, Json& views) {
    bytes_.resize((bytes_.size() + 3) / 4 * 4, 0);
    Json v = {{"buffer", 0}, {"byteOffset", bytes_.size()}, {"byteLength", n}};
    if (target) v["target"] = *target;
    const auto* p = static_cast<const unsigned char*>(data);
    bytes_.insert(bytes_.end(), p, p + n);
    views.push_back(std::move(v));
    return static_cast<int>(views.size()) - 1;
  }
  std::vector<unsigned char>& bytes() { return bytes_; }

 private:
  std::vector<unsigned char> bytes_;
};

Json vec3(const std::array<float, 3>& a) { return Json::array({a[0], a[1], a[2]}); }

bool fits_u16(const Primitive& p) {
  return p.positions.size() / 3 <= std::numeric_limits<std::uint16_t>::max();
}

struct DracoResult {
  std::vector<char> bytes;
  std::uint32_t position_id = 0, normal_id = 0;  // Draco attribute unique ids
  std::size_t points = 0, faces = 0;             // as decoded
  std::array<float, 3> min{}, max{};             // decoded positions
};

// Encodes `p` with positions quantized on the grid `origin` + [0, range]^3, then decodes
// the bytes (the decoded counts and bounds go into the accessors).
Result<DracoResult> draco_encode(const Primitive& p, int bits, const std::array<float, 3>& origin,
                                 float range, const std::string& path) {
  const auto np = static_cast<draco::PointIndex::ValueType>(p.positions.size() / 3);
  draco::Mesh mesh;
  mesh.set_num_points(np);
  auto add = [&](draco::GeometryAttribute::Type type, const std::vector<float>& values) {
    draco::GeometryAttribute ga;
    ga.Init(type, nullptr, 3, draco::DT_FLOAT32, false, sizeof(float) * 3, 0);
    const int id = mesh.AddAttribute(ga, true, np);
    for (draco::PointIndex::ValueType i = 0; i < np; ++i) {
      mesh.attribute(id)->SetAttributeValue(draco::AttributeValueIndex(i), &values[3 * i]);
    }
    return id;
  };
  const int pos = add(draco::GeometryAttribute::POSITION, p.positions);
  const int nrm = add(draco::GeometryAttribute::NORMAL, p.normals);
  mesh.SetNumFaces(p.indices.size() / 3);
  for (std::size_t f = 0; f < p.indices.size() / 3; ++f) {
    mesh.SetFace(draco::FaceIndex(static_cast<std::uint32_t>(f)),
                 {draco::PointIndex(p.indices[3 * f]), draco::PointIndex(p.indices[3 * f + 1]),
                  draco::PointIndex(p.indices[3 * f + 2])});
  }
  draco::Encoder enc;
  enc.SetSpeedOptions(kDracoSpeed, kDracoSpeed);
  enc.SetAttributeExplicitQuantization(draco::GeometryAttribute::POSITION, bits, 3, origin.data(),
                                       range);
  enc.SetAttributeQuantization(draco::GeometryAttribute::NORMAL, kDracoNormalBits);
  draco::EncoderBuffer buf;
  const draco::Status s = enc.EncodeMeshToBuffer(mesh, &buf);
  if (!s.ok()) {
    return Error{ExitCode::kInternal, path + ": Draco encoding of the " + to_string(p.segment) +
                                          " primitive failed: " + s.error_msg_string()};
  }
  DracoResult r;
  r.bytes.assign(buf.data(), buf.data() + buf.size());
  r.position_id = mesh.attribute(pos)->unique_id();
  r.normal_id = mesh.attribute(nrm)->unique_id();

  draco::DecoderBuffer in;
  in.Init(r.bytes.data(), r.bytes.size());
  draco::Decoder dec;
  auto decoded = dec.DecodeMeshFromBuffer(&in);
  const draco::PointAttribute* dp =
      decoded.ok() ? decoded.value()->GetAttributeByUniqueId(r.position_id) : nullptr;
  if (!dp || decoded.value()->num_faces() != mesh.num_faces()) {
    return Error{ExitCode::kInternal, path + ": the Draco encoding of the " +
                                          std::string(to_string(p.segment)) +
                                          " primitive does not decode to its triangles"};
  }
  const draco::Mesh& m = *decoded.value();
  r.points = m.num_points();
  r.faces = m.num_faces();
  r.min.fill(std::numeric_limits<float>::infinity());
  r.max.fill(-std::numeric_limits<float>::infinity());
  for (draco::PointIndex i(0); i < m.num_points(); ++i) {
    float x[3];
    dp->GetMappedValue(i, x);
    for (int c = 0; c < 3; ++c) {
      r.min[c] = std::min(r.min[c], x[c]);
      r.max[c] = std::max(r.max[c], x[c]);
    }
  }
  return r;
}

// RFC 3986 percent-encoding of a file name for a relative URI.
std::string uri_of(const std::string& name) {
  std::string out;
  for (unsigned char c : name) {
    if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~') {
      out += static_cast<char>(c);
    } else {
      static constexpr char kHex[] = "0123456789ABCDEF";
      out += '%';
      out += kHex[c >> 4];
      out += kHex[c & 15];
    }
  }
  return out;
}

Json asset_of(const ExportInput& input, const SurfaceMeasures& m) {
  Json seg = Json::object();
  for (Segment s : kAllSegments) {
    seg[to_string(s)] = m.segment_area_mm2[static_cast<std::size_t>(index_of(s))] * 1e-6;
  }
  Json extras = {{"product", input.product_name}, {"area_m2", m.area_mm2 * 1e-6}};
  if (input.selection.empty()) {
    extras["volume_m3"] = m.volume_mm3 * 1e-9;  // a part encloses nothing
  } else {
    extras["patch_count"] = input.selection.size();
  }
  extras["segment_area_m2"] = std::move(seg);
  return {{"version", "2.0"}, {"generator", "bodyskin"}, {"extras", std::move(extras)}};
}

Status write_glb(const std::string& path, const std::string& json,
                 const std::vector<unsigned char>& bin) {
  auto out = AtomicOutput::create(path);
  BODYSKIN_TRY(out);
  const std::size_t json_padded = (json.size() + 3) / 4 * 4;
  const std::size_t bin_padded = (bin.size() + 3) / 4 * 4;
  const std::size_t total = 12 + 8 + json_padded + (bin.empty() ? 0 : 8 + bin_padded);
  if (total > std::numeric_limits<std::uint32_t>::max()) {
    return output_error(path + ": " + std::to_string(total) + " bytes: too large for GLB");
  }
  auto u32 = [&](std::size_t v) {
    const auto x = static_cast<std::uint32_t>(v);
    out->write(&x, sizeof x);
  };
  out->write("glTF", 4);
  u32(2);
  u32(total);
  u32(json_padded);
  out->write("JSON", 4);
  out->write(json);
  out->write(std::string(json_padded - json.size(), ' '));  // JSON chunk padding: spaces
  if (!bin.empty()) {
    u32(bin_padded);
    out->write("BIN\0", 4);
    out->write(bin.data(), bin.size());
    out->write(std::string(bin_padded - bin.size(), '\0'));
  }
  return out->commit();
}

Status write_gltf_and_bin(const std::string& path, const std::string& bin_path,
                          const std::string& json, const std::vector<unsigned char>& bin) {
  auto gltf = AtomicOutput::create(path);
  BODYSKIN_TRY(gltf);
  auto binf = AtomicOutput::create(bin_path);
  BODYSKIN_TRY(binf);
  binf->write(bin.data(), bin.size());
  gltf->write(json);
  BODYSKIN_RETURN_IF_ERROR(binf->commit());
  const bool bin_in_place = !binf->in_output_set();  // else the OutputSet renames both or neither
  Status s = gltf->commit();
  if (!s.ok() && bin_in_place) {
    std::error_code ec;
    std::filesystem::remove(bin_path, ec);
  }
  return s;
}

// Draco's shared quantization grid: the bounding cube of the whole body.
struct DracoGrid {
  std::array<float, 3> origin{};
  float range = 0;
};

DracoGrid draco_grid(const std::vector<Primitive>& prims) {
  std::array<float, 3> origin{}, hi{};
  origin.fill(std::numeric_limits<float>::infinity());
  hi.fill(-std::numeric_limits<float>::infinity());
  for (const Primitive& p : prims) {
    for (int c = 0; c < 3; ++c) {
      origin[c] = std::min(origin[c], p.min[c]);
      hi[c] = std::max(hi[c], p.max[c]);
    }
  }
  float range = 0;
  for (int c = 0; c < 3; ++c) range = std::max(range, hi[c] - origin[c]);
  // Rounding in origin + range must not leave the top vertices outside the grid.
  range = std::nextafter(range * (1 + 1e-6f), std::numeric_limits<float>::infinity());
  return {origin, range};
}

// The arrays of the document that the primitives append to, and the binary buffer.
struct Scene {
  Json nodes = Json::array(), meshes = Json::array(), accessors = Json::array(),
       views = Json::array(), children = Json::array();
  BinBuilder bin;
};

// One primitive's three accessors (indices, positions, normals) before their common
// fields are set.
struct Accessors {
  Json ind, pos, nrm;
};

// `p` Draco-compressed: one buffer view, referenced by the primitive's extension; the
// accessors get the decoded counts and bounds.
Status add_draco(Scene& scene, const Primitive& p, int draco_bits, const DracoGrid& grid,
                 const std::string& path, Json& prim, Accessors& a) {
  auto enc = draco_encode(p, draco_bits, grid.origin, grid.range, path);
  BODYSKIN_TRY(enc);
  a.ind["count"] = 3 * enc->faces;
  a.pos["count"] = enc->points;
  a.pos["min"] = vec3(enc->min);
  a.pos["max"] = vec3(enc->max);
  a.nrm["count"] = enc->points;
  const int view = scene.bin.add(enc->bytes.data(), enc->bytes.size(), std::nullopt, scene.views);
  prim["extensions"] = {
      {"KHR_draco_mesh_compression",
       {{"bufferView", view},
        {"attributes", {{"POSITION", enc->position_id}, {"NORMAL", enc->normal_id}}}}}};
  return ok_status();
}

// `p` as it is: a buffer view per accessor.
void add_plain(Scene& scene, const Primitive& p, bool u16, Accessors& a) {
  BinBuilder& bin = scene.bin;
  Json& views = scene.views;
  if (u16) {
    const std::vector<std::uint16_t> narrow(p.indices.begin(), p.indices.end());
    a.ind["bufferView"] = bin.add(narrow.data(), narrow.size() * 2, kElementArrayBuffer, views);
  } else {
    a.ind["bufferView"] =
        bin.add(p.indices.data(), p.indices.size() * 4, kElementArrayBuffer, views);
  }
  a.ind["count"] = p.indices.size();
  a.pos["bufferView"] = bin.add(p.positions.data(), p.positions.size() * 4, kArrayBuffer, views);
  a.pos["count"] = p.positions.size() / 3;
  a.pos["min"] = vec3(p.min);
  a.pos["max"] = vec3(p.max);
  a.nrm["bufferView"] = bin.add(p.normals.data(), p.normals.size() * 4, kArrayBuffer, views);
  a.nrm["count"] = p.normals.size() / 3;
}

// `p` as a mesh of one primitive and a child node of the root.
Status add_primitive(Scene& scene, const Primitive& p, const GltfOptions& options,
                     const DracoGrid& grid, const std::string& path) {
  const bool u16 = fits_u16(p);
  Json prim = {{"mode", kTriangles}};
  Accessors a;
  a.ind = {{"componentType", u16 ? kUnsignedShort : kUnsignedInt}, {"type", "SCALAR"}};
  a.pos = {{"componentType", kFloat}, {"type", "VEC3"}};
  a.nrm = {{"componentType", kFloat}, {"type", "VEC3"}};
  if (options.draco) {
    BODYSKIN_RETURN_IF_ERROR(add_draco(scene, p, options.draco_bits, grid, path, prim, a));
  } else {
    add_plain(scene, p, u16, a);
  }
  Json& accessors = scene.accessors;
  const int base = static_cast<int>(accessors.size());
  accessors.push_back(std::move(a.ind));
  accessors.push_back(std::move(a.pos));
  accessors.push_back(std::move(a.nrm));
  prim["indices"] = base;
  prim["attributes"] = {{"POSITION", base + 1}, {"NORMAL", base + 2}};
  scene.meshes.push_back({{"name", to_string(p.segment)}, {"primitives", Json::array({prim})}});
  scene.children.push_back(scene.nodes.size());
  scene.nodes.push_back({{"name", to_string(p.segment)}, {"mesh", scene.meshes.size() - 1}});
  return ok_status();
}

}  // namespace

Status write_gltf(const std::string& path, const Tessellation& tess, const PatchSurface& surface,
                  const ExportInput& input, const GltfOptions& options) {
  const bool binary = options.binary, draco = options.draco;
  const int draco_bits = options.draco_bits;
  if (draco && (draco_bits < 1 || draco_bits > 30)) {
    return usage_error(path + ": Draco position bits must be in 1..30 (got " +
                       std::to_string(draco_bits) + ")");
  }
  const SurfaceMeasures measures = input.measures ? *input.measures : measure_surface(surface);
  const std::vector<Primitive> prims = split_by_segment(tess, surface);

  Json doc;
  doc["asset"] = asset_of(input, measures);
  if (draco) {
    doc["extensionsUsed"] = Json::array({"KHR_draco_mesh_compression"});
    doc["extensionsRequired"] = Json::array({"KHR_draco_mesh_compression"});
  }
  Scene scene;
  scene.nodes.push_back({{"name", input.product_name},
                         {"rotation", Json::array({-std::sqrt(0.5), 0.0, 0.0, std::sqrt(0.5)})}});

  const DracoGrid grid = draco_grid(prims);
  for (const Primitive& p : prims) {
    BODYSKIN_RETURN_IF_ERROR(add_primitive(scene, p, options, grid, path));
  }
  if (!scene.children.empty()) scene.nodes[0]["children"] = std::move(scene.children);

  const std::string bin_path = gltf_buffer_path(path);
  Json buffer = {{"byteLength", scene.bin.bytes().size()}};
  if (!binary) buffer["uri"] = uri_of(std::filesystem::path(bin_path).filename().string());

  doc["scene"] = 0;
  doc["scenes"] = Json::array({Json{{"name", input.product_name}, {"nodes", Json::array({0})}}});
  doc["nodes"] = std::move(scene.nodes);
  if (!scene.meshes.empty()) {
    doc["meshes"] = std::move(scene.meshes);
    doc["accessors"] = std::move(scene.accessors);
    doc["bufferViews"] = std::move(scene.views);
    doc["buffers"] = Json::array({std::move(buffer)});
  }

  if (binary) return write_glb(path, dump_json(doc), scene.bin.bytes());
  return write_gltf_and_bin(path, bin_path, dump_json(doc, 1), scene.bin.bytes());
}

}  // namespace bodyskin
