// Helpers for the io tests: a private temp folder, seeded points, byte builders
// for binary files, and an assertion for input errors.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Core>
#include <array>
#include <atomic>
#include <bit>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "core/point_cloud.h"
#include "core/result.h"

namespace bodyskin::iotest {

namespace fs = std::filesystem;

// The largest single allocation since reset (alloc_tracker.cpp replaces operator new).
void reset_max_allocation();
std::size_t max_allocation();

// A fresh folder per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "io";
    for (char& c : name) {
      if (c == '/') c = '_';
    }
    dir_ = fs::path(::testing::TempDir()) / ("bodyskin_io_" + std::to_string(::getpid()) + "_" +
                                             std::to_string(counter++) + "_" + name);
    fs::create_directories(dir_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write(const std::string& name, std::string_view content) const {
    const std::string p = path(name);
    std::ofstream f(p, std::ios::binary);
    f.write(content.data(), static_cast<std::streamsize>(content.size()));
    f.close();
    EXPECT_TRUE(f.good()) << "cannot write " << p;
    return p;
  }
  const fs::path& dir() const { return dir_; }

 private:
  fs::path dir_;
};

// Body-scale points in mm with full-precision doubles, seeded with 42.
inline PointCloud random_cloud(std::size_t n, bool with_intensity, unsigned seed = 42) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> xy(-400.0, 400.0), z(0.0, 1900.0);
  std::uniform_real_distribution<float> in(0.0f, 1.0f);
  PointCloud c;
  for (std::size_t i = 0; i < n; ++i) {
    c.positions.emplace_back(xy(rng), xy(rng), z(rng));
    if (with_intensity) c.intensity.push_back(in(rng));
  }
  return c;
}

inline std::string g17(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}
inline std::string g9(float v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.9g", static_cast<double>(v));
  return b;
}

// Appends binary values in a chosen byte order.
class Bytes {
 public:
  explicit Bytes(bool big_endian = false) : big_(big_endian) {}
  template <class T>
  Bytes& put(T v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (big_ != (std::endian::native == std::endian::big)) {
      for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    }
    s_.append(b, sizeof(T));
    return *this;
  }
  Bytes& raw(std::string_view s) {
    s_.append(s);
    return *this;
  }
  const std::string& str() const { return s_; }
  std::size_t size() const { return s_.size(); }

 private:
  bool big_;
  std::string s_;
};

// Non-ok, kInput, and the message names the file and holds every phrase.
template <class T>
::testing::AssertionResult IsInputError(const Result<T>& r, const std::string& path,
                                        std::initializer_list<std::string> phrases) {
  if (r.ok()) return ::testing::AssertionFailure() << "expected an error, got success";
  const Error& e = r.error();
  if (e.code != ExitCode::kInput) {
    return ::testing::AssertionFailure()
           << "exit code " << static_cast<int>(e.code) << ", expected kInput (3): " << e.message;
  }
  const std::string file = fs::path(path).filename().string();
  if (e.message.find(file) == std::string::npos) {
    return ::testing::AssertionFailure() << "message does not name " << file << ": " << e.message;
  }
  for (const std::string& p : phrases) {
    if (e.message.find(p) == std::string::npos) {
      return ::testing::AssertionFailure() << "message lacks \"" << p << "\": " << e.message;
    }
  }
  // BODYSKIN_IO_SHOW_ERRORS=1 prints every checked message (to review their wording).
  if (std::getenv("BODYSKIN_IO_SHOW_ERRORS")) std::printf("  error: %s\n", e.message.c_str());
  return ::testing::AssertionSuccess() << e.message;
}

inline void expect_same_cloud(const PointCloud& got, const PointCloud& want) {
  ASSERT_EQ(got.size(), want.size());
  ASSERT_EQ(got.intensity.size(), want.intensity.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    ASSERT_EQ(got.positions[i].x(), want.positions[i].x()) << "point " << i;
    ASSERT_EQ(got.positions[i].y(), want.positions[i].y()) << "point " << i;
    ASSERT_EQ(got.positions[i].z(), want.positions[i].z()) << "point " << i;
    if (want.has_intensity()) {
      ASSERT_EQ(got.intensity[i], want.intensity[i]) << "point " << i;
    }
  }
}

// ---- meshes ----------------------------------------------------------------

using Triangle = std::array<Eigen::Vector3d, 3>;

// The unit cube: corner i = (i&1, i>>1&1, i>>2&1); quads counter-clockwise from outside.
inline std::vector<Eigen::Vector3d> cube_vertices() {
  std::vector<Eigen::Vector3d> v;
  for (int i = 0; i < 8; ++i) v.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  return v;
}
inline std::vector<std::array<int, 4>> cube_quads() {
  return {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
}
inline std::vector<Triangle> cube_triangles() {
  const auto v = cube_vertices();
  std::vector<Triangle> t;
  for (const auto& q : cube_quads()) {
    t.push_back({v[q[0]], v[q[1]], v[q[2]]});
    t.push_back({v[q[0]], v[q[2]], v[q[3]]});
  }
  return t;
}

// Binary STL: 80-byte header (padded with NULs), uint32 LE count, 50 bytes per triangle.
inline std::string binary_stl(const std::vector<Triangle>& tris,
                              std::string header80 = "binary stl") {
  header80.resize(80, '\0');
  Bytes b;
  b.raw(header80).put(static_cast<std::uint32_t>(tris.size()));
  for (const Triangle& t : tris) {
    b.put(0.0f).put(0.0f).put(1.0f);
    for (const auto& p : t)
      b.put(static_cast<float>(p.x()))
          .put(static_cast<float>(p.y()))
          .put(static_cast<float>(p.z()));
    b.put(std::uint16_t{0});
  }
  return b.str();
}

// Ascii STL with %.17g coordinates.
inline std::string ascii_stl(const std::vector<Triangle>& tris) {
  std::string s = "solid test\n";
  for (const Triangle& t : tris) {
    s += "  facet normal 0 0 1\n    outer loop\n";
    for (const auto& p : t)
      s += "      vertex " + g17(p.x()) + " " + g17(p.y()) + " " + g17(p.z()) + "\n";
    s += "    endloop\n  endfacet\n";
  }
  return s + "endsolid test\n";
}

}  // namespace bodyskin::iotest
