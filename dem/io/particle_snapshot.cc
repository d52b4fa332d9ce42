#include "dem/io/particle_snapshot.h"

#include "dem/io/hdf5_file_image.h"

#include <hdf5.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace sandbridge::dem {

namespace {

// Owns an HDF5 handle and closes it with the matching function.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t), const std::string& what) : id_(id), close_(close) {
    if (id_ < 0)
      throw std::runtime_error("HDF5: cannot " + what);
  }
  ~Handle() { close_(id_); }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  operator hid_t() const { return id_; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

void write_dataset(hid_t file, const std::string& name, const std::vector<double>& data,
                   std::size_t n_points, std::size_t width) {
  if (data.size() != n_points * width)
    throw std::invalid_argument("snapshot field '" + name + "' has " + std::to_string(data.size()) +
                                " values for " + std::to_string(n_points) + " points of width " +
                                std::to_string(width));
  const hsize_t dims[2] = {static_cast<hsize_t>(n_points), static_cast<hsize_t>(width)};
  Handle space(H5Screate_simple(width == 1 ? 1 : 2, dims, nullptr), H5Sclose,
               "create the dataspace of '" + name + "'");
  Handle set(H5Dcreate2(file, ("/" + name).c_str(), H5T_NATIVE_DOUBLE, space, H5P_DEFAULT,
                        H5P_DEFAULT, H5P_DEFAULT),
             H5Dclose, "create dataset '" + name + "'");
  if (n_points > 0 &&
      H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
    throw std::runtime_error("HDF5: cannot write dataset '" + name + "'");
}

void write_text_atomically(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path temporary = path.string() + ".partial";
  {
    std::ofstream out(temporary);
    out << text;
    out.flush();
    if (!out)
      throw std::runtime_error("cannot write '" + temporary.string() + "'");
  }
  std::filesystem::rename(temporary, path);
}

std::string data_item(const std::string& file, const std::string& dataset, std::size_t n,
                      std::size_t width) {
  std::ostringstream out;
  out << "<DataItem Dimensions=\"" << n << (width > 1 ? " " + std::to_string(width) : "")
      << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << file << ":/" << dataset
      << "</DataItem>";
  return out.str();
}

}  // namespace

SnapshotSeries::SnapshotSeries(std::filesystem::path directory, std::string name)
    : directory_(std::move(directory)), name_(std::move(name)) {
  std::filesystem::create_directories(directory_);
}

void SnapshotSeries::write_particles(const ParticleSystem& particles, double time,
                                     const PointFields& extra) {
  std::vector<std::size_t> kept;
  for (std::size_t i = 0; i < particles.size(); ++i)
    if (!particles.is_removed(i))
      kept.push_back(i);

  std::vector<double> xyz;
  PointFields fields;
  auto& radius = fields.scalars["radius"];
  auto& id = fields.scalars["id"];
  auto& flags = fields.scalars["flags"];
  auto& velocity = fields.vectors["velocity"];
  auto& spin = fields.vectors["spin"];
  for (std::size_t i : kept) {
    xyz.insert(xyz.end(), {particles.x[i], particles.y[i], particles.z[i]});
    radius.push_back(particles.radius[i]);
    id.push_back(particles.id[i]);
    flags.push_back(particles.flags[i]);
    velocity.insert(velocity.end(), {particles.vx[i], particles.vy[i], particles.vz[i]});
    spin.insert(spin.end(), {particles.wx[i], particles.wy[i], particles.wz[i]});
  }
  // Extra fields come per particle index; keep the rows of the particles written.
  for (const auto& [name, values] : extra.scalars) {
    if (values.size() != particles.size())
      throw std::invalid_argument("snapshot field '" + name + "' needs one value per particle");
    auto& out = fields.scalars[name];
    for (std::size_t i : kept)
      out.push_back(values[i]);
  }
  for (const auto& [name, values] : extra.vectors) {
    if (values.size() != 3 * particles.size())
      throw std::invalid_argument("snapshot field '" + name + "' needs three values per particle");
    auto& out = fields.vectors[name];
    for (std::size_t i : kept)
      out.insert(out.end(), {values[3 * i], values[3 * i + 1], values[3 * i + 2]});
  }
  for (const auto& [name, values] : extra.tensors) {
    if (values.size() != 9 * particles.size())
      throw std::invalid_argument("snapshot field '" + name + "' needs nine values per particle");
    auto& out = fields.tensors[name];
    for (std::size_t i : kept)
      out.insert(out.end(), values.begin() + static_cast<long>(9 * i),
                 values.begin() + static_cast<long>(9 * i + 9));
  }
  write_snapshot(xyz, time, fields);
}

void SnapshotSeries::write_points(const std::vector<double>& xyz, double time,
                                  const PointFields& fields) {
  write_snapshot(xyz, time, fields);
}

void SnapshotSeries::write_snapshot(const std::vector<double>& xyz, double time,
                                    const PointFields& fields) {
  if (xyz.size() % 3 != 0)
    throw std::invalid_argument("snapshot positions must come in threes");
  const std::size_t n_points = xyz.size() / 3;
  // Check every field before a file is created, so a bad call leaves nothing behind.
  for (const auto& [name, values] : fields.scalars)
    if (values.size() != n_points)
      throw std::invalid_argument("snapshot field '" + name + "' has " +
                                  std::to_string(values.size()) + " values for " +
                                  std::to_string(n_points) + " points");
  for (const auto& [name, values] : fields.vectors)
    if (values.size() != 3 * n_points)
      throw std::invalid_argument("snapshot field '" + name + "' has " +
                                  std::to_string(values.size()) + " values for " +
                                  std::to_string(n_points) + " points of three components");
  for (const auto& [name, values] : fields.tensors)
    if (values.size() != 9 * n_points)
      throw std::invalid_argument("snapshot field '" + name + "' has " +
                                  std::to_string(values.size()) + " values for " +
                                  std::to_string(n_points) + " points of nine components");
  Snapshot snapshot;
  char file[64];
  std::snprintf(file, sizeof file, "_%06zu.h5", snapshots_.size());
  snapshot.file = name_ + file;
  snapshot.time = time;
  snapshot.n_points = n_points;

  const auto path = directory_ / snapshot.file;
  // Built in memory and written whole: a full disk is an error naming the file, not a crash.
  write_hdf5_file_atomically(path, "snapshot", [&](hid_t h5) {
    write_dataset(h5, "position", xyz, snapshot.n_points, 3);
    for (const auto& [name, values] : fields.scalars) {
      write_dataset(h5, name, values, snapshot.n_points, 1);
      snapshot.scalars.push_back(name);
    }
    for (const auto& [name, values] : fields.vectors) {
      write_dataset(h5, name, values, snapshot.n_points, 3);
      snapshot.vectors.push_back(name);
    }
    for (const auto& [name, values] : fields.tensors) {
      write_dataset(h5, name, values, snapshot.n_points, 9);
      snapshot.tensors.push_back(name);
    }
  });
  snapshots_.push_back(std::move(snapshot));
  write_xdmf();
}

void SnapshotSeries::write_xdmf() const {
  std::ostringstream x;
  x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n<Domain>\n"
    << "<Grid Name=\"" << name_ << "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const auto& s : snapshots_) {
    x << "  <Grid Name=\"" << s.file << "\" GridType=\"Uniform\">\n"
      << "    <Time Value=\"" << s.time << "\"/>\n"
      << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << s.n_points
      << "\" NodesPerElement=\"1\"/>\n"
      << "    <Geometry GeometryType=\"XYZ\">" << data_item(s.file, "position", s.n_points, 3)
      << "</Geometry>\n";
    for (const auto& name : s.scalars)
      x << "    <Attribute Name=\"" << name << "\" AttributeType=\"Scalar\" Center=\"Node\">"
        << data_item(s.file, name, s.n_points, 1) << "</Attribute>\n";
    for (const auto& name : s.vectors)
      x << "    <Attribute Name=\"" << name << "\" AttributeType=\"Vector\" Center=\"Node\">"
        << data_item(s.file, name, s.n_points, 3) << "</Attribute>\n";
    for (const auto& name : s.tensors)
      x << "    <Attribute Name=\"" << name << "\" AttributeType=\"Tensor\" Center=\"Node\">"
        << data_item(s.file, name, s.n_points, 9) << "</Attribute>\n";
    x << "  </Grid>\n";
  }
  x << "</Grid>\n</Domain>\n</Xdmf>\n";
  write_text_atomically(xdmf_path(), x.str());
}

