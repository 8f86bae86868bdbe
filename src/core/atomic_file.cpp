#include "core/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "core/temp_registry.h"

// How atomic_file.h's outputs work (the contracts are in the header).
//
// Why. A failed or interrupted run must never leave a half-written output (DESIGN.md,
// "Errors"; the README's "Reliability"), so each file is written under a temporary name
// beside it, "<path>.tmp-<pid>-<n>" (temp_prefix gives all but the counter, e.g. to
// remove what a writer that died left behind), and renamed into place only when complete.
// Every temporary is registered for the signal handlers (temp_registry.h).
//
// AtomicOutput and AtomicPath. While an OutputSet that holds `path` is open, AtomicOutput
// and AtomicPath of `path` write the temporary the set made and their commit() only
// completes it: the set renames it, with all the others, in commit_all(). Otherwise each
// renames its own file. AtomicPath is for writers that open the output by name themselves
// (OpenCASCADE's STEP writer); its temporary is created (empty) at once, so a missing or
// read-only directory fails in create(), before any work.
//
// OutputSet: every file one run writes, put in place together. open() creates each path's
// temporary at once, so that a missing or read-only directory, or a full disk's inode
// table, fails before any work. The writers then write those temporaries through
// AtomicOutput / AtomicPath (in this process or in a child forked from it, which writes the
// same files). commit_all(), called once every writer has succeeded, renames them all;
// otherwise the destructor removes them all, and every previous file at those paths stays
// as it was. Before the first rename commit_all() checks that every directory is still
// writable and no path has become a directory, the failures a rename can meet there; one
// that fails anyway is reported with the paths already in place. commit_only() puts a
// failed run's evidence in place: its report and the debug files of the stages that ran;
// the other temporaries stay for the destructor, and their previous files as they were.
//
// FileId is the rule check_distinct_outputs and the batch's input guard share: two names
// are one file when they have the same device and inode (same st_dev, st_ino). Outputs are
// checked before any work: an output must never overwrite what is read.

namespace bodyskin {

namespace {
std::atomic<unsigned> g_counter{0};
OutputSet* g_open_set = nullptr;  // the OutputSet open in this process, if any

std::string describe_errno(int e) { return std::strerror(e); }
std::string temp_name(const std::string& path) {
  return temp_prefix(path, ::getpid()) + std::to_string(g_counter.fetch_add(1));
}
Error too_many(const std::string& path) {
  return output_error("cannot create " + path + ": more than " +
                      std::to_string(kMaxRegisteredTemps) +
                      " outputs at once, or a path longer than PATH_MAX");
}
const std::string* set_temp_of(const std::string& path) {
  return g_open_set ? g_open_set->temp_of(path) : nullptr;
}
}  // namespace

std::string temp_prefix(const std::string& path, long pid) {
  return path + ".tmp-" + std::to_string(pid) + "-";
}

Result<AtomicOutput> AtomicOutput::create(const std::string& path) {
  if (const std::string* tmp = set_temp_of(path)) {
    std::FILE* f = std::fopen(tmp->c_str(), "wb");
    if (!f) return output_error("cannot create " + path + ": " + describe_errno(errno));
    return AtomicOutput(path, *tmp, f, -1, true);
  }
  std::string tmp = temp_name(path);
  const int slot = register_temp(tmp);  // before the file exists: a signal finds it either way
  if (slot < 0) return too_many(path);
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) {
    const int e = errno;
    unregister_temp(slot);
    return output_error("cannot create " + path + ": " + describe_errno(e));
  }
  return AtomicOutput(path, std::move(tmp), f, slot, false);
}

AtomicOutput::AtomicOutput(AtomicOutput&& o) noexcept
    : path_(std::move(o.path_)),
      tmp_(std::move(o.tmp_)),
      file_(o.file_),
      errno_(o.errno_),
      slot_(o.slot_),
      in_set_(o.in_set_) {
  o.file_ = nullptr;
  o.tmp_.clear();
  o.slot_ = -1;
}

