#pragma once
// The DEM engine: particles, neighbour list, contact laws, parallel bonds, walls and the
// explicit central-difference integrator with local non-viscous damping. One step is
// find_contacts (list rebuilt when needed), compute_forces (pairs, bonds, walls, couplings) and
// integrate (thesis Eq. 3.4-3.6).
//
// Coupling to a FEM far field goes through an overlap band of particles (flag_band): motion
// constraints (MotionConstraint, e.g. PrescribedDisplacement) drive the band particles with the
// FEM displacement, band-band interactions can be switched off (set_band_pairs_excluded), and
// interaction_forces() gives the forces the other particles exert on the band, which go back to
// the FEM as its reaction.
//
// Threads: the contact and bond loops run over particles (bonds) in static OpenMP chunks; each
// thread adds its forces into its own buffer and the buffers are summed in thread order in the
// integration loop, so a run is bit-identical for the same thread count and differs only by
// round-off between thread counts.

#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/contact/contact_law.h"
#include "dem/contact/parallel_bond.h"
#include "dem/core/checkpointable.h"
#include "dem/core/domain.h"
#include "dem/core/energy_budget.h"
#include "dem/core/parameters.h"
#include "dem/core/particles.h"
#include "dem/neighbor/neighbor_list.h"
#include "dem/wall/walls.h"

namespace sandbridge::dem {

/// A module that adds forces to particles every step (fluid couplings: seepage forces, water
/// elements). apply() is called once per step before the contact forces; it may read the whole
/// particle state and writes the external force arrays efx/efy/efz (enabled for it).
class ForceCoupling {
 public:
  virtual ~ForceCoupling() = default;
  virtual void apply(ParticleSystem& particles, double time, double dt) = 0;
};

/// A module that prescribes the motion of particles (a FEM displacement driving the overlap
/// band). apply() is called once per step at the start of integrate(), after the forces of the
/// step are computed, with the time step (s) the integration then uses. It may read the whole
/// particle state and sets the velocity (m/s) and spin (rad/s) of particles that carry
/// flag_fixed only. The integrator leaves a fixed particle's velocity and spin as they are (no
/// force, gravity, external force or damping acts on it) and moves it by x + v dt with that same
/// dt, so a constraint that sets v = d / dt moves it by d to round-off. Constraints are applied
/// in the order they were added.
class MotionConstraint {
 public:
  virtual ~MotionConstraint() = default;
  virtual void apply(ParticleSystem& particles, double time, double dt) = 0;
};

/// A normal force added to the contact law's at every particle-particle and particle-wall contact
/// in overlap (SDP water elements, thesis Eq. 4.25-4.27 and 5.4: the normal stiffness of a contact
/// is the solid's plus the water's). The force acts along the contact normal, so it adds no
/// torque; its stiffness enters critical_time_step() and the wall servo gains. Indices are the
/// current particle indices. After the extension's stiffness changes, call Simulation::setup()
/// again so that the time step is checked against the new limit.
/// The energy budget counts the extension's strain energy (pair_energy, wall_energy). One that
/// changes its stiffness or rest overlaps between steps changes that energy at a fixed geometry;
/// it reports the change with Simulation::add_external_work() (extension_energy() before and
/// after), so that the balance stays closed.
class ContactNormalExtension {
 public:
  virtual ~ContactNormalExtension() = default;
  /// Normal force (N, > 0 repulsive) at the contact of i and j, where j is seen through the
  /// periodic image shift `shift` (m), at the current overlap (m).
  virtual double pair_force(std::size_t i, std::size_t j, const Vec3& shift,
                            double overlap) const = 0;
  /// Normal stiffness (N/m) the extension adds at that contact.
  virtual double pair_stiffness(std::size_t i, std::size_t j) const = 0;
  /// The same at the contact of particle i with wall number `wall`.
  virtual double wall_force(std::size_t wall, std::size_t i, double overlap) const = 0;
  virtual double wall_stiffness(std::size_t wall, std::size_t i) const = 0;
  /// Strain energy of the extension at that contact (J); by default that of a linear spring of
  /// the stiffness above, F^2 / (2 k).
  virtual double pair_energy(std::size_t i, std::size_t j, const Vec3& shift,
                             double overlap) const {
    const double f = pair_force(i, j, shift, overlap), k = pair_stiffness(i, j);
    return k > 0.0 ? 0.5 * f * f / k : 0.0;
  }
  virtual double wall_energy(std::size_t wall, std::size_t i, double overlap) const {
    const double f = wall_force(wall, i, overlap), k = wall_stiffness(wall, i);
    return k > 0.0 ? 0.5 * f * f / k : 0.0;
  }
};

struct IntegrationParameters {
  static void declare_parameters(ParameterSchema& schema);
  void parse_parameters(const ParameterValues& values);