namespace {
// Field names as text: one line per snapshot, names separated by tabs.
std::string join_names(const std::vector<std::vector<std::string>>& lists) {
  std::string text;
  for (const auto& names : lists) {
    for (std::size_t k = 0; k < names.size(); ++k)
      text += (k ? "\t" : "") + names[k];
    text += "\n";
  }
  return text;
}

std::vector<std::vector<std::string>> split_names(const std::string& text) {
  std::vector<std::vector<std::string>> lists;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    std::vector<std::string> names;
    std::istringstream items(line);
    std::string name;
    while (std::getline(items, name, '\t'))
      names.push_back(name);
    lists.push_back(std::move(names));
  }
  return lists;
}
}  // namespace

void SnapshotSeries::save_checkpoint(SectionWriter& out) const {
  std::vector<std::vector<std::string>> files, scalars, vectors, tensors;
  std::vector<double> times;
  std::vector<std::int64_t> n_points;
  for (const Snapshot& s : snapshots_) {
    files.push_back({s.file});
    scalars.push_back(s.scalars);
    vectors.push_back(s.vectors);
    tensors.push_back(s.tensors);
    times.push_back(s.time);
    n_points.push_back(static_cast<std::int64_t>(s.n_points));
  }
  out.write_text("files", join_names(files));
  out.write_text("scalars", join_names(scalars));
  out.write_text("vectors", join_names(vectors));
  out.write_text("tensors", join_names(tensors));
  out.write_reals("times", times);
  out.write_integers("points", n_points);
}

