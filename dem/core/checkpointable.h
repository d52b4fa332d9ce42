#pragma once
// Checkpoint sections without a file format. A checkpoint is a tree of named sections (the DEM
// engine, a scene's phase, later the SPF grid and, through the bridge, the FEM state); each
// holds named arrays of reals, integers and text. A module saves and restores its state through
// the abstract SectionWriter/SectionReader below, so that it needs no HDF5 (dem/io implements
// them as HDF5 groups and datasets).

#include <cstdint>
#include <memory>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace sandbridge::dem {

/// A checkpoint that cannot be read back: missing, of another version, or inconsistent. The
/// message names the file or the section and what was expected.
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class SectionWriter {
 public:
  virtual ~SectionWriter() = default;
  virtual void write_reals(const std::string& name, const std::vector<double>& values) = 0;
  virtual void write_integers(const std::string& name, const std::vector<std::int64_t>& values) = 0;
  virtual void write_text(const std::string& name, const std::string& text) = 0;
  /// A nested section (e.g. one per wall), created empty.
  virtual std::unique_ptr<SectionWriter> subsection(const std::string& name) = 0;

  void write_real(const std::string& name, double value) { write_reals(name, {value}); }
  void write_integer(const std::string& name, std::int64_t value) { write_integers(name, {value}); }
};

class SectionReader {
 public:
  virtual ~SectionReader() = default;
  virtual std::vector<double> read_reals(const std::string& name) const = 0;
  virtual std::vector<std::int64_t> read_integers(const std::string& name) const = 0;
  virtual std::string read_text(const std::string& name) const = 0;
  /// Throws CheckpointError when the section is absent.
  virtual std::unique_ptr<SectionReader> subsection(const std::string& name) const = 0;
  virtual bool has(const std::string& name) const = 0;
  /// Where this section is, for error messages ("run/checkpoint_000100.h5:/dem/walls/2").
  virtual std::string where() const = 0;

  /// An array that must hold exactly n values; throws CheckpointError otherwise.
  std::vector<double> read_reals(const std::string& name, std::size_t n) const {
    auto v = read_reals(name);
    check_size(name, v.size(), n);
    return v;
  }
  std::vector<std::int64_t> read_integers(const std::string& name, std::size_t n) const {
    auto v = read_integers(name);
    check_size(name, v.size(), n);
    return v;
  }
  double read_real(const std::string& name) const { return read_reals(name, 1)[0]; }
  std::int64_t read_integer(const std::string& name) const { return read_integers(name, 1)[0]; }

 private:
  void check_size(const std::string& name, std::size_t got, std::size_t expected) const {
    if (got != expected)
      throw CheckpointError(where() + "/" + name + " holds " + std::to_string(got) +
                            " values where " + std::to_string(expected) + " were expected");
  }
};

/// A module whose state goes into checkpoints under its own section name.
class Checkpointable {
 public:
  virtual ~Checkpointable() = default;
  /// Name of the section in the checkpoint ("dem", "scene", "spf", ...).
  virtual std::string checkpoint_section() const = 0;
  virtual void save_checkpoint(SectionWriter& out) const = 0;
  /// Restores exactly the state save_checkpoint wrote; throws CheckpointError when the section
  /// does not fit this object.
  virtual void load_checkpoint(const SectionReader& in) = 0;
};

/// The full state of a random engine as text (the standard's stream format), so that a module
/// drawing random numbers after set-up continues the same sequence after a restart.
inline void write_random_engine(SectionWriter& out, const std::string& name,
                                const std::mt19937_64& engine) {
  std::ostringstream s;
  s << engine;
  out.write_text(name, s.str());
}

inline void read_random_engine(const SectionReader& in, const std::string& name,
                               std::mt19937_64& engine) {
  std::istringstream s(in.read_text(name));
  s >> engine;
  if (!s)
    throw CheckpointError(in.where() + "/" + name + " is not the state of a random engine");
}

}  // namespace sandbridge::dem
