#include "dem/io/checkpoint_file.h"

#include <fcntl.h>
#include <hdf5.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace sandbridge::dem {

namespace {

// Owns an HDF5 handle and closes it with the matching function.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() {
    if (id_ >= 0)
      close_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  bool valid() const { return id_ >= 0; }
  operator hid_t() const { return id_; }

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

 private:
  H5E_auto2_t function_ = nullptr;
  void* data_ = nullptr;
};

template <class T>
void write_array(hid_t group, const std::string& where, const std::string& name, hid_t type,
                 const std::vector<T>& values) {
  const hsize_t dims[1] = {static_cast<hsize_t>(values.size())};
  Handle space(H5Screate_simple(1, dims, nullptr), H5Sclose);
  Handle set(space.valid() ? H5Dcreate2(group, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT,
                                        H5P_DEFAULT)
                           : -1,
             H5Dclose);
  if (!set.valid() ||
      (!values.empty() && H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0))
    throw std::runtime_error("HDF5: cannot write " + where + "/" + name);
}

template <class T>
std::vector<T> read_array(hid_t group, const std::string& where, const std::string& name,
                          hid_t type) {
  if (H5Lexists(group, name.c_str(), H5P_DEFAULT) <= 0)
    throw CheckpointError(where + "/" + name + " is missing");
  Handle set(H5Dopen2(group, name.c_str(), H5P_DEFAULT), H5Dclose);
  Handle space(set.valid() ? H5Dget_space(set) : -1, H5Sclose);
  const hssize_t n = space.valid() ? H5Sget_simple_extent_npoints(space) : -1;
  if (n < 0)
    throw CheckpointError("cannot read " + where + "/" + name);
  std::vector<T> values(static_cast<std::size_t>(n));
  if (n > 0 && H5Dread(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
    throw CheckpointError("cannot read " + where + "/" + name + " as the expected type");
  return values;
}

class Hdf5SectionWriter : public SectionWriter {
 public:
  Hdf5SectionWriter(hid_t parent, const std::string& name, std::string where)
      : group_(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose),
        where_(std::move(where)) {
    if (!group_.valid())
      throw std::runtime_error("HDF5: cannot create section " + where_);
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
    if (H5Lexists(parent, name.c_str(), H5P_DEFAULT) <= 0)
      throw CheckpointError(where_ + " is missing");
    group_ = H5Gopen2(parent, name.c_str(), H5P_DEFAULT);
    if (group_ < 0)
      throw CheckpointError("cannot open " + where_);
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
  bool has(const std::string& name) const override {
    return H5Lexists(group_, name.c_str(), H5P_DEFAULT) > 0;
  }
  std::string where() const override { return where_; }

 private:
  hid_t group_ = -1;
  std::string where_;
};

void sync_to_disk(const std::filesystem::path& path, int flags) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0 || ::fsync(fd) != 0) {
    const std::string reason = std::strerror(errno);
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
    throw CheckpointError("'" + path.string() + "' is not a readable HDF5 checkpoint");
  return file;
}

CheckpointHeader read_header(hid_t file, const std::filesystem::path& path) {
  const Hdf5SectionReader in(file, "checkpoint", path.string() + ":/checkpoint");
  CheckpointHeader h;
  h.format_version = in.read_integer("format version");
  if (h.format_version != checkpoint_format_version)
    throw CheckpointError("checkpoint '" + path.string() + "' has format version " +
                          std::to_string(h.format_version) + "; this program reads version " +
                          std::to_string(checkpoint_format_version) +
                          " (resume it with the program that wrote it)");
  h.program_version = in.read_text("program version");
  h.git_revision = in.read_text("git revision");
  h.step = in.read_integer("step");
  h.time = in.read_real("time");
  h.parameters = in.read_text("parameters");
  return h;
}

}  // namespace

void write_checkpoint(const std::filesystem::path& path, const CheckpointHeader& header,
                      const std::vector<const Checkpointable*>& sections) {
  const QuietHdf5Errors quiet;
  const std::filesystem::path temporary = path.string() + ".partial";
  try {
    Handle file(H5Fcreate(temporary.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
    if (!file.valid())
      throw std::runtime_error("HDF5: cannot create '" + temporary.string() + "'");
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
    if (H5Fflush(file, H5F_SCOPE_GLOBAL) < 0)
      throw std::runtime_error("HDF5: cannot flush '" + temporary.string() + "'");
  } catch (...) {
    std::filesystem::remove(temporary);
    throw;
  }
  // On disk before the rename, and the rename on disk before the caller removes older files.
  sync_to_disk(temporary, O_RDONLY);
  std::filesystem::rename(temporary, path);
  sync_to_disk(path.parent_path().empty() ? "." : path.parent_path(), O_RDONLY | O_DIRECTORY);
}

CheckpointHeader read_checkpoint_header(const std::filesystem::path& path) {
  const QuietHdf5Errors quiet;
  const Handle file(open_for_reading(path), H5Fclose);
  return read_header(file, path);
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