void SnapshotSeries::load_checkpoint(const SectionReader& in) {
  const auto times = in.read_reals("times");
  const std::size_t n = times.size();
  const auto n_points = in.read_integers("points", n);
  const auto files = split_names(in.read_text("files"));
  const auto scalars = split_names(in.read_text("scalars"));
  const auto vectors = split_names(in.read_text("vectors"));
  const auto tensors = split_names(in.read_text("tensors"));
  if (files.size() != n || scalars.size() != n || vectors.size() != n || tensors.size() != n)
    throw CheckpointError(in.where() + ": the snapshot lists do not have " + std::to_string(n) +
                          " entries each");
  snapshots_.clear();
  for (std::size_t k = 0; k < n; ++k) {
    Snapshot s;
    s.file = files[k].empty() ? "" : files[k][0];
    s.time = times[k];
    s.n_points = static_cast<std::size_t>(n_points[k]);
    s.scalars = scalars[k];
    s.vectors = vectors[k];
    s.tensors = tensors[k];
    snapshots_.push_back(std::move(s));
  }
}

std::vector<double> read_snapshot_dataset(const std::filesystem::path& file,
                                          const std::string& dataset) {
  Handle h5(H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose,
            "open '" + file.string() + "'");
  Handle set(H5Dopen2(h5, ("/" + dataset).c_str(), H5P_DEFAULT), H5Dclose,
             "open dataset '" + dataset + "' in '" + file.string() + "'");
  Handle space(H5Dget_space(set), H5Sclose, "read the dataspace of '" + dataset + "'");
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  std::vector<double> values(static_cast<std::size_t>(n));
  if (n > 0 && H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
    throw std::runtime_error("HDF5: cannot read dataset '" + dataset + "'");
  return values;
}

}  // namespace sandbridge::dem
