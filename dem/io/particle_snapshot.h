#pragma once
// Particle snapshots for ParaView: one HDF5 file per snapshot (positions, radii, velocities,
// ids and any per-particle fields a scene adds, see io/particle_fields.h) and one XDMF file that
// lists them as a time series, so that ParaView opens the whole history (File > Open >
// particles.xdmf, then the "Point Gaussian" representation scaled by radius). The same writer
// stores point sets such as broken bonds. Every file is written under a temporary name and renamed
// when complete.

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "dem/core/checkpointable.h"
#include "dem/core/particles.h"

namespace sandbridge::dem {

/// Per-point data beside the positions: scalars (one value a point), vectors (three) or tensors
/// (nine, row-major xx xy xz yx ...).
struct PointFields {
  std::map<std::string, std::vector<double>> scalars;
  std::map<std::string, std::vector<double>> vectors;  ///< x0 y0 z0 x1 y1 z1 ...
  std::map<std::string, std::vector<double>> tensors;
};

class SnapshotSeries : public Checkpointable {
 public:
  /// Snapshots go to directory/<name>_NNNNNN.h5 and directory/<name>.xdmf.
  SnapshotSeries(std::filesystem::path directory, std::string name);

  /// Writes the particles that are not removed, with position, radius, velocity, spin, id and
  /// flags, plus extra fields given per particle index (the writer drops removed ones).
  void write_particles(const ParticleSystem& particles, double time, const PointFields& extra = {});
  /// Writes an arbitrary point set (e.g. broken bonds with time and mode).
  void write_points(const std::vector<double>& xyz, double time, const PointFields& fields);

  std::size_t n_snapshots() const { return snapshots_.size(); }
  std::filesystem::path xdmf_path() const { return directory_ / (name_ + ".xdmf"); }

  /// The list of snapshots written so far, so that a resumed run continues the series (files
  /// written after the checkpoint by the interrupted run are written again, the same).
  std::string checkpoint_section() const override { return "snapshots " + name_; }
  void save_checkpoint(SectionWriter& out) const override;
  void load_checkpoint(const SectionReader& in) override;

 private:
  struct Snapshot {
    std::string file;  ///< relative to directory_
    double time = 0.0;
    std::size_t n_points = 0;
    std::vector<std::string> scalars;
    std::vector<std::string> vectors;
    std::vector<std::string> tensors;
  };
  void write_snapshot(const std::vector<double>& xyz, double time, const PointFields& fields);
  void write_xdmf() const;

  std::filesystem::path directory_;
  std::string name_;
  std::vector<Snapshot> snapshots_;
};

/// Reads one dataset of a snapshot file back (for tests and post-processing).
std::vector<double> read_snapshot_dataset(const std::filesystem::path& file,
                                          const std::string& dataset);

}  // namespace sandbridge::dem
