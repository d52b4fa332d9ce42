#include "dem/io/hdf5_file_image.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <stdexcept>

namespace sandbridge::dem {

QuietHdf5Errors::QuietHdf5Errors() {
  H5Eget_auto2(H5E_DEFAULT, &function_, &data_);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

QuietHdf5Errors::~QuietHdf5Errors() {
  H5Eset_auto2(H5E_DEFAULT, function_, data_);
}

// A system error as the sentence of a message; a full disk says so in the words people search
// for.
std::string describe_system_error(int error) {
  if (error == ENOSPC)
    return "no space left on device (the disk is full)";
  if (error == EDQUOT)
    return "disk quota exceeded (no space left for this user)";
  return std::strerror(error);
}

// Why the last HDF5 call failed, from the error stack it left (each HDF5 call clears it, so
// call this right after the failure): the system error the file driver recorded ("errno = 28"
// in its description), else the most specific description HDF5 gives.
std::string hdf5_failure_reason() {
  struct Found {
    int error = 0;
    std::string innermost;
  } found;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_UPWARD,
      [](unsigned n, const H5E_error2_t* e, void* data) -> herr_t {
        auto& f = *static_cast<Found*>(data);
        if (e->desc == nullptr)
          return 0;
        if (n == 0)
          f.innermost = e->desc;
        if (const char* p = std::strstr(e->desc, "errno = "); p != nullptr && f.error == 0)
          f.error = std::atoi(p + std::strlen("errno = "));
        return 0;
      },
      &found);
  if (found.error != 0)
    return describe_system_error(found.error);
  return found.innermost.empty() ? std::string("HDF5 gives no reason") : found.innermost;
}

void sync_to_disk(const std::filesystem::path& path, int flags) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0 || ::fsync(fd) != 0) {
    const std::string reason = describe_system_error(errno);
    if (fd >= 0)
      ::close(fd);
    throw std::runtime_error("cannot flush '" + path.string() + "' to disk: " + reason);
  }
  ::close(fd);
}