  double local_damping = 0.7;   ///< PFC local damping coefficient alpha (1)
  double time_step = 0.0;       ///< s; 0 means safety_factor x critical
  double safety_factor = 0.8;   ///< fraction of the critical time step used by default (1)
  Vec3 gravity{0.0, 0.0, 0.0};  ///< m/s^2
};

/// An upper bound of Simulation::critical_time_step() for any sample that holds a grain of this
/// radius and density, known before the sample exists: the grain alone (its own linear-law
/// stiffness k = 4 R E_c, Eq. 4.31, or its Rayleigh time step under Hertz-Mindlin). Contacts,
/// walls, bonds and water elements only add stiffness, so the critical step of the sample is at
/// most this; both bounds grow with the radius, so the smallest grain gives the tightest.
double single_grain_time_step(const ContactParameters& contact, double radius, double density);

/// Throws InputError naming "Integration/time step" when a fixed time step (> 0) exceeds
/// single_grain_time_step of the smallest grain: such a run could only be refused once its sample
/// is built, so it is refused before any work. The exact check runs again at Simulation::setup.
void check_time_step_for_grains(const IntegrationParameters& integration,
                                const ContactParameters& contact, double smallest_radius,
                                double density);

/// A run whose motion is no longer one an explicit integration of the contact forces can give:
/// a position, velocity or spin that is not finite, or a grain that moves more than
/// Simulation::kMaxStepFraction of its radius in one step. Thrown by Simulation::step() (the
/// check of check_motion_is_bounded()); the message names the particle, the time step against
/// the critical one and the parameters to change.
class UnstableMotionError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ContactStatistics {
  std::size_t n_contacts = 0;  ///< particle-particle contacts in overlap
  std::size_t n_wall_contacts = 0;
  std::size_t n_bonds = 0;  ///< intact bonds
};

class Simulation : public Checkpointable {
 public:
  Simulation();

  static void declare_parameters(ParameterSchema& schema);
  void parse_parameters(const ParameterValues& values);

  ParticleSystem& particles() { return particles_; }
  const ParticleSystem& particles() const { return particles_; }
  Domain& domain() { return domain_; }
  const Domain& domain() const { return domain_; }
  /// The contact parameters, editable for the set-up of a material (law, moduli, damping); a
  /// stage that runs with another friction coefficient uses set_friction() or ScopedFriction
  /// (dem/core/scoped_friction.h).
  ContactParameters& contact() { return contact_; }
  const ContactParameters& contact() const { return contact_; }
  /// Coulomb friction coefficient mu of the particle-particle contacts (dimensionless, 1): the
  /// tangential contact force is limited to mu times the normal force. Range 0 <= mu < infinity
  /// (0: frictionless; `Contact/friction` in an input file allows 0 to 10, a large value holds
  /// the contacts without slip); anything else throws std::invalid_argument. Walls carry their
  /// own coefficient (Wall::friction). Takes effect at the next step; the tangential springs are
  /// kept, and one beyond the new limit is cut back to it there.
  void set_friction(double mu);
  double friction() const { return contact_.friction; }
  IntegrationParameters& integration() { return integration_; }
  NeighborList& neighbors() { return neighbors_; }
  const NeighborList& neighbors() const { return neighbors_; }
  std::vector<Wall>& walls() { return walls_; }
  const std::vector<Wall>& walls() const { return walls_; }
  BondSet& bonds() { return bonds_; }
  const BondSet& bonds() const { return bonds_; }

