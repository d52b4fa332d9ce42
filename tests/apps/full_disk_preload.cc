// A full disk for the tests, without root or a small file system: preloaded into sandbridge
// (LD_PRELOAD), this library makes the C library's write functions fail with ENOSPC, as a full
// disk does, once a budget of bytes is spent. Every writer of the run goes through them (HDF5's
// file driver, std::ofstream, the atomic files), so the run meets the full disk wherever it
// would really meet it.
//
//   SANDBRIDGE_FULL_DISK_DIR    the folder whose files are on the "disk" (others are not touched)
//   SANDBRIDGE_FULL_DISK_AFTER  bytes that still fit on it
//   SANDBRIDGE_FULL_DISK_COUNT  optional: only writes to files whose path contains this text use
//                               up the budget (e.g. "/checkpoints/"), so that the budget does not
//                               depend on how long the log grows; once it is spent, every write
//                               under the folder fails.
//
// Without SANDBRIDGE_FULL_DISK_DIR the functions only pass the call on.
#include <dlfcn.h>
#include <sys/types.h>
#include <sys/uio.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

struct Budget {
  const char* dir = std::getenv("SANDBRIDGE_FULL_DISK_DIR");
  const char* count = std::getenv("SANDBRIDGE_FULL_DISK_COUNT");
  std::atomic<long long> left{std::getenv("SANDBRIDGE_FULL_DISK_AFTER")
                                  ? std::atoll(std::getenv("SANDBRIDGE_FULL_DISK_AFTER"))
                                  : 0};
  std::atomic<bool> full{false};
};

Budget& budget() {
  static Budget b;
  return b;
}

std::string path_of(int fd) {
  char link[64], target[4096];
  std::snprintf(link, sizeof link, "/proc/self/fd/%d", fd);
  const ssize_t n = ::readlink(link, target, sizeof target - 1);
  return n > 0 ? std::string(target, static_cast<std::size_t>(n)) : std::string();
}

// How many of `size` bytes a write to fd may put on the disk; -1 (errno ENOSPC) when none.
ssize_t allowed(int fd, size_t size) {
  Budget& b = budget();
  if (b.dir == nullptr || size == 0)
    return static_cast<ssize_t>(size);
  const std::string path = path_of(fd);
  if (path.rfind(b.dir, 0) != 0)
    return static_cast<ssize_t>(size);
  const bool counted = b.count == nullptr || path.find(b.count) != std::string::npos;
  if (!b.full && !counted)
    return static_cast<ssize_t>(size);
  if (!b.full) {
    const long long left = b.left.fetch_sub(static_cast<long long>(size));
    if (left >= static_cast<long long>(size))
      return static_cast<ssize_t>(size);
    b.full = true;
    if (left > 0)
      return static_cast<ssize_t>(left);  // a short write: what still fitted
  }
  errno = ENOSPC;
  return -1;
}

template <class F>
F next(const char* name) {
  return reinterpret_cast<F>(::dlsym(RTLD_NEXT, name));
}

}  // namespace

extern "C" {

ssize_t write(int fd, const void* data, size_t size) {
  static const auto real = next<ssize_t (*)(int, const void*, size_t)>("write");
  const ssize_t n = allowed(fd, size);
  return n < 0 ? -1 : real(fd, data, static_cast<size_t>(n));
}

ssize_t pwrite(int fd, const void* data, size_t size, off_t offset) {
  static const auto real = next<ssize_t (*)(int, const void*, size_t, off_t)>("pwrite");
  const ssize_t n = allowed(fd, size);
  return n < 0 ? -1 : real(fd, data, static_cast<size_t>(n), offset);
}

ssize_t pwrite64(int fd, const void* data, size_t size, off64_t offset) {
  static const auto real = next<ssize_t (*)(int, const void*, size_t, off64_t)>("pwrite64");
  const ssize_t n = allowed(fd, size);
  return n < 0 ? -1 : real(fd, data, static_cast<size_t>(n), offset);
}

// std::ofstream writes a full buffer and a large piece at once through writev: all of it, or
// the failure (a partial writev is not simulated).
ssize_t writev(int fd, const struct iovec* parts, int n_parts) {
  static const auto real = next<ssize_t (*)(int, const struct iovec*, int)>("writev");
  size_t size = 0;
  for (int k = 0; k < n_parts; ++k)
    size += parts[k].iov_len;
  const ssize_t n = allowed(fd, size);
  if (n < 0)
    return -1;
  if (static_cast<size_t>(n) < size) {
    errno = ENOSPC;
    return -1;
  }
  return real(fd, parts, n_parts);
}

}  // extern "C"
