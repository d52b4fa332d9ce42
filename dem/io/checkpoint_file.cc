#include "dem/io/checkpoint_file.h"

#include "dem/io/hdf5_file_image.h"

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

// The checkpoint's content: its header group, then one group per section.
void fill_checkpoint(hid_t file, const std::filesystem::path& path, const CheckpointHeader& header,
                     const std::vector<const Checkpointable*>& sections) {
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
  // The 1.8 object formats: HDF5 checksums the superblock, the object headers (with the
  // datasets' shapes, types and the checksum attributes) and the link storage, and checks them
  // on every read, so that a damaged structure is an error rather than a wrong read.
  write_hdf5_file_atomically(
      path, "checkpoint", [&](hid_t file) { fill_checkpoint(file, path, header, sections); },
      Hdf5Metadata::checksummed);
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