  /// Adds a sphere with the linear law's per-particle stiffness k = 4 R E_c (Eq. 4.31).
  std::size_t add_particle(const Vec3& position, double radius, double density,
                           std::uint8_t material = 0);
  void add_coupling(ForceCoupling* coupling) { couplings_.push_back(coupling); }
  /// Adds a motion constraint, applied at every step after the ones added before it; the
  /// simulation shares its ownership. Constraints are not part of the checkpoint (each saves its
  /// own section).
  void add_constraint(std::shared_ptr<MotionConstraint> constraint);
  /// Removes that constraint; returns whether it was there.
  bool remove_constraint(const std::shared_ptr<MotionConstraint>& constraint);
  void clear_constraints() { constraints_.clear(); }
  const std::vector<std::shared_ptr<MotionConstraint>>& constraints() const { return constraints_; }
  /// Sets (or, with nullptr, removes) the contact normal-force extension; not owned.
  void set_contact_extension(const ContactNormalExtension* extension) {
    contact_extension_ = extension;
  }
  const ContactNormalExtension* contact_extension() const { return contact_extension_; }

  void set_threads(int n_threads);
  int threads() const { return n_threads_; }
  /// Contact/pair loop: whether the linear law without rolling, extension or energy terms (its
  /// parallel bonds included) takes the eight-lane contact loop where this build has it
  /// (contact/linear_pair_batch.h); on by default, off gives the scalar loop (the two agree to
  /// round-off).
  void set_batched_contacts(bool on) { contact_.vector_pair_loop = on; }
  bool batched_contacts() const { return contact_.vector_pair_loop; }
  /// Whether this build has the eight-lane loop (AVX-512).
  static bool vector_pair_loop_built();
  void enable_energy(bool on);
  bool energy_enabled() const { return energy_on_; }
  const EnergyBudget& energy() const { return energy_; }
  /// Energy given to the particles between two steps by an agent outside the engine (J), added
  /// to the budget's external work while the book-keeping runs.
  void add_external_work(double work);
  /// Strain energy the contact extension stores at the current positions, F^2 / (2 k) summed
  /// over the particle-particle and particle-wall contacts in overlap (J); 0 without extension.
  double extension_energy() const;

  /// Critical time step (s), thesis Eq. 3.21 as PFC: min sqrt(m / k_sum) over
  /// particles, k_sum the stiffness of the contacts, walls and bonds acting now (the particle's
  /// own k when it touches nothing; the normal stiffness of a contact extension added to the
  /// contact's), and sqrt(I / (kn_bar I_bond)) for bond bending;
  /// Hertz-Mindlin the same sum with each contact's (and wall contact's) tangent stiffness
  /// 2 E* sqrt(R* d) at its current overlap, and at most the Rayleigh time step. The automatic
  /// time step is recomputed at every neighbour-list rebuild.
  double critical_time_step() const;
  /// The critical time step when the time step was last fixed (setup, a neighbour-list rebuild
  /// under the automatic time step, bonding); 0 before setup() and after a restore.
  double critical_time_step_when_fixed() const { return critical_dt_; }

  /// Blow-up watch. A stable explicit integration moves a grain in one step by v dt <=
  /// v sqrt(m / k), which is the overlap an impact at speed v makes (1/2 m v^2 = 1/2 k d^2): a
  /// few per cent of a radius at any speed granular loading gives (the ratio v dt / R does not
  /// depend on R: v sqrt(pi rho / (3 E_c)) under the linear law, 0.05 for sand at 10 m/s and
  /// E_c = 5e8 Pa). A grain moving half its radius in one step (the surface of a spinning one
  /// included) jumps through its contacts and beyond the neighbour skin: the integration has
  /// left its stability limit, and the overlaps it makes grow without bound until the state is
  /// infinite or NaN.
  static constexpr double kMaxStepFraction = 0.5;
  /// Steps between two checks in step(): cheap (one pass over the particles every ten steps)
  /// and early enough that the state is still finite when an instability is caught.
  static constexpr long kMotionCheckInterval = 10;
  /// Throws UnstableMotionError when a particle's position, velocity or spin is not finite, or
  /// a free particle moves (or its surface turns) more than kMaxStepFraction of its radius in a
  /// time step. Removed particles are not checked, prescribed (flag_fixed) ones for finiteness
  /// only.
  void check_motion_is_bounded() const;
  /// Whether the watch also bounds the step length (default) or checks finiteness only. Radius
  /// expansion grows every grain at once, and the overlaps it makes expel grains at speeds no
  /// loading gives, by a stable integration of a state far from equilibrium: the packer turns
  /// the step-length bound off while it grows the grains (ScopedStepLengthWatch).
  void set_step_length_watch(bool on) { watch_step_length_ = on; }
  bool step_length_watch() const { return watch_step_length_; }
  /// Builds the neighbour list and fixes the time step; throws InputError when the user's time
  /// step exceeds the critical one. Call after adding particles and walls, before step().
  void setup();
  double time_step() const { return dt_; }
  double time() const { return time_; }
  long n_steps() const { return n_steps_; }

