// Reading bodyskin's glTF files back, independently of the writer: plain files through
// tinygltf 2.7's loader; Draco files by parsing the GLB's JSON chunk and decoding each
// primitive with draco::Decoder (the Debian build of tinygltf has no Draco support, and
// its loader rejects an indices accessor without a bufferView, as KHR_draco_mesh_
// compression has it).
#pragma once

#include <draco/compression/decode.h>
#include <tiny_gltf.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/tri_mesh.h"

namespace bodyskin::test {

struct ReadPrimitive {
  std::string name;              // of the mesh
  std::vector<float> positions;  // xyz, metres
  std::vector<float> normals;
  std::vector<std::uint32_t> indices;
};

struct ReadGltf {
  std::string error;  // empty when read
  nlohmann::json json;
  std::vector<ReadPrimitive> primitives;
};

inline std::vector<unsigned char> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The JSON and BIN chunks of a GLB.
inline bool split_glb(const std::vector<unsigned char>& f, std::string* json,
                      std::vector<unsigned char>* bin) {
  auto u32 = [&](std::size_t at) {
    std::uint32_t v;
    std::memcpy(&v, f.data() + at, 4);
    return v;
  };
  if (f.size() < 20 || std::memcmp(f.data(), "glTF", 4) != 0 || u32(8) != f.size()) return false;
  const std::uint32_t jl = u32(12);
  if (u32(16) != 0x4E4F534Au || 20 + jl > f.size()) return false;
  json->assign(reinterpret_cast<const char*>(f.data()) + 20, jl);
  const std::size_t b = 20 + jl;
  if (b + 8 <= f.size()) {
    const std::uint32_t bl = u32(b);
    if (u32(b + 4) != 0x004E4942u || b + 8 + bl > f.size()) return false;
    bin->assign(f.begin() + static_cast<std::ptrdiff_t>(b + 8),
                f.begin() + static_cast<std::ptrdiff_t>(b + 8 + bl));
  }
  return true;
}

template <class T>
std::vector<T> accessor_values(const tinygltf::Model& m, int index) {
  const tinygltf::Accessor& a = m.accessors[static_cast<std::size_t>(index)];
  const tinygltf::BufferView& v = m.bufferViews[static_cast<std::size_t>(a.bufferView)];
  const auto& data = m.buffers[static_cast<std::size_t>(v.buffer)].data;
  const int comps = a.type == TINYGLTF_TYPE_VEC3 ? 3 : 1;
  std::vector<T> out(a.count * static_cast<std::size_t>(comps));
  std::memcpy(out.data(), data.data() + v.byteOffset + a.byteOffset, out.size() * sizeof(T));
  return out;
}

// A plain (uncompressed) .glb or .gltf through tinygltf.
inline ReadGltf read_plain(const std::string& path, bool binary) {
  ReadGltf r;
  tinygltf::TinyGLTF loader;
  tinygltf::Model m;
  std::string err, warn;
  const bool ok = binary ? loader.LoadBinaryFromFile(&m, &err, &warn, path)
                         : loader.LoadASCIIFromFile(&m, &err, &warn, path);
  if (!ok) {
    r.error = "tinygltf: " + err;
    return r;
  }
  if (binary) {
    std::string json;
    std::vector<unsigned char> bin;
    split_glb(read_bytes(path), &json, &bin);
    r.json = nlohmann::json::parse(json);
  } else {
    const auto bytes = read_bytes(path);
    r.json = nlohmann::json::parse(bytes.begin(), bytes.end());
  }
  for (const tinygltf::Mesh& mesh : m.meshes) {
    for (const tinygltf::Primitive& p : mesh.primitives) {
      ReadPrimitive rp;
      rp.name = mesh.name;
      rp.positions = accessor_values<float>(m, p.attributes.at("POSITION"));
      rp.normals = accessor_values<float>(m, p.attributes.at("NORMAL"));
      if (m.accessors[static_cast<std::size_t>(p.indices)].componentType ==
          TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
        const auto narrow = accessor_values<std::uint16_t>(m, p.indices);
        rp.indices.assign(narrow.begin(), narrow.end());
      } else {
        rp.indices = accessor_values<std::uint32_t>(m, p.indices);
      }
      r.primitives.push_back(std::move(rp));
    }
  }
  return r;
}

// A Draco .glb: every primitive decoded from its KHR_draco_mesh_compression bufferView.
inline ReadGltf read_draco_glb(const std::string& path) {
  ReadGltf r;
  std::string json;
  std::vector<unsigned char> bin;
  if (!split_glb(read_bytes(path), &json, &bin)) {
    r.error = "not a GLB";
    return r;
  }
  r.json = nlohmann::json::parse(json);
  for (const auto& mesh : r.json.at("meshes")) {
    for (const auto& p : mesh.at("primitives")) {
      const auto& ext = p.at("extensions").at("KHR_draco_mesh_compression");
      const auto& view = r.json.at("bufferViews").at(ext.at("bufferView").get<std::size_t>());
      const std::size_t off = view.value("byteOffset", std::size_t{0});
      draco::DecoderBuffer buf;
      buf.Init(reinterpret_cast<const char*>(bin.data()) + off,
               view.at("byteLength").get<std::size_t>());
      draco::Decoder dec;
      auto decoded = dec.DecodeMeshFromBuffer(&buf);
      if (!decoded.ok()) {
        r.error = "Draco: " + decoded.status().error_msg_string();
        return r;
      }
      const draco::Mesh& dm = *decoded.value();
      ReadPrimitive rp;
      rp.name = mesh.value("name", "");
      for (const char* name : {"POSITION", "NORMAL"}) {
        const draco::PointAttribute* a =
            dm.GetAttributeByUniqueId(ext.at("attributes").at(name).get<std::uint32_t>());
        if (!a) {
          r.error = std::string("Draco: no attribute for ") + name;
          return r;
        }
        auto& out = std::string(name) == "POSITION" ? rp.positions : rp.normals;
        out.resize(3 * dm.num_points());
        for (draco::PointIndex i(0); i < dm.num_points(); ++i) {
          a->GetMappedValue(i, &out[3 * i.value()]);
        }
      }
      for (draco::FaceIndex f(0); f < dm.num_faces(); ++f) {
        for (int k = 0; k < 3; ++k) rp.indices.push_back(dm.face(f)[k].value());
      }
      r.primitives.push_back(std::move(rp));
    }
  }
  return r;
}

// All primitives as one mesh, vertices with exactly equal positions welded (metres).
// Triangles that weld into a repeated vertex are dropped (Draco's quantization merges
// vertices closer than its step, as at the tips of collapsed patch rows).
inline TriMesh weld_exact(const std::vector<ReadPrimitive>& prims) {
  TriMesh m;
  std::map<std::array<float, 3>, int> ids;
  for (const ReadPrimitive& p : prims) {
    std::vector<int> local(p.positions.size() / 3);
    for (std::size_t i = 0; i < local.size(); ++i) {
      const std::array<float, 3> key = {p.positions[3 * i], p.positions[3 * i + 1],
                                        p.positions[3 * i + 2]};
      auto [it, fresh] = ids.try_emplace(key, static_cast<int>(m.vertices.size()));
      if (fresh) m.vertices.emplace_back(key[0], key[1], key[2]);
      local[i] = it->second;
    }
    for (std::size_t t = 0; t + 2 < p.indices.size(); t += 3) {
      const int a = local[p.indices[t]], b = local[p.indices[t + 1]], c = local[p.indices[t + 2]];
      if (a != b && b != c && c != a) m.triangles.push_back({a, b, c});
    }
  }
  return m;
}

}  // namespace bodyskin::test