AtomicOutput::~AtomicOutput() { discard(); }

void AtomicOutput::discard() {
  if (file_) std::fclose(file_);
  file_ = nullptr;
  if (!tmp_.empty() && !in_set_) std::remove(tmp_.c_str());
  tmp_.clear();
  unregister_temp(slot_);
  slot_ = -1;
}

void AtomicOutput::write(const void* data, std::size_t n) {
  if (!file_ || errno_ != 0 || n == 0) return;
  if (std::fwrite(data, 1, n, file_) != n) errno_ = errno ? errno : EIO;
}

Status AtomicOutput::commit() {
  if (!file_) return output_error("writing " + path_ + ": output already closed");
  if (errno_ == 0 && std::ferror(file_)) errno_ = EIO;
  if (errno_ == 0 && std::fflush(file_) != 0) errno_ = errno;
  const int close_rc = std::fclose(file_);
  file_ = nullptr;
  if (errno_ == 0 && close_rc != 0) errno_ = errno;
  if (errno_ != 0) {
    const int e = errno_;
    discard();
    return output_error("writing " + path_ + ": " + describe_errno(e));
  }
  if (in_set_) {  // complete: the set puts it in place with the others
    tmp_.clear();
    return ok_status();
  }
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
    const int e = errno;
    discard();
    return output_error("cannot move the finished file into place at " + path_ + ": " +
                        describe_errno(e));
  }
  tmp_.clear();
  unregister_temp(slot_);
  slot_ = -1;
  return ok_status();
}

Result<AtomicPath> AtomicPath::create(const std::string& path) {
  if (const std::string* tmp = set_temp_of(path)) return AtomicPath(path, *tmp, -1, true);
  std::string tmp = temp_name(path);
  const int slot = register_temp(tmp);
  if (slot < 0) return too_many(path);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) {
    const int e = errno;
    unregister_temp(slot);
    return output_error("cannot create " + path + ": " + describe_errno(e));
  }
  ::close(fd);
  return AtomicPath(path, std::move(tmp), slot, false);
}

AtomicPath::AtomicPath(AtomicPath&& o) noexcept
    : path_(std::move(o.path_)), tmp_(std::move(o.tmp_)), slot_(o.slot_), in_set_(o.in_set_) {
  o.tmp_.clear();
  o.slot_ = -1;
}

AtomicPath::~AtomicPath() {
  if (!tmp_.empty() && !in_set_) std::remove(tmp_.c_str());
  unregister_temp(slot_);
}

Status AtomicPath::commit() {
  if (tmp_.empty()) return output_error("writing " + path_ + ": output already closed");
  if (in_set_) {
    tmp_.clear();
    return ok_status();
  }
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
    const int e = errno;
    std::remove(tmp_.c_str());
    tmp_.clear();
    unregister_temp(slot_);
    slot_ = -1;
    return output_error("cannot move the finished file into place at " + path_ + ": " +
                        describe_errno(e));
  }
  tmp_.clear();
  unregister_temp(slot_);
  slot_ = -1;
  return ok_status();
}

Result<std::unique_ptr<OutputSet>> OutputSet::open(const std::vector<std::string>& paths) {
  if (g_open_set) return Error{ExitCode::kInternal, "OutputSet: a set is open already"};
  std::unique_ptr<OutputSet> set(new OutputSet());
  for (const std::string& path : paths) {
    if (set->temp_of(path)) return usage_error(path + ": given twice as an output");
    Entry e{path, temp_name(path), -1};
    e.slot = register_temp(e.tmp);
    if (e.slot < 0) return too_many(path);
    const int fd = ::open(e.tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0) {
      const int err = errno;
      unregister_temp(e.slot);
      return output_error("cannot create " + path + ": " + describe_errno(err));
    }
    ::close(fd);
    set->entries_.push_back(std::move(e));  // from here on the destructor removes it
  }
  g_open_set = set.get();
  return set;
}

