// Parsers shared by the point readers (scan_reader.h) and the mesh reader
// (mesh_reader.h): each format's tokenizer exists once (private to bodyskin_io).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/result.h"
#include "io/byte_source.h"

namespace bodyskin::io {

// OBJ `v` lines into `vertices`; with `triangles`, also `f` lines (fan-triangulated,
// indices checked against the vertices defined so far). Other lines are ignored.
// Fails when there is no vertex at all.
Status parse_obj(ByteSource& src, std::vector<Eigen::Vector3d>& vertices,
                 std::vector<std::array<int, 3>>* triangles);

// STL, ascii or binary (decided by stl_is_binary): corners merged when bitwise
// equal, in first-seen order; with `triangles`, the indexed triangles too.
Status parse_stl(ByteSource& src, std::vector<Eigen::Vector3d>& vertices,
                 std::vector<std::array<int, 3>>* triangles);

// True when a file of `size` bytes starting with `head` (n bytes) is a binary STL:
// its size is exactly 84 + 50 * count, or it does not start with "solid", or it
// does but reads as binary (no "facet" and non-text bytes in the first 512).
bool stl_is_binary(const char* head, std::size_t n, std::uint64_t size);

// The size check alone: size == 84 + 50 * (uint32 LE at byte 80).
bool stl_binary_size_matches(const char* head, std::size_t n, std::uint64_t size);

// Whether the first bytes look like text (no NUL, few control characters).
bool looks_like_text(const char* head, std::size_t n);

}  // namespace bodyskin::io
