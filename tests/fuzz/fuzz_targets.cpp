#include "fuzz_targets.h"

#include <sys/mman.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>

#include "batch/job_list.h"
#include "cli/cli_util.h"
#include "core/json_text.h"
#include "io/mesh_reader.h"
#include "io/scan_reader.h"
#include "reconstruct/reconstruct.h"

namespace bodyskin::fuzz {
namespace {

// The readers take a path (ByteSource opens and streams it). An anonymous
// in-memory file, opened again through /proc/self/fd, gives them one without
// touching the disk and without a second, byte-source API to keep in step.
class MemFile {
 public:
  MemFile(const std::uint8_t* data, std::size_t size) {
    fd_ = ::memfd_create("bodyskin_fuzz", MFD_CLOEXEC);
    if (fd_ < 0) std::abort();
    std::size_t done = 0;
    while (done < size) {
      const ssize_t n = ::write(fd_, data + done, size - done);
      if (n <= 0) std::abort();
      done += static_cast<std::size_t>(n);
    }
    path_ = "/proc/self/fd/" + std::to_string(fd_);
  }
  MemFile(const MemFile&) = delete;
  MemFile& operator=(const MemFile&) = delete;
  ~MemFile() { ::close(fd_); }
  const std::string& path() const { return path_; }

 private:
  int fd_ = -1;
  std::string path_;
};

// Above this the pipeline's cost (seconds per scan) would drown the fuzzer's
// executions per second; the readers alone are fuzzed at any size.
constexpr std::size_t kMaxReconstructPoints = 20000;

}  // namespace

void ply(const std::uint8_t* data, std::size_t size) {
  const MemFile f(data, size);
  (void)read_ply(f.path());
}

void pcd(const std::uint8_t* data, std::size_t size) {
  const MemFile f(data, size);
  PcdStats stats;
  (void)read_pcd(f.path(), &stats);
}

void text(const std::uint8_t* data, std::size_t size) {
  const MemFile f(data, size);
  (void)read_text_columns(f.path());
}

void obj(const std::uint8_t* data, std::size_t size) {
  const MemFile f(data, size);
  (void)read_obj_points(f.path());
  (void)read_mesh(f.path());
}

void stl(const std::uint8_t* data, std::size_t size) {
  const MemFile f(data, size);
  (void)read_stl_points(f.path());
  (void)read_mesh(f.path());
}

void reconstruct(const std::uint8_t* data, std::size_t size) {
  const MemFile f(data, size);
  auto cloud = read_scan(f.path());
  if (!cloud.ok() || cloud->size() > kMaxReconstructPoints) return;
  ReconstructOptions options;
  options.sample.max_points = kMaxReconstructPoints;  // a mesh's surface: as many samples at most
  (void)bodyskin::reconstruct(std::move(*cloud), options);
}

// Batch manifests: the CSV parser, the per-row options and the ids.
void manifest(const std::uint8_t* data, std::size_t size) {
  const MemFile f(data, size);
  std::vector<bool> explicit_ids;
  auto jobs = batch::parse_manifest(f.path(), batch::ScanSettings{}, explicit_ids);
  if (!jobs.ok()) return;
  std::vector<std::string> ids;
  for (const batch::ScanJob& j : *jobs) ids.push_back(j.id);
  (void)batch::assign_ids(ids, explicit_ids);
}

void names(const std::uint8_t* data, std::size_t size) {
  const std::string name(reinterpret_cast<const char*>(data), size);
  nlohmann::json j;
  j["scan"] = name;
  j[name] = {name, 1};
  const std::string text = dump_json(j);  // threw type_error.316 on such bytes
  if (unescaped_json(nlohmann::json::parse(text)) != j) std::abort();
  if (unescape_non_utf8(escape_non_utf8(name)) != name) std::abort();
}

void option_value(const std::uint8_t* data, std::size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  const CLI::Validator finite = cli::finite_number();
  if (!finite(text).empty()) return;  // refused
  // Accepted: CLI11 converts it as a double option does; a NaN or infinity must not come out.
  double v = 0;
  if (CLI::detail::lexical_conversion<double, double>({text}, v) && !std::isfinite(v)) {
    std::abort();
  }
}

const std::vector<Target>& targets() {
  static const std::vector<Target> kTargets = {
      {"ply", ply},           {"pcd", pcd},     {"text", text},
      {"obj", obj},           {"stl", stl},     {"reconstruct", reconstruct},
      {"manifest", manifest}, {"names", names}, {"option_value", option_value}};
  return kTargets;
}

}  // namespace bodyskin::fuzz
