#pragma once
// Consolidated triaxial tests on a cylindrical sample of the Syncrude sand of thesis chapter 5
// (Tables 5.1-5.3), drained and undrained with water elements.
//
// Preparation: radius expansion of a uniform size distribution in a cylinder between two
// platens, servo consolidation of the lateral wall and the platens to sigma_h with the packing
// friction, then (anisotropic states) of the platens to sigma_v with the test friction. The wall
// stiffness is a fraction (0.1, Table 5.2) of the average grain stiffness.
//
// Loading: the top platen moves down in increments of axial strain (0.05 %, thesis 5.3.2.1),
// each over a fixed number of DEM steps (2000), the base platen stays; the lateral wall keeps
// sigma_h under servo control (on the total stress, water included, when undrained).
//
// Undrained (Fig. 5.9, Eq. 4.30, 4.53-4.57): a first increment with the solid only gives the pore
// pressure of its pore-volume change (Eq. 4.58-4.59) and the water stiffness that carries it; the
// sample goes back to the consolidated state, the water elements are switched on and every
// increment is run with solid and water. After each increment the water stiffness is set so that
// the water elements carry the pore pressure of the pore-volume change since consolidation
// (Eq. 4.53-4.57: K_w^{n+1} = K_w^n + dK_w, dK_w from the pressure difference dU' over the
// current contact sum). A negative pore pressure (dilation) needs a negative water stiffness:
// the water element then pulls on the overlap increment; its magnitude is kept below the solid's
// so that every contact stays stiff. Recorded: u (Eq. 5.5), q' (Eq. 5.8-5.9), p' (Eq. 5.6), the
// porosity of two measurement spheres (Fig. 5.8) and the volumetric strain.
// Compression positive.
//
// Checkpoints: TriaxialTest runs the same test in two calls, the preparation and the loading,
// and between increments its state is the DEM engine (section "dem") and the section
// "triaxial": the phase, the next increment, the records and counters so far, the reference of
// the consolidated sample, the water elements and the sign of their stiffness. A test restored
// from them continues at the next increment as the uninterrupted one (bit for bit on the same
// thread count).

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "dem/core/checkpointable.h"
#include "dem/core/parameters.h"
#include "dem/packing/equilibrium_parameters.h"

namespace sandbridge::dem {
class Simulation;
}

namespace sandbridge::bridge::sdp {

enum class TriaxialDrainage { drained, undrained };
/// What the pore pressure of the water-stiffness update comes from: the pore volume of the whole
/// sample (walls and grains, Eq. 4.68-4.74), or the mean porosity of the two measurement spheres
/// in the sample volume (Fig. 5.8, Eq. 4.59).
enum class PorePressureSource { sample, measurement_spheres };

struct TriaxialTestParameters {
  /// Subsection "SDP triaxial".
  static void declare_parameters(dem::ParameterSchema& schema);
  void parse_parameters(const dem::ParameterValues& values);

