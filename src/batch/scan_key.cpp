#include "batch/scan_key.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <xxhash.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <memory>
#include <vector>

namespace bodyskin::batch {

namespace {

// Read size: large enough that the hash runs at the disk's speed (XXH3 does >10 GB/s).
constexpr std::size_t kChunkBytes = 1 << 20;

std::string file_type(mode_t mode) {
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISDIR(mode)) return "a folder";
  return "not a regular file";
}

struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

Result<ScanKey> scan_key(const std::string& scan) {
  Fd f{::open(scan.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC)};
  if (f.fd < 0) return input_error(scan + ": cannot open: " + std::strerror(errno));
  struct stat st {};
  if (::fstat(f.fd, &st) != 0) return input_error(scan + ": cannot stat: " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) {
    return input_error(scan + ": " + file_type(st.st_mode) + ", not a regular file: a scan " +
                       "must be a file");
  }
  const std::unique_ptr<XXH3_state_t, decltype(&XXH3_freeState)> state(XXH3_createState(),
                                                                       &XXH3_freeState);
  if (!state || XXH3_64bits_reset(state.get()) != XXH_OK) {
    return Error{ExitCode::kInternal, "cannot set up the scan hash"};
  }
  std::vector<char> buf(kChunkBytes);
  ScanKey key;
  for (;;) {
    const ssize_t n = ::read(f.fd, buf.data(), buf.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return input_error(scan + ": cannot read: " + std::strerror(errno));
    if (n == 0) break;
    XXH3_64bits_update(state.get(), buf.data(), static_cast<std::size_t>(n));
    key.size += static_cast<std::uintmax_t>(n);
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx",
                static_cast<unsigned long long>(XXH3_64bits_digest(state.get())));
  key.hash = hex;
  key.path = std::filesystem::absolute(scan).lexically_normal().string();
  return key;
}

}  // namespace bodyskin::batch
