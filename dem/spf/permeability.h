#pragma once
// Permeability and porosity per flow block from the DEM (thesis section 3.2.3, Fig. 3.4).
//
// A measurement sphere at the centre of each block counts the particle centres inside it and
// measures its porosity from exact sphere-sphere intersection volumes. While a block keeps its
// particles (count at the end >= count at the start of an iteration) the permeability follows the
// volumetric strain through Kozeny-Carman after Tortike (Eq. 3.19); once it loses particles it is
// sanding and the permeability and porosity are interpolated towards the sanded values (Eq. 3.22-
// 3.23); a block whose porosity exceeds T is fully sanded (k = k_max, n = n_max).
//
// Volumetric strain: dilation positive, as in Eq. 3.19. It is taken from the measured porosity
// with incompressible grains, eps_v = (phi - phi_0)/(1 - phi), the finite form of the sum of
// strain rates of Eq. 3.20 for a region that keeps its grains; with it Eq. 3.19 is the
// Kozeny-Carman ratio (phi/phi_0)^3 ((1 - phi_0)/(1 - phi))^2.
//
// A block, once sanding, stays in the sanding branch (its permeability does not fall back to
// Eq. 3.19 when the count stops falling).

#include <cstddef>
#include <vector>

#include "dem/core/checkpointable.h"
#include "dem/core/parameters.h"
#include "dem/core/particles.h"
#include "dem/spf/cylindrical_grid.h"

namespace sandbridge::spf {

/// Eq. 3.19: k_1 = k_0 (1 + eps_v/phi_0)^3 / (1 + eps_v); eps_v dilation positive, > -phi_0.
double kozeny_carman_tortike(double k0, double phi0, double eps_v);
/// Volumetric strain (dilation positive) of a region of incompressible grains whose porosity
/// changed from phi0 to phi: (phi - phi0)/(1 - phi).
double volumetric_strain_from_porosity(double phi0, double phi);
/// Eq. 3.22: k_0 + (k_max - k_0)(phi_1 - phi_full)/(T - phi_full), the fraction kept in [0, 1].
double sanding_permeability(double k0, double k_max, double phi_full, double phi1, double t);
/// Eq. 3.23: n_0 + (n_max - n_0)(phi_1 - phi_full)/(T - phi_full), the fraction kept in [0, 1].
double sanding_porosity(double n0, double n_max, double phi_full, double phi1, double t);

struct PermeabilityParameters {
  static void declare_parameters(dem::ParameterSchema& schema);
  void parse_parameters(const dem::ParameterValues& values);
  void check() const;

  /// Diameter of a block's measurement sphere over the block length (cube root of its volume);
  /// 1.6 nearly circumscribes the block (section 3.4.2).
  double sphere_size = 1.6;
  int min_particles = 6;                           ///< per measurement sphere (section 3.4.2)
  double sanded_porosity = 0.85;                   ///< T of Eq. 3.22-3.23
  double max_permeability = 100.0 * 9.869233e-13;  ///< m^2, 100 D (section 3.4.2)
  double max_porosity = 0.95;                      ///< n_max of Eq. 3.23
  /// Porosity over the part of each sphere inside the grid (see measure_blocks).
  bool clip_to_grid = true;
};

struct BlockSample {
  std::size_t n_particles = 0;  ///< centres inside the measurement sphere
  double porosity = 1.0;        ///< exact intersection volumes
};

/// Measurement sphere radius of block b (m).
double measurement_radius(const CylindricalGrid& grid, std::size_t b, double sphere_size);
/// Fraction of block b's measurement sphere that lies inside the grid (between the well, the
/// outer radius and the platens), by midpoint quadrature on n^3 cells of its bounding cube.
double measurement_inside_fraction(const CylindricalGrid& grid, std::size_t b, double sphere_size,
                                   int n = 32);
/// Count and porosity in every block's measurement sphere (removed particles ignored). With
/// `inside_fraction` (one per block) the porosity refers to the part of the sphere inside the
/// grid, so that the well and the space beyond the platens do not count as pore space.
std::vector<BlockSample> measure_blocks(const CylindricalGrid& grid,
                                        const dem::ParticleSystem& particles, double sphere_size,
                                        const std::vector<double>& inside_fraction = {});

/// Largest relative changes of one update (for the 5 % convergence test of section 3.4.1), and
/// where the largest of them is. A block that is fully sanded before and after the update
/// (porosity at or above the sanded porosity T, Eq. 3.22-3.23) has its permeability and porosity
/// at their upper bounds whatever grains still pass through its sphere: the count of its one or
/// two loose grains is no input of the flow, and is not part of the measure (a grain in or out
/// of a sphere of one grain would be a change of 100 % at every iteration).
struct UpdateChange {
  enum class Quantity { none, particles, permeability, porosity };
  double particles = 0.0;
  double permeability = 0.0;
  double porosity = 0.0;
  Quantity largest = Quantity::none;  ///< which of the three is max()
  std::size_t block = 0;              ///< the block where max() occurs
  double max() const;
  /// "particle count", "permeability", "porosity" or "none".
  static const char* name(Quantity q);
  /// Folds one block's three changes into the largest so far.
  void add(std::size_t b, double particles_change, double permeability_change,
           double porosity_change);
};

class PermeabilityUpdate : public dem::Checkpointable {
 public:
  PermeabilityUpdate(const PermeabilityParameters& p, const CylindricalGrid& grid);

  /// Measures the initial state: phi_0 and counts per block, permeability k_0 everywhere.
  /// Throws dem::InputError when a block's sphere holds fewer than min_particles.
  void initialise(const dem::ParticleSystem& particles, double k0);
  /// One update after a DEM stage (Fig. 3.4); returns the relative changes.
  UpdateChange update(const dem::ParticleSystem& particles);

  const std::vector<double>& permeability() const { return k_; }
  /// Porosity for the flow: measured (Eq. 3.19 branch) or Eq. 3.23 (sanding).
  const std::vector<double>& porosity() const { return n_; }
  const std::vector<BlockSample>& samples() const { return last_; }
  bool sanding(std::size_t b) const { return sanding_[b] != 0; }
  bool fully_sanded(std::size_t b) const { return full_[b] != 0; }

  /// Section "permeability": the initial and current fields per block, the sanding onsets and
  /// the last measurement (an update compares against it). The measurement spheres' inside
  /// fractions follow from the grid and are not stored.
  std::string checkpoint_section() const override { return "permeability"; }
  void save_checkpoint(dem::SectionWriter& out) const override;
  void load_checkpoint(const dem::SectionReader& in) override;

 private:
  PermeabilityParameters p_;
  const CylindricalGrid& grid_;
  std::vector<double> inside_;
  std::vector<BlockSample> last_;
  std::vector<double> k0_, phi0_, k_, n_;
  std::vector<double> phi_full_, k_onset_, n_onset_;
  std::vector<char> sanding_, full_;
};

}  // namespace sandbridge::spf