  // Sample and grains (Table 5.2).
  double sample_radius = 1.5e-3;       ///< m, cylinder (thesis 1.5 mm)
  double sample_height = 6.0e-3;       ///< m (thesis 6 mm)
  double radius_min = 0.05e-3;         ///< m (thesis 0.01 mm)
  double radius_max = 0.15e-3;         ///< m (thesis 0.15 mm)
  double density = 2650.0;             ///< kg/m^3
  double contact_modulus = 5.5e7;      ///< E_c, k = 4 R E_c (Pa)
  double shear_normal_ratio = 1.0;     ///< ks / kn of grains and walls
  double friction = 0.3;               ///< grain friction during the test (Contact/friction)
  bool vector_pair_loop = true;        ///< dry contacts eight at a time (Contact/pair loop)
  double wall_stiffness_factor = 0.1;  ///< wall kn / average grain kn
  bool gravity = false;                ///< 9.8 m/s^2 along -z
  double local_damping = 0.7;
  // Preparation.
  double target_porosity = 0.36;  ///< of the radius expansion
  double packing_friction = 0.0;  ///< while packing and consolidating (dense sample)
  std::uint64_t seed = 1;
  int expansion_stages = 10;
  long steps_per_stage = 500;
  double vertical_stress = 4.0e5;    ///< sigma_v of the consolidation (Pa)
  double horizontal_stress = 4.0e5;  ///< sigma_h of the consolidation and the test (Pa)
  /// Of the packing equilibrium and the consolidation ("Equilibrium"), and the walls' servo
  /// speed; built in code the rig keeps its larger step limit.
  dem::EquilibriumParameters equilibrium{0.01, 0.01, 400000, 1.0};
  // Test.
  TriaxialDrainage drainage = TriaxialDrainage::undrained;
  double strain_increment = 5.0e-4;  ///< axial strain per increment (1)
  long steps_per_increment = 2000;
  double max_axial_strain = 0.12;
  double water_compressibility = 3.0e-7;  ///< C_w (1/Pa), Fluid/compressibility; thesis 5.3.2.2
  PorePressureSource pore_pressure_source = PorePressureSource::sample;
  double measurement_sphere_fraction = 0.8;  ///< sphere radius / min(R, H/4)
  double max_negative_modulus_ratio = 0.9;   ///< |E_w| / E_c allowed when E_w < 0
  int threads = 1;
};

/// One record, after an increment (the first at the consolidated state).
struct TriaxialRecord {
  double axial_strain = 0.0;          ///< platen displacement / H0
  double volumetric_strain = 0.0;     ///< (V0 - V) / V0 of the walls' cylinder
  double axial_stress = 0.0;          ///< Pa, mean of the platens (total)
  double radial_stress = 0.0;         ///< Pa, lateral wall (total)
  double deviator_walls = 0.0;        ///< Pa, axial - radial
  double pore_pressure = 0.0;         ///< Pa, water elements, Eq. 5.5
  double void_pressure = 0.0;         ///< Pa, Eq. 4.58-4.59 from the update's source
  double void_pressure_sample = 0.0;  ///< Pa, Eq. 4.58-4.59, whole sample
  double void_pressure_exact = 0.0;   ///< Pa, K_f ln(V_p0 / V_p), whole sample
  double deviator_effective = 0.0;    ///< Pa, q' of Eq. 5.8-5.9
  double mean_effective = 0.0;        ///< Pa, p' of Eq. 5.6 (mean of the three axes)
  double mean_effective_walls = 0.0;  ///< Pa, (sigma_a + 2 sigma_r) / 3 - u
  double sample_porosity = 0.0;       ///< whole sample, Eq. 4.68-4.74
  double sphere_porosity_upper = 0.0;
  double sphere_porosity_lower = 0.0;
  double virtual_modulus = 0.0;  ///< E_w during the increment (Pa), signed
  double unbalanced_force_ratio = 0.0;
};

struct TriaxialResult {
  std::size_t n_particles = 0;
  double packed_porosity = 0.0;        ///< after the radius expansion
  double consolidated_porosity = 0.0;  ///< whole sample, Eq. 4.68-4.74
  double wall_stiffness = 0.0;         ///< N/m
  bool consolidation_converged = false;
  long consolidation_steps = 0;
  double time_step_solid = 0.0;  ///< s
  double time_step_water = 0.0;  ///< s, smallest with the water elements
  // Undrained calibration from the solid-only first increment.
  double calibration_pressure = 0.0;  ///< Pa, Eq. 4.58 of the trial increment
  double calibrated_modulus = 0.0;    ///< E_w (Pa)
  long clamped_updates = 0;           ///< updates limited by max_negative_modulus_ratio
  long skipped_updates = 0;           ///< updates where the contact sum was not positive
  std::vector<TriaxialRecord> records;
  /// Largest |sigma_r - sigma_h| / sigma_h over the loading records.
  double max_lateral_stress_error = 0.0;
  double max_abs_volumetric_strain = 0.0;
};

/// The test in steps a scene can checkpoint between: prepare(), then run_loading(), which calls
/// `after_increment` wherever the state may be saved (after the undrained calibration and after
/// every increment, the E_w update done). The sections are simulation() (restore it first) and
/// the test itself.
class TriaxialTest final : public dem::Checkpointable {
 public:
  explicit TriaxialTest(const TriaxialTestParameters& parameters);
  ~TriaxialTest() override;
  TriaxialTest(const TriaxialTest&) = delete;
  TriaxialTest& operator=(const TriaxialTest&) = delete;

  /// Radius expansion, consolidation, and the loading set-up (servos, reference).
  void prepare();
  /// The loading from where the test stands (prepared, or restored) to its end;
  /// `progress(fraction)` after each record, `after_increment()` where a checkpoint may go.
  void run_loading(const std::function<void(double)>& progress,
                   const std::function<void()>& after_increment);

  bool finished() const;
  /// DEM steps of the loading so far (with the undrained solid-only trial): what checkpoints
  /// count. 0 when prepared.
  long loading_steps() const;
  int increments() const;  ///< of the whole test
  const TriaxialResult& result() const;
  dem::Simulation& simulation();
  const dem::Simulation& simulation() const;

  std::string checkpoint_section() const override { return "triaxial"; }
  void save_checkpoint(dem::SectionWriter& out) const override;
  /// Needs the Simulation restored first (the water elements attach to its particles).
  void load_checkpoint(const dem::SectionReader& in) override;

 private:
  struct State;
  std::unique_ptr<State> s_;
};

/// Prepares the sample and runs the test; `progress(fraction)` after each increment when given.
TriaxialResult run_triaxial_test(const TriaxialTestParameters& parameters,
                                 const std::function<void(double)>& progress = {});

}  // namespace sandbridge::bridge::sdp
