#include "batch/input_guard.h"

#include <filesystem>
#include <map>

#include "batch/outdir_layout.h"
#include "core/atomic_file.h"

namespace bodyskin::batch {

namespace fs = std::filesystem;

namespace {

// The directory entry `p` names: its folder with every symlink resolved, and its own
// name (a symlink there is the entry itself, which removing it would remove).
fs::path entry_of(const fs::path& p) {
  std::error_code ec;
  const fs::path abs = fs::absolute(p, ec).lexically_normal();
  return fs::weakly_canonical(abs.parent_path(), ec) / abs.filename();
}

// What `p` finally names: every symlink resolved, the final one too.
fs::path target_of(const fs::path& p) {
  std::error_code ec;
  return fs::weakly_canonical(fs::absolute(p, ec), ec);
}

struct Output {
  std::string path, owner;  // owner: the id whose file it is, or "the batch"
};

}  // namespace

Status check_scans_are_not_outputs(const std::vector<ScanJob>& all,
                                   const std::vector<ScanJob>& selected,
                                   const BatchOptions& options) {
  const fs::path outdir(options.outdir);
  std::vector<Output> outputs;
  std::map<fs::path, std::string> temp_dirs;  // folders whose "*.tmp-<digit>*" are removed
  for (const ScanJob& job : selected) {
    const fs::path dir = outdir / job.id;
    for (const std::string& name : output_files(job)) outputs.push_back({dir / name, job.id});
    for (const char* name : {kResultName, kLogName}) outputs.push_back({dir / name, job.id});
    temp_dirs[entry_of(dir / "x").parent_path()] = job.id;
  }
  for (const char* ext : {".csv", ".jsonl"}) {
    outputs.push_back({outdir / (options.summary_name + ext), "the batch"});
  }
  outputs.push_back({outdir / (kLockPrefix + options.summary_name), "the batch"});
  std::map<fs::path, const Output*> by_path;
  std::map<FileId, const Output*> by_inode;
  for (const Output& o : outputs) {
    by_path.emplace(entry_of(o.path), &o);
    by_path.emplace(target_of(o.path), &o);
    if (auto ino = file_id(o.path)) by_inode.emplace(*ino, &o);
  }
  const fs::path outdir_entry = entry_of(outdir / "x").parent_path();
  for (const ScanJob& job : all) {
    const Output* hit = nullptr;
    std::string how = "is";
    for (const fs::path& p : {entry_of(job.scan), target_of(job.scan)}) {
      if (const auto it = by_path.find(p); !hit && it != by_path.end()) hit = it->second;
    }
    if (const auto ino = file_id(job.scan); !hit && ino) {
      if (const auto it = by_inode.find(*ino); it != by_inode.end()) {
        hit = it->second;
        how = "is the same file (a hard link or symlink) as";
      }
    }
    if (hit) {
      return usage_error(job.scan + ": this scan " + how + " " + hit->path + ", which the batch " +
                         "would remove and write (a file of " + hit->owner +
                         "): give an OUTDIR (-o) where no scan is, or other --formats");
    }
    const fs::path entry = entry_of(job.scan);
    const std::string name = entry.filename().string();
    const auto dir = temp_dirs.find(entry.parent_path());
    const bool removed_as_temp =
        is_temp_name(name) &&
        (dir != temp_dirs.end() ||
         (entry.parent_path() == outdir_entry && name.rfind(options.summary_name + ".", 0) == 0));
    if (removed_as_temp) {
      return usage_error(job.scan + ": the batch removes files named so in " +
                         entry.parent_path().string() +
                         " as temporaries a killed run left: give an OUTDIR (-o) where no scan is");
    }
  }
  return ok_status();
}

}  // namespace bodyskin::batch