  void step(long n = 1);
  /// Called at the end of every step(n) call with the total step count: how a long phase made of
  /// many step() calls (packing, consolidation) reports progress without knowing of it. Empty
  /// by default; not part of the checkpoint.
  void set_step_observer(std::function<void(long n_steps)> observer) {
    step_observer_ = std::move(observer);
  }
  /// Renumbers the particles along the cells of the neighbour grid (z, y, x) for memory
  /// locality, carrying contact histories, bonds and wall histories over. Stable ids stay.
  void reorder_spatially();
  /// Call after moving particles by hand between steps: the next step checks the Verlet
  /// criterion from the positions instead of the displacement tracked by the integrator.
  void invalidate_neighbors() { max_displacement2_ = -1.0; }
  /// The next step rebuilds the neighbour list whatever the particles moved: call after changing
  /// flag_band by hand (set_band does it), so that the band exclusion, the bond map and the set
  /// of band particles whose interaction forces are recorded follow the new flags. Any list
  /// build before that step fulfils the request.
  void request_neighbor_rebuild() { rebuild_requested_at_build_ = neighbors_.n_builds(); }

  /// Overlap band. Band particles (flag_band) lie where the DEM overlaps the FEM far field: the
  /// FEM drives them (a MotionConstraint), and the forces the other particles exert on them are
  /// the reaction that goes back to the FEM (interaction_forces).
  ///
  /// Sets or clears flag_band of particle i (a current index); the change takes effect at the
  /// next step (request_neighbor_rebuild).
  void set_band(std::size_t i, bool in_band);
  /// With the exclusion on, two band particles do not interact: the neighbour list leaves out
  /// their pairs (so neither the scalar nor the eight-lane contact loop sees them), and a bond
  /// whose two ends are band particles gives no force and cannot break (its state is frozen
  /// until the exclusion is switched off; the critical time step still counts its stiffness).
  /// Why: the FEM represents the band's material, so DEM forces between two driven band
  /// particles would count the band's stiffness twice; only the forces of the free particles on
  /// the band particles are the reaction that goes to the FEM. Takes effect at the next step
  /// (the list is rebuilt then); off by default, saved in the checkpoint. While it is on,
  /// bond_contacts() bonds no pair of band particles, and the energy budget's strain term holds
  /// neither the excluded contacts nor the frozen bonds.
  void set_band_pairs_excluded(bool excluded);
  bool band_pairs_excluded() const { return neighbors_.band_pairs_excluded(); }
  /// The force (N) the contacts and bonds of each listed band particle (current indices) exerted
  /// on it at the last force evaluation (compute_forces, at the positions before the last
  /// integration): contact springs and dashpots, the contact extension's normal force and the
  /// parallel bonds, from every partner the list holds (with the band exclusion on, the free
  /// particles only). Not in it: walls, gravity, the external forces efx/efy/efz of the
  /// couplings and any torque. Recorded in compute_forces for the particles that carried
  /// flag_band at the last neighbour-list build; throws std::invalid_argument for an index that
  /// is not one of them (none before the first step). Survives reorder_spatially() and
  /// checkpoints.
  std::vector<Vec3> interaction_forces(const std::vector<std::size_t>& indices) const;
  /// Takes particle i out of the model (produced sand, a drilled grain): flagged removed, at
  /// rest, with no forces. Call finish_removals() once after a set of removals, before the next
  /// step.
  void remove_particle(std::size_t i);
  /// Rebuilds the neighbour list now, so that removed particles leave it: a removed grain left
  /// in the list would act as a fixed obstacle on its neighbours until the next rebuild, which
  /// in a sample near equilibrium may be thousands of steps away. The automatic time step
  /// follows the new contacts, as at every rebuild.
  void finish_removals();
  void find_contacts();
  void compute_forces();
  void integrate();