namespace {

// A file built in memory: the core driver's buffer, handed over when HDF5 closes it.
struct MemoryImage {
  std::unique_ptr<unsigned char, void (*)(void*)> data{nullptr, std::free};
  std::size_t size = 0;  ///< bytes of the file (the buffer may be larger)
};

// The file image callbacks of the core driver: plain malloc/realloc/free, except that the buffer
// is kept instead of freed when the file closes.
struct KeptBuffer {
  KeptBuffer() = default;
  KeptBuffer(const KeptBuffer&) = delete;
  KeptBuffer& operator=(const KeptBuffer&) = delete;
  ~KeptBuffer() { std::free(buffer); }  // unless handed on: a write that failed half way
  void* buffer = nullptr;
  std::size_t capacity = 0;
};

H5FD_file_image_callbacks_t keeping_callbacks(KeptBuffer& kept) {
  H5FD_file_image_callbacks_t c;
  c.image_malloc = [](std::size_t size, H5FD_file_image_op_t, void* u) -> void* {
    static_cast<KeptBuffer*>(u)->capacity = size;
    return std::malloc(size);
  };
  c.image_memcpy = [](void* to, const void* from, std::size_t size, H5FD_file_image_op_t,
                      void*) -> void* { return std::memcpy(to, from, size); };
  c.image_realloc = [](void* p, std::size_t size, H5FD_file_image_op_t, void* u) -> void* {
    static_cast<KeptBuffer*>(u)->capacity = size;
    return std::realloc(p, size);
  };
  c.image_free = [](void* p, H5FD_file_image_op_t op, void* u) -> herr_t {
    if (op == H5FD_FILE_IMAGE_OP_FILE_CLOSE)
      static_cast<KeptBuffer*>(u)->buffer = p;
    else
      std::free(p);
    return 0;
  };
  c.udata_copy = [](void* u) -> void* { return u; };  // one KeptBuffer, owned by the caller
  c.udata_free = [](void*) -> herr_t { return 0; };
  c.udata = &kept;
  return c;
}

// Closes an HDF5 identifier when it goes out of scope, unless closed before.
struct ScopedId {
  hid_t id;
  herr_t (*close)(hid_t);
  ~ScopedId() {
    if (id >= 0)
      close(id);
  }
  bool close_now() {
    const herr_t status = close(id);
    id = -1;
    return status >= 0;
  }
};

// The file's image after `fill`: the driver's buffer, kept when the file is closed (the image
// H5Fget_file_image gives of an open file has a superblock whose checksum does not match).
MemoryImage assemble_in_memory(const std::filesystem::path& path, const std::string& what,
                               const std::function<void(hid_t)>& fill, Hdf5Metadata metadata) {
  const std::filesystem::path name = path.string() + ".partial";
  KeptBuffer kept;
  MemoryImage image;
  ScopedId access{H5Pcreate(H5P_FILE_ACCESS), H5Pclose};
  H5FD_file_image_callbacks_t callbacks = keeping_callbacks(kept);
  if (access.id < 0 ||
      (metadata == Hdf5Metadata::checksummed &&
       H5Pset_libver_bounds(access.id, H5F_LIBVER_V18, H5F_LIBVER_V18) < 0) ||
      H5Pset_fapl_core(access.id, 1 << 20, false) < 0 ||
      H5Pset_file_image_callbacks(access.id, &callbacks) < 0)
    throw std::runtime_error("HDF5: cannot set up the " + what + " file '" + path.string() +
                             "': " + hdf5_failure_reason());
  ScopedId file{H5Fcreate(name.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, access.id), H5Fclose};
  if (file.id < 0)
    throw std::runtime_error("cannot create " + what + " '" + path.string() +
                             "': " + hdf5_failure_reason());
  fill(file.id);
  // Everything allocated in the file after the flush; the close then only rewrites the
  // superblock in place.
  const ssize_t size =
      H5Fflush(file.id, H5F_SCOPE_GLOBAL) < 0 ? -1 : H5Fget_file_image(file.id, nullptr, 0);
  const bool closed = file.close_now();
  image.data.reset(static_cast<unsigned char*>(kept.buffer));
  kept.buffer = nullptr;
  if (size <= 0 || !closed || !image.data || kept.capacity < static_cast<std::size_t>(size))
    throw std::runtime_error("cannot assemble " + what + " '" + path.string() +
                             "' in memory: " + hdf5_failure_reason());
  image.size = static_cast<std::size_t>(size);
  return image;
}

}  // namespace

void write_hdf5_file_atomically(const std::filesystem::path& path, const std::string& what,
                                const std::function<void(hid_t file)>& fill,
                                Hdf5Metadata metadata) {
  const QuietHdf5Errors quiet;
  const std::filesystem::path temporary = path.string() + ".partial";
  const MemoryImage image = assemble_in_memory(path, what, fill, metadata);
  // Under a temporary name, on disk, then renamed: the file is complete or absent.
  const auto fail = [&](const std::string& step, int error) {
    // The partial file goes (it holds the space a full disk needs back).
    ::unlink(temporary.c_str());
    throw std::runtime_error("cannot write " + what + " '" + path.string() + "' (" + step +
                             "): " + describe_system_error(error));
  };
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    const int error = errno;
    fail("creating " + temporary.filename().string(), error);
  }
  std::size_t written = 0;
  while (written < image.size) {
    const ssize_t n = ::write(fd, image.data.get() + written, image.size - written);
    if (n < 0 && errno == EINTR)
      continue;
    if (n <= 0) {
      const int error = n < 0 ? errno : ENOSPC;  // a write that takes nothing: the disk is full
      ::close(fd);
      fail(std::to_string(written) + " of " + std::to_string(image.size) + " bytes written", error);
    }
    written += static_cast<std::size_t>(n);
  }
  // On disk before the rename, and the rename on disk before the caller removes older files.
  if (::fsync(fd) != 0) {
    const int error = errno;
    ::close(fd);
    fail("flushing it to disk", error);
  }
  if (::close(fd) != 0) {
    const int error = errno;
    fail("closing it", error);
  }
  if (::rename(temporary.c_str(), path.c_str()) != 0) {
    const int error = errno;
    fail("renaming " + temporary.filename().string(), error);
  }
  sync_to_disk(path.parent_path().empty() ? "." : path.parent_path(), O_RDONLY | O_DIRECTORY);
}

}  // namespace sandbridge::dem
