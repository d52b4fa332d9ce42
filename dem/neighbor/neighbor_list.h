#pragma once
// Verlet neighbour list built from a cell list in O(N). Each pair (i, j), i < j, closer than
// R_i + R_j + skin is stored once, in i's segment, sorted by j, with the periodic image shift of
// j and the pair's tangential history. The list is rebuilt when some particle has moved more
// than half the skin since the last build; histories carry over to the new list.

#include <cstdint>
#include <vector>

#include "dem/core/domain.h"
#include "dem/core/parameters.h"
#include "dem/core/particles.h"
#include "dem/core/vec3.h"

namespace sandbridge::dem {

class NeighborList {
 public:
  static void declare_parameters(ParameterSchema& schema);
  void parse_parameters(const ParameterValues& values);

  /// Skin as a fraction of the largest particle diameter (1).
  void set_skin_fraction(double f);
  double skin() const { return skin_; }

  /// Wraps periodic coordinates into the box and rebuilds the list, keeping the histories of
  /// pairs that stay in it. Throws InputError when a periodic box is shorter than three cutoffs.
  void build(ParticleSystem& particles, const Domain& domain);
  /// Whether a particle moved more than half the skin since the last build.
  bool needs_rebuild(const ParticleSystem& particles) const;
  double max_displacement_squared(const ParticleSystem& particles) const;

  std::size_t n_pairs() const { return partner_.size(); }
  std::size_t n_builds() const { return n_builds_; }
  // CSR layout: pairs of particle i are start()[i] .. start()[i+1]-1.
  const std::vector<std::uint32_t>& start() const { return start_; }
  const std::vector<std::uint32_t>& partner() const { return partner_; }
  const std::vector<std::uint8_t>& shift() const { return shift_; }
  std::vector<Vec3>& shear() { return shear_; }
  const std::vector<Vec3>& shear() const { return shear_; }
  /// Index of the pair (i, j) in the list, or -1.
  long find(std::uint32_t i, std::uint32_t j) const;
  /// Reference positions of the last build (for the displacement criterion).
  const std::vector<float>& reference_x() const { return x0_; }

 private:
  double skin_fraction_ = 0.1;
  double skin_ = 0.0;
  std::size_t n_builds_ = 0;
  std::vector<std::uint32_t> start_, partner_;
  std::vector<std::uint8_t> shift_;
  std::vector<Vec3> shear_;
  // Positions at the last build, relative to the box corner, in single precision: the criterion
  // needs them to a small fraction of the skin only.
  std::vector<float> x0_, y0_, z0_;
  Vec3 origin_;
  // Cell list scratch, kept between builds to avoid reallocation.
  std::vector<std::uint32_t> cell_start_, cell_members_, cell_of_;
};

}  // namespace sandbridge::dem
