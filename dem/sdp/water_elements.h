#pragma once
// SDP water elements inside the DEM (thesis chapters 4-5). Every particle carries a water element
// of the same position and size with a normal stiffness only. At each contact the normal force
// is the solid part of the contact law plus a water part (Eq. 5.4: K_T = K_s(c) + K_w(c)); the
// water part acts on the overlap increment since the undrained loading began, so the water
// elements carry the excess pore pressure and the solid elements the effective stress. The
// overlap at the start is recovered from the particle positions (and wall overlaps) stored then,
// so contacts that form later start from zero.
//
// The class is the Simulation's ContactNormalExtension; the free functions measure the pore
// pressure the water elements carry (Eq. 4.47, 5.1-5.2), sample averages (Eq. 5.5-5.6) and the
// effective stress (Eq. 5.3). Compression positive.
//
// Checkpoints: the water elements are a section of their own ("water elements"): the stiffness,
// the reference geometry and E_w by stable id. The Simulation they attach to is restored first
// (its own section); the coupling to it (set_contact_extension) is the owner's.

#include <array>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "dem/core/checkpointable.h"
#include "dem/core/simulation.h"
#include "dem/core/vec3.h"

namespace sandbridge::dem::sdp {

class WaterElements final : public ContactNormalExtension, public Checkpointable {
 public:
  /// Attaches to `sim` as its contact extension, with zero water stiffness until
  /// begin_undrained(). Requires the linear contact law (throws InputError otherwise).
  explicit WaterElements(Simulation& sim);
  ~WaterElements() override;
  WaterElements(const WaterElements&) = delete;
  WaterElements& operator=(const WaterElements&) = delete;

  /// Undrained loading begins now: the current geometry becomes the reference of the water
  /// elements, and each particle's water stiffness is k_w = 4 R E_w (Eq. 4.34) from the virtual
  /// water modulus E_w (Eq. 4.33). Checks the time step against the stiffer contacts (setup()).
  void begin_undrained(double virtual_water_modulus);
  /// Incremental update between load steps, Eq. 4.53: a new E_w on the same reference.
  void set_virtual_modulus(double virtual_water_modulus);
  double virtual_modulus() const { return modulus_; }

  /// Dissipation: remembers the current water stiffness as K_w0 of Eq. 4.42-4.46.
  void begin_dissipation();
  /// Sets each particle's water stiffness to Eq. 4.46 of its K_w0, its solid stiffness and its
  /// factor beta in [0, 1] (indexed by current particle index).
  void set_dissipation(const std::vector<double>& beta);

  /// Water stiffness of particle i (current index), N/m.
  double particle_stiffness(std::size_t i) const;
  /// Reference overlap of the pair (i, j) through `shift`, and of particle i with wall w (m).
  double reference_overlap(std::size_t i, std::size_t j, const Vec3& shift) const;
  double reference_wall_overlap(std::size_t wall, std::size_t i) const;

  // ContactNormalExtension: the water part of the normal force, K_w(c) (overlap - reference),
  // with K_w(c) the series stiffness of the two water elements or of the water element and the
  // wall (Eq. 4.27).
  double pair_force(std::size_t i, std::size_t j, const Vec3& shift, double overlap) const override;
  double pair_stiffness(std::size_t i, std::size_t j) const override;
  double wall_force(std::size_t wall, std::size_t i, double overlap) const override;
  double wall_stiffness(std::size_t wall, std::size_t i) const override;

  // Checkpointable: the state by stable id, restored into water elements attached to the
  // restored Simulation (same particle ids and walls; throws CheckpointError otherwise).
  std::string checkpoint_section() const override { return "water elements"; }
  void save_checkpoint(SectionWriter& out) const override;
  void load_checkpoint(const SectionReader& in) override;

 private:
  void set_modulus_without_check(double virtual_water_modulus);
  std::size_t slot(std::size_t i) const;
  friend double calibrate_virtual_modulus(WaterElements&, double, double,
                                          const std::array<double, 3>&);

  Simulation& sim_;
  // By stable particle id, so that spatial renumbering keeps them.
  std::vector<double> stiffness_;
  std::vector<double> stiffness_at_dissipation_;
  std::vector<Vec3> reference_position_;
  std::vector<std::vector<double>> reference_wall_overlap_;  // per wall, per id
  double modulus_ = 0.0;
};

/// Diagonal stresses of each particle (Pa, compression positive), in the particle's share of the
/// sample volume (the factor (1 - n_avg)/V_m of Eq. 4.47 and 5.2).
struct ParticleStresses {
  std::vector<std::array<double, 3>> water;  ///< u_(m)ii, Eq. 5.2
  std::vector<std::array<double, 3>> total;  ///< the same with all contact forces (K_T, Eq. 5.4)
  /// Particle pore pressure, Eq. 5.1: the mean of the three water components.
  double pore_pressure(std::size_t i) const;
  /// Particle effective stress along axis a, Eq. 5.3: total minus the pore pressure.
  double effective(std::size_t i, int axis) const;
};

/// Measures ParticleStresses of every particle; n_avg the porosity of the whole sample.
ParticleStresses measure_particle_stresses(const Simulation& sim, const WaterElements& water,
                                           double average_porosity);

/// Averages over the particles selected by `include` (all when empty), Eq. 5.5-5.6.
struct SampleStresses {
  double pore_pressure = 0.0;                ///< Eq. 5.5
  std::array<double, 3> water_stress{};      ///< mean u_(m)ii per axis
  std::array<double, 3> effective_stress{};  ///< Eq. 5.6
  std::size_t n_particles = 0;
};
SampleStresses average_stresses(const ParticleStresses& stresses,
                                const std::function<bool(std::size_t)>& include = {});

/// Virtual water modulus E_w (Eq. 4.33) with which the water elements, in the current geometry
/// against their reference, carry the pore pressure `target` (Pa): Eq. 4.30 / 4.57 generalised.
/// `weights` picks the water-stress components that define the pore pressure: {1/3, 1/3, 1/3}
/// is the mean of Eq. 5.1; {0, 0, 1} the vertical component, for a loose packing in 1D
/// compression whose lateral contacts carry nothing. The wall contacts combine water and wall
/// stiffness in series (Eq. 4.27), which makes the pressure nonlinear in E_w: solved by fixed
/// point to 1e-12. Leaves the found modulus set; call Simulation::setup() before stepping.
double calibrate_virtual_modulus(WaterElements& water, double target, double average_porosity,
                                 const std::array<double, 3>& weights);

}  // namespace sandbridge::dem::sdp
