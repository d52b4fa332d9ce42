#include "dem/io/checkpoint_file.h"

#include <fcntl.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <system_error>

namespace sandbridge::dem {

namespace {

// The byte-wise table of the reflected polynomial: 1 KiB, computed by the compiler.
constexpr std::array<std::uint32_t, 256> make_crc32_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t n = 0; n < 256; ++n) {
    std::uint32_t c = n;
    for (int k = 0; k < 8; ++k)
      c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    table[n] = c;
  }
  return table;
}
constexpr std::array<std::uint32_t, 256> crc32_table = make_crc32_table();

// Name of the attribute that holds a dataset's checksum.
const char* const checksum_attribute = "crc32";

// Owns an HDF5 handle and closes it with the matching function.
class Handle {
 public:
  Handle(hid_t id, herr_t (*closer)(hid_t)) : id_(id), close_(closer) {}
  ~Handle() {
    if (id_ >= 0)
      close_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  bool valid() const { return id_ >= 0; }
  operator hid_t() const { return id_; }
  /// Closes now and returns whether that worked.
  bool close() {
    const herr_t status = close_(id_);
    id_ = -1;
    return status >= 0;
  }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

// HDF5 prints its error stack on every failed call; the errors here become exceptions with a
// sentence instead, so the printing is off while a checkpoint is read or written.
class QuietHdf5Errors {
 public:
  QuietHdf5Errors() {
    H5Eget_auto2(H5E_DEFAULT, &function_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietHdf5Errors() { H5Eset_auto2(H5E_DEFAULT, function_, data_); }
  QuietHdf5Errors(const QuietHdf5Errors&) = delete;
  QuietHdf5Errors& operator=(const QuietHdf5Errors&) = delete;

 private:
  H5E_auto2_t function_ = nullptr;
  void* data_ = nullptr;
};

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

std::string hex(std::uint32_t value) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%08x", value);
  return text;
}

template <class T>
void write_array(hid_t group, const std::string& where, const std::string& name, hid_t type,
                 const std::vector<T>& values) {
  const auto fail = [&](const char* what) {
    throw std::runtime_error("cannot write checkpoint " + where + "/" + name + " (" + what +
                             "): " + hdf5_failure_reason());
  };
  const hsize_t dims[1] = {static_cast<hsize_t>(values.size())};
  const Handle space(H5Screate_simple(1, dims, nullptr), H5Sclose);
  if (!space.valid())
    fail("dataspace");
  const Handle set(
      H5Dcreate2(group, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
      H5Dclose);
  if (!set.valid())
    fail("dataset");
  if (!values.empty() && H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
    fail("values");
  // The checksum of the values as they are in memory, which is what a read gives back on a
  // machine of the same byte order (the only kind that resumes a run: the program version must
  // match).
  const std::uint32_t checksum = crc32(values.data(), values.size() * sizeof(T));
  const Handle scalar(H5Screate(H5S_SCALAR), H5Sclose);
  const Handle attribute(scalar.valid() ? H5Acreate2(set, checksum_attribute, H5T_NATIVE_UINT32,
                                                     scalar, H5P_DEFAULT, H5P_DEFAULT)
                                        : -1,
                         H5Aclose);
  if (!attribute.valid() || H5Awrite(attribute, H5T_NATIVE_UINT32, &checksum) < 0)
    fail("checksum");
}

// Whether `name` exists in `group`; an error (rather than "no") is damage.
bool link_exists(hid_t group, const std::string& where, const std::string& name) {
  const htri_t exists = H5Lexists(group, name.c_str(), H5P_DEFAULT);
  if (exists < 0)
    throw CheckpointDamaged("cannot read " + where + " (looking for '" + name +
                            "'): " + hdf5_failure_reason() + "; the file is damaged");
  return exists > 0;
}

// Reads the stored checksum of a dataset; `present` false when there is none.
std::uint32_t stored_checksum(hid_t set, const std::string& what, bool& present) {
  const htri_t exists = H5Aexists(set, checksum_attribute);
  if (exists < 0)
    throw CheckpointDamaged("cannot read the checksum of " + what + ": " + hdf5_failure_reason() +
                            "; the file is damaged");
  present = exists > 0;
  if (!present)
    return 0;
  std::uint32_t value = 0;
  const Handle attribute(H5Aopen(set, checksum_attribute, H5P_DEFAULT), H5Aclose);
  if (!attribute.valid() || H5Aread(attribute, H5T_NATIVE_UINT32, &value) < 0)
    throw CheckpointDamaged("cannot read the checksum of " + what + ": " + hdf5_failure_reason() +
                            "; the file is damaged");
  return value;
}

void check_checksum(hid_t set, const std::string& what, const void* data, std::size_t size) {
  bool present = false;
  const std::uint32_t stored = stored_checksum(set, what, present);
  if (!present)
    throw CheckpointDamaged(what + " has no checksum (attribute '" + checksum_attribute +
                            "'); the file is damaged");
  const std::uint32_t computed = crc32(data, size);
  if (computed != stored)
    throw CheckpointDamaged(what + " does not match its checksum (CRC-32 " + hex(stored) +
                            " written, " + hex(computed) +
                            " of the values read); the file is damaged");
}

// A dataset cannot hold more bytes than its file: a larger size read from the file is damage,
// refused before it is allocated (rather than a std::bad_alloc out of a resume).
void check_fits(hid_t object, const std::string& what, hssize_t n, std::size_t value_size) {
  const Handle file(H5Iget_file_id(object), H5Fclose);
  hsize_t file_size = 0;
  if (!file.valid() || H5Fget_filesize(file, &file_size) < 0 ||
      static_cast<hsize_t>(n) > file_size / std::max<std::size_t>(value_size, 1))
    throw CheckpointDamaged(what + " claims " + std::to_string(n) + " values of " +
                            std::to_string(value_size) + " bytes in a file of " +
                            std::to_string(file_size) + " bytes; the file is damaged");
}

enum class Checksum { required, if_present };

template <class T>
std::vector<T> read_array(hid_t group, const std::string& where, const std::string& name,
                          hid_t type, Checksum checksum = Checksum::required) {
  const std::string what = where + "/" + name;
  if (!link_exists(group, where, name))
    throw CheckpointError(what + " is missing");
  const Handle set(H5Dopen2(group, name.c_str(), H5P_DEFAULT), H5Dclose);
  const Handle space(set.valid() ? H5Dget_space(set) : -1, H5Sclose);
  const hssize_t n = space.valid() ? H5Sget_simple_extent_npoints(space) : -1;
  if (n < 0)
    throw CheckpointDamaged("cannot read " + what + ": " + hdf5_failure_reason() +
                            "; the file is damaged");
  check_fits(set, what, n, sizeof(T));
  std::vector<T> values(static_cast<std::size_t>(n));
  if (n > 0 && H5Dread(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
    throw CheckpointDamaged("cannot read " + what +
                            " as the expected type: " + hdf5_failure_reason());
  if (checksum == Checksum::required) {
    check_checksum(set, what, values.data(), values.size() * sizeof(T));
  } else {
    bool present = false;
    const std::uint32_t stored = stored_checksum(set, what, present);
    if (present && crc32(values.data(), values.size() * sizeof(T)) != stored)
      throw CheckpointDamaged(what + " does not match its checksum; the file is damaged");
  }
  return values;
}

class Hdf5SectionWriter : public SectionWriter {
 public:
  Hdf5SectionWriter(hid_t parent, const std::string& name, std::string where)
      : group_(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose),
        where_(std::move(where)) {
    if (!group_.valid())
      throw std::runtime_error("cannot write checkpoint section " + where_ + ": " +
                               hdf5_failure_reason());
  }
  void write_reals(const std::string& name, const std::vector<double>& values) override {
    write_array(group_, where_, name, H5T_NATIVE_DOUBLE, values);
  }
  void write_integers(const std::string& name, const std::vector<std::int64_t>& values) override {
    write_array(group_, where_, name, H5T_NATIVE_INT64, values);
  }
  void write_text(const std::string& name, const std::string& text) override {
    write_array(group_, where_, name, H5T_NATIVE_UCHAR,
                std::vector<unsigned char>(text.begin(), text.end()));
  }
  std::unique_ptr<SectionWriter> subsection(const std::string& name) override {
    return std::make_unique<Hdf5SectionWriter>(group_, name, where_ + "/" + name);
  }

 private:
  Handle group_;
  std::string where_;
};

class Hdf5SectionReader : public SectionReader {
 public:
  Hdf5SectionReader(hid_t parent, const std::string& name, std::string where)
      : where_(std::move(where)) {
    if (!link_exists(parent, where_, name))
      throw CheckpointError(where_ + " is missing");
    group_ = H5Gopen2(parent, name.c_str(), H5P_DEFAULT);
    if (group_ < 0)
      throw CheckpointDamaged("cannot open " + where_ + ": " + hdf5_failure_reason() +
                              "; the file is damaged");
  }
  ~Hdf5SectionReader() override { H5Gclose(group_); }
  Hdf5SectionReader(const Hdf5SectionReader&) = delete;
  Hdf5SectionReader& operator=(const Hdf5SectionReader&) = delete;

  std::vector<double> read_reals(const std::string& name) const override {
    return read_array<double>(group_, where_, name, H5T_NATIVE_DOUBLE);
  }
  std::vector<std::int64_t> read_integers(const std::string& name) const override {
    return read_array<std::int64_t>(group_, where_, name, H5T_NATIVE_INT64);
  }
  std::string read_text(const std::string& name) const override {
    const auto bytes = read_array<unsigned char>(group_, where_, name, H5T_NATIVE_UCHAR);
    return std::string(bytes.begin(), bytes.end());
  }
  std::unique_ptr<SectionReader> subsection(const std::string& name) const override {
    return std::make_unique<Hdf5SectionReader>(group_, name, where_ + "/" + name);
  }
  bool has(const std::string& name) const override { return link_exists(group_, where_, name); }
  std::string where() const override { return where_; }
  hid_t group() const { return group_; }

 private:
  hid_t group_ = -1;
  std::string where_;
};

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

hid_t open_for_reading(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path))
    throw CheckpointError("checkpoint '" + path.string() + "' does not exist");
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0)
    throw CheckpointDamaged("checkpoint '" + path.string() + "' is not a readable HDF5 file: " +
                            hdf5_failure_reason() + "; it is damaged, or not a checkpoint");
  return file;
}

CheckpointHeader read_header(hid_t file, const std::filesystem::path& path) {
  const Hdf5SectionReader in(file, "checkpoint", path.string() + ":/checkpoint");
  CheckpointHeader h;
  // The version first and with its checksum only if it has one: the files of version 1 have
  // none, and are refused for their version, not as damaged.
  const auto version = read_array<std::int64_t>(in.group(), in.where(), "format version",
                                                H5T_NATIVE_INT64, Checksum::if_present);
  if (version.size() != 1)
    throw CheckpointDamaged(in.where() + "/format version holds " + std::to_string(version.size()) +
                            " values where 1 was expected; the file is damaged");
  h.format_version = version[0];
  if (h.format_version != checkpoint_format_version)
    throw CheckpointError("checkpoint '" + path.string() + "' has format version " +
                          std::to_string(h.format_version) + "; this program reads version " +
                          std::to_string(checkpoint_format_version) +
                          " (resume it with the program that wrote it)");
  in.read_integer("format version");  // now with its checksum required
  h.program_version = in.read_text("program version");
  h.git_revision = in.read_text("git revision");
  h.step = in.read_integer("step");
  h.time = in.read_real("time");
  h.parameters = in.read_text("parameters");
  return h;
}

// Reads every dataset under `group` (`where` names it), in subgroups too, and checks each against
// its checksum. Returns the number of datasets checked.
std::size_t verify_group(hid_t group, const std::string& where, int depth) {
  // The writer nests sections a few levels deep; a deeper tree is a damaged link table.
  if (depth > 32)
    throw CheckpointDamaged(where + " is nested more than 32 levels deep; the file is damaged");
  H5G_info_t info;
  if (H5Gget_info(group, &info) < 0)
    throw CheckpointDamaged("cannot list " + where + ": " + hdf5_failure_reason() +
                            "; the file is damaged");
  std::size_t checked = 0;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t length =
        H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    std::string name(length > 0 ? static_cast<std::size_t>(length) : 0, '\0');
    if (length <= 0 || H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(),
                                          name.size() + 1, H5P_DEFAULT) < 0)
      throw CheckpointDamaged("cannot list " + where + ": " + hdf5_failure_reason() +
                              "; the file is damaged");
    const std::string what = where + "/" + name;
    const Handle object(H5Oopen(group, name.c_str(), H5P_DEFAULT), H5Oclose);
    if (!object.valid())
      throw CheckpointDamaged("cannot open " + what + ": " + hdf5_failure_reason() +
                              "; the file is damaged");
    const H5I_type_t type = H5Iget_type(object);
    if (type == H5I_GROUP) {
      checked += verify_group(object, what, depth + 1);
      continue;
    }
    if (type != H5I_DATASET)
      throw CheckpointDamaged(what + " is neither a section nor a dataset; the file is damaged");
    // The bytes as the writer had them: the stored type converted to this machine's, which is
    // the type it was written from.
    const Handle stored_type(H5Dget_type(object), H5Tclose);
    const Handle native(stored_type.valid() ? H5Tget_native_type(stored_type, H5T_DIR_ASCEND) : -1,
                        H5Tclose);
    const Handle space(H5Dget_space(object), H5Sclose);
    const hssize_t n = space.valid() ? H5Sget_simple_extent_npoints(space) : -1;
    const std::size_t size = native.valid() ? H5Tget_size(native) : 0;
    if (n < 0 || size == 0)
      throw CheckpointDamaged("cannot read " + what + ": " + hdf5_failure_reason() +
                              "; the file is damaged");
    check_fits(object, what, n, size);
    std::vector<unsigned char> bytes(static_cast<std::size_t>(n) * size);
    if (n > 0 && H5Dread(object, native, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data()) < 0)
      throw CheckpointDamaged("cannot read " + what + ": " + hdf5_failure_reason() +
                              "; the file is damaged");
    check_checksum(object, what, bytes.data(), bytes.size());
    ++checked;
  }
  return checked;
}

// A checkpoint file built in memory: the core driver's buffer, handed over when HDF5 closes it.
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

MemoryImage assemble_in_memory(const std::filesystem::path& path, const std::filesystem::path& name,
                               const CheckpointHeader& header,
                               const std::vector<const Checkpointable*>& sections) {
  KeptBuffer kept;
  MemoryImage image;
  {
    // The 1.8 object formats: HDF5 checksums the superblock, the object headers (with the
    // datasets' shapes, types and the checksum attributes) and the link storage, and checks them
    // on every read, so that a damaged structure is an error rather than a wrong read.
    const Handle access(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    H5FD_file_image_callbacks_t callbacks = keeping_callbacks(kept);
    if (!access.valid() || H5Pset_libver_bounds(access, H5F_LIBVER_V18, H5F_LIBVER_V18) < 0 ||
        H5Pset_fapl_core(access, 1 << 20, false) < 0 ||
        H5Pset_file_image_callbacks(access, &callbacks) < 0)
      throw std::runtime_error("HDF5: cannot set up the checkpoint file '" + path.string() +
                               "': " + hdf5_failure_reason());
    Handle file(H5Fcreate(name.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, access), H5Fclose);
    if (!file.valid())
      throw std::runtime_error("cannot create checkpoint '" + path.string() +
                               "': " + hdf5_failure_reason());
    {
      Hdf5SectionWriter h(file, "checkpoint", path.string() + ":/checkpoint");
      h.write_integer("format version", header.format_version);
      h.write_text("program version", header.program_version);
      h.write_text("git revision", header.git_revision);
      h.write_integer("step", header.step);
      h.write_real("time", header.time);
      h.write_text("parameters", header.parameters);
    }
    for (const Checkpointable* s : sections) {
      Hdf5SectionWriter out(file, s->checkpoint_section(),
                            path.string() + ":/" + s->checkpoint_section());
      s->save_checkpoint(out);
    }
    // Everything allocated in the file after the flush; the close then only rewrites the
    // superblock in place.
    const ssize_t size =
        H5Fflush(file, H5F_SCOPE_GLOBAL) < 0 ? -1 : H5Fget_file_image(file, nullptr, 0);
    const bool closed = file.close();
    image.data.reset(static_cast<unsigned char*>(kept.buffer));
    kept.buffer = nullptr;
    if (size <= 0 || !closed || !image.data || kept.capacity < static_cast<std::size_t>(size))
      throw std::runtime_error("cannot assemble checkpoint '" + path.string() +
                               "' in memory: " + hdf5_failure_reason());
    image.size = static_cast<std::size_t>(size);
  }
  return image;
}

}  // namespace

std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t crc) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  std::uint32_t c = crc ^ 0xFFFFFFFFu;
  for (std::size_t k = 0; k < size; ++k)
    c = crc32_table[(c ^ bytes[k]) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

void write_checkpoint(const std::filesystem::path& path, const CheckpointHeader& header,
                      const std::vector<const Checkpointable*>& sections) {
  const QuietHdf5Errors quiet;
  const std::filesystem::path temporary = path.string() + ".partial";
  // HDF5 builds the file in memory (the core driver, no backing store) and this function writes
  // its image: HDF5 1.10 keeps a file whose flush failed on a full disk open, and crashes on it
  // when the program exits; in memory nothing fails, and the disk errors come from write(2) here,
  // with their errno. The image is the driver's buffer, kept when the file is closed (the image
  // H5Fget_file_image gives of an open file has a superblock whose checksum does not match).
  const MemoryImage image = assemble_in_memory(path, temporary, header, sections);
  // Under a temporary name, on disk, then renamed: a checkpoint file is complete or absent.
  const auto fail = [&](const std::string& what, int error) {
    // The partial file goes (it holds the space a full disk needs back).
    ::unlink(temporary.c_str());
    throw std::runtime_error("cannot write checkpoint '" + path.string() + "' (" + what +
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

CheckpointHeader read_checkpoint_header(const std::filesystem::path& path) {
  const QuietHdf5Errors quiet;
  const Handle file(open_for_reading(path), H5Fclose);
  return read_header(file, path);
}

CheckpointHeader verify_checkpoint(const std::filesystem::path& path) {
  const QuietHdf5Errors quiet;
  const Handle file(open_for_reading(path), H5Fclose);
  const CheckpointHeader header = read_header(file, path);
  verify_group(file, path.string() + ":", 0);
  return header;
}

void read_checkpoint(const std::filesystem::path& path,
                     const std::vector<Checkpointable*>& sections) {
  const QuietHdf5Errors quiet;
  const Handle file(open_for_reading(path), H5Fclose);
  read_header(file, path);
  for (Checkpointable* s : sections) {
    const Hdf5SectionReader in(file, s->checkpoint_section(),
                               path.string() + ":/" + s->checkpoint_section());
    s->load_checkpoint(in);
  }
}

}  // namespace sandbridge::dem