  /// Bonds every pair in contact (or within the gap tolerance) with probability
  /// degree_of_bonding; returns the number of bonds created.
  std::size_t bond_contacts(const BondParameters& parameters, std::uint64_t seed);

  ContactStatistics statistics() const;
  /// Mean resultant force over mean contact force (1), PFC's unbalanced-force ratio; 0 without
  /// contacts, NaN when a force is not finite (a failed run, never a converged one).
  double unbalanced_force_ratio() const;

  /// The whole engine state in section "dem": parameters, particles, neighbour list with the
  /// contact histories, bonds with their breaks, walls with their servo state and contact
  /// histories, time, step, time step, energy budget and the overlap band (the exclusion switch,
  /// a pending list rebuild and the recorded band forces) (core/state_checkpoint.cc). A restored
  /// simulation continues bit-identically on the same thread count; couplings are not part of
  /// it (each saves its own section).
  std::string checkpoint_section() const override { return "dem"; }
  void save_checkpoint(SectionWriter& out) const override;
  void load_checkpoint(const SectionReader& in) override;

  /// Visits every particle-particle contact in overlap with its contact point and the elastic
  /// force on i (N): f(i, j, contact_point, force_on_i).
  void for_each_contact(
      const std::function<void(std::size_t, std::size_t, const Vec3&, const Vec3&)>& f) const;
  /// Visits every particle-wall contact: f(particle, contact_point, elastic force on it).
  void for_each_wall_contact(
      const std::function<void(std::size_t, const Vec3&, const Vec3&)>& f) const;

 private:
  template <bool kEnergy>
  void compute_pair_forces();
  template <ContactLaw L, bool kEnergy, bool kRolling>
  void dispatch_pair_force_loop();
  template <ContactLaw L, bool kEnergy, bool kRolling, bool kBonded>
  void pair_force_loop();
  /// The linear law without rolling, extension or energy terms, eight entries at a time
  /// (contact/linear_pair_batch.h), with the listed bonds updated per entry (kBonded); false
  /// when this build cannot use it.
  template <bool kBonded>
  bool batched_pair_force_loop();
  template <bool kEnergy>
  void compute_bond_forces();
  /// Finds the neighbour-list entry of every intact bond (bond_of_entry_), or lists the bond in
  /// unlisted_bonds_ when its pair is not in the list; redone after each list build.
  void map_bonds_to_pairs();
  /// Records the bonds that broke this step (bond_failures_), in bond order.
  void record_bond_breaks();
  template <bool kEnergy>
  void compute_wall_forces();
  template <bool kEnergy>
  void integrate_impl();
  void ensure_buffers();
  /// Sums the pair and bond forces of the band particles over the thread buffers, before the
  /// wall forces are added (interaction_forces); the band is looked up again after a list build.
  void record_band_interaction_forces();
  /// The band's state in the checkpoint's subsection "band" (core/state_checkpoint.cc).
  void write_band(SectionWriter& out) const;
  void read_band(const SectionReader& in);
  /// Carries the recorded band forces over a renumbering (new_index[i]: where particle i went).
  void renumber_band_record(const std::vector<std::uint32_t>& new_index);
  /// The neighbour list built anew from the current positions, the force buffers sized to it
  /// and the automatic time step recomputed from the new contacts.
  void rebuild_neighbor_list();
  /// critical_dt_ from the current contacts, and the automatic time step from it.
  void revise_time_step();
  /// The message of UnstableMotionError for particle i.
  std::string unstable_motion_message(std::size_t i, bool finite, double step_fraction) const;