OutputSet::~OutputSet() {
  for (const Entry& e : entries_) {
    if (!e.tmp.empty()) std::remove(e.tmp.c_str());
    unregister_temp(e.slot);
  }
  if (g_open_set == this) g_open_set = nullptr;
}

const std::string* OutputSet::temp_of(const std::string& path) const {
  for (const Entry& e : entries_) {
    if (e.path == path) return &e.tmp;
  }
  return nullptr;
}

Status OutputSet::commit_all() {
  std::vector<Entry*> all;
  for (Entry& e : entries_) all.push_back(&e);
  return commit_entries(all);
}

Status OutputSet::commit_only(const std::vector<std::string>& paths) {
  std::vector<Entry*> some;
  for (const std::string& path : paths) {
    const auto it = std::find_if(entries_.begin(), entries_.end(),
                                 [&](const Entry& e) { return e.path == path && !e.tmp.empty(); });
    if (it == entries_.end()) {
      return Error{ExitCode::kInternal, "OutputSet: " + path + " is not an output of this run"};
    }
    some.push_back(&*it);
  }
  return commit_entries(some);
}

Status OutputSet::commit_entries(const std::vector<Entry*>& entries) {
  namespace fs = std::filesystem;
  InterruptsBlocked blocked;
  for (const Entry* entry : entries) {
    const Entry& e = *entry;
    const fs::path p(e.path);
    const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
    std::error_code ec;
    if (fs::is_directory(p, ec)) return output_error(e.path + ": is a directory");
    if (::access(dir.c_str(), W_OK) != 0) {
      return output_error(e.path + ": directory not writable: " + dir.string());
    }
  }
  std::string done;
  for (Entry* entry : entries) {
    Entry& e = *entry;
    if (std::rename(e.tmp.c_str(), e.path.c_str()) != 0) {
      const int err = errno;
      return output_error("cannot move the finished file into place at " + e.path + ": " +
                          describe_errno(err) +
                          (done.empty() ? std::string() : " (already in place: " + done + ")"));
    }
    e.tmp.clear();
    unregister_temp(e.slot);
    e.slot = -1;
    done += (done.empty() ? "" : ", ") + e.path;
  }
  return ok_status();
}

std::optional<FileId> file_id(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return std::nullopt;
  return FileId{static_cast<std::uint64_t>(st.st_dev), static_cast<std::uint64_t>(st.st_ino)};
}

Status check_distinct_outputs(const std::vector<std::string>& inputs,
                              const std::vector<NamedOutput>& outputs) {
  namespace fs = std::filesystem;
  // Two names are one file when both exist with the same device and inode (stat follows
  // symlinks, and hard links share the inode), or when they are the same path spelled
  // differently ("a.stl", "./a.stl") before the file exists.
  const auto same_file = [](const std::string& a, const std::string& b) {
    const std::optional<FileId> ia = file_id(a), ib = file_id(b);
    if (ia && ib) return *ia == *ib;
    std::error_code ec1, ec2;
    const fs::path ca = fs::weakly_canonical(a, ec1), cb = fs::weakly_canonical(b, ec2);
    return !ec1 && !ec2 && ca == cb;
  };
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const NamedOutput& o = outputs[i];
    for (const std::string& in : inputs) {
      if (same_file(o.path, in)) {
        return usage_error(o.option + " " + o.path + ": is the input " + in +
                           " (the same file, a hard link or a symlink to it): an output "
                           "must not overwrite what is read");
      }
    }
    for (std::size_t k = 0; k < i; ++k) {
      if (same_file(o.path, outputs[k].path)) {
        return usage_error(o.option + " " + o.path + ": is the same file as " + outputs[k].option +
                           " " + outputs[k].path + ": each output needs its own file");
      }
    }
  }
  return ok_status();
}

}  // namespace bodyskin