  ParticleSystem particles_;
  Domain domain_;
  ContactParameters contact_;
  IntegrationParameters integration_;
  NeighborList neighbors_;
  BondSet bonds_;
  std::vector<Wall> walls_;
  std::vector<std::vector<Vec3>> wall_shear_;    // per wall, per particle
  std::vector<std::vector<Vec3>> wall_rolling_;  // per wall, per particle, when rolling is on
  std::vector<ForceCoupling*> couplings_;
  std::vector<std::shared_ptr<MotionConstraint>> constraints_;
  std::function<void(long)> step_observer_;
  const ContactNormalExtension* contact_extension_ = nullptr;

  int n_threads_ = 1;
  double dt_ = 0.0;
  double critical_dt_ = 0.0;  // critical_time_step() when dt_ was last fixed
  // critical_dt_ at the last step the blow-up watch found the motion bounded (0: none yet).
  double bounded_critical_dt_ = 0.0;
  bool watch_step_length_ = true;
  double time_ = 0.0;
  long n_steps_ = 0;
  bool set_up_ = false;
  bool energy_on_ = false;
  bool energy_started_ = false;
  // Largest squared displacement since the last neighbour build, tracked by the integrator;
  // negative when unknown (positions changed outside integrate()).
  double max_displacement2_ = -1.0;
  long builds_since_reorder_ = 0;
  // A rebuild requested by request_neighbor_rebuild(): the list's build count at the request,
  // which any later build makes stale (kNoBuild: none requested).
  static constexpr std::size_t kNoBuild = static_cast<std::size_t>(-1);
  std::size_t rebuild_requested_at_build_ = kNoBuild;
  // The band particles (flag_band at the list build band_indices_build_), ascending current
  // indices, and their contact and bond forces (N) of the last force evaluation.
  std::vector<std::uint32_t> band_indices_;
  std::vector<Vec3> band_interaction_forces_;
  std::size_t band_indices_build_ = kNoBuild;
  EnergyBudget energy_;
  double zeta_ = 0.0;  // damping ratio from the restitution
  // Extra force/torque buffers for threads 1..T-1, six arrays of N each.
  std::vector<ParticleArray<double>> buffers_;
  // The buffers hold zeros below this particle index: the sum in integrate() starts there. A
  // pair loop's thread writes only at its blocks' particles and their partners j > i, so with
  // two threads only the upper half is summed.
  std::size_t buffers_dirty_from_ = 0;
  // Per-thread partial sums (energy terms, counters), summed in thread order.
  struct alignas(64) ThreadSums {
    double strain = 0.0, damping = 0.0, friction = 0.0, local = 0.0, external = 0.0, kinetic = 0.0;
    std::size_t contacts = 0;
    std::size_t lowest_written = static_cast<std::size_t>(-1);  ///< by the thread's ForceSink
  };
  std::vector<ThreadSums> sums_;
  // Bonds are updated inside the pair loop, which has the pair's geometry at hand: per neighbour
  // block, the bond of each list entry (kNoBond where none). The few bonds whose pair is not in
  // the list (stretched beyond the cutoff) have a loop of their own.
  static constexpr std::uint32_t kNoBond = 0xffffffffu;
  std::vector<std::vector<std::uint32_t>> bond_of_entry_;
  std::vector<std::uint32_t> unlisted_bonds_;
  std::size_t listed_bonds_ = 0;
  bool bond_map_valid_ = false;
  std::size_t bond_map_builds_ = 0, bond_map_size_ = 0;
  std::vector<std::vector<std::pair<std::size_t, BondFailure>>> bond_failures_;  // per thread
};

/// Scope over which a contact extension changes its stiffness or rest overlaps between steps:
/// the change of its stored energy at the fixed geometry (extension_energy() at the end less at
/// the start) goes into the energy budget as external work, also when the scope is left by an
/// exception. Nested scopes would count the inner change twice.
class ExtensionEnergyChange {
 public:
  explicit ExtensionEnergyChange(Simulation& sim)
      : sim_(sim), before_(sim.energy_enabled() ? sim.extension_energy() : 0.0) {}
  ~ExtensionEnergyChange() {
    if (sim_.energy_enabled())
      sim_.add_external_work(sim_.extension_energy() - before_);
  }
  ExtensionEnergyChange(const ExtensionEnergyChange&) = delete;
  ExtensionEnergyChange& operator=(const ExtensionEnergyChange&) = delete;

 private:
  Simulation& sim_;
  double before_;
};

}  // namespace sandbridge::dem
