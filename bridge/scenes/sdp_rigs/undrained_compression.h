#pragma once
// Isotropic undrained compression of a box sample with water elements (thesis 4.3.1, Table 4.1,
// regular packing; 4.3.2.1, Table 4.2, irregular packing), verified against Skempton's B.
//
// 1. The sample is seated at the seating stress (servo walls, solid only).
// 2. A drained increment to the calibration stress gives the skeleton compressibility C_s
//    (Eq. 4.50-4.51) and the pore pressure its void change would make in a closed sample
//    (Eq. 4.58-4.59); the water stiffness that carries it is found (Eq. 4.30, 4.33-4.34).
// 3. The sample goes back to its seated state, the water elements are switched on, and the
//    total stress rises in steps, first to the calibration stress, then by the load increment
//    to the largest stress. After each step the water stiffness is
//    updated from the pore pressure the void change implies (Eq. 4.53-4.55).
// In a rigid cylinder (thesis 4.3.2.2, Table 4.3) the sample is seated by the cylinder wall and
// the platens, then the cylinder wall stays where it is and only the platens load it: the total
// stress of the steps, and of C_s, is the axial stress. In undrained 1D compression
// eps_v = m_v dsigma'_a = n C_w u with dsigma_a = dsigma'_a + u, so u = dsigma_a / (1 + n C_w /
// m_v): the same line B dsigma with C_s the drained axial compressibility m_v.
// Each step records the water-element pore pressure (Eq. 5.5), the void-change pressure (linear
// Eq. 4.58 and exact K_f ln(V_p0/V_p)), and the closed forms u = B dsigma (Eq. 4.52) and
// u = eps_v / (n0 C_w) (Eq. 4.2 with incompressible grains).

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "dem/core/parameters.h"
#include "dem/packing/equilibrium_parameters.h"

namespace sandbridge::bridge::sdp {

struct UndrainedCompressionParameters {
  static void declare_parameters(dem::ParameterSchema& schema);
  void parse_parameters(const dem::ParameterValues& values);

  std::string vessel = "box";        ///< "box" (six servo walls) or "rigid cylinder" (Table 4.3)
  std::string packing = "regular";   ///< "regular" (simple cubic) or "irregular" (random)
  double cylinder_radius = 5.0e-3;   ///< rigid cylinder: m (Table 4.3: 25 mm)
  double cylinder_height = 20.0e-3;  ///< rigid cylinder: m (Table 4.3: 100 mm)
  double target_porosity = 0.37;     ///< rigid cylinder: of the radius expansion
  int lattice_size = 8;              ///< regular: spheres along each side
  long n_particles = 600;            ///< irregular: spheres in the box
  double box_size = 9.0e-3;          ///< irregular: side of the initial box (m)
  std::uint64_t seed = 1;
  double radius = 0.5e-3;                  ///< m
  double density = 2650.0;                 ///< kg/m^3
  double particle_stiffness = 1.4e7;       ///< k_s of a sphere (N/m), Table 4.1
  double wall_stiffness = 7.0e7;           ///< N/m
  double friction = 0.5;                   ///< during the test (Contact/friction)
  bool vector_pair_loop = true;            ///< dry contacts eight at a time (Contact/pair loop)
  double preparation_friction = 0.0;       ///< irregular: while the sample is compacted
  double water_compressibility = 4.6e-10;  ///< C_w (1/Pa), Fluid/compressibility (Table 4.1)
  double seating_stress = 0.0;             ///< Pa
  double calibration_stress = 1.0e6;       ///< Pa, end of the drained increment
  double load_increment = 1.0e6;           ///< Pa, undrained steps after the first
  double maximum_stress = 5.0e6;           ///< Pa
  bool incremental_update = true;          ///< Eq. 4.53-4.55 between steps
  long update_interval = 0;                ///< DEM steps between updates within a step; 0: none
  double update_tolerance = 2.0e-3;        ///< relative, water-element vs pore-volume pressure
  /// Tolerances and step limit of every DEM equilibrium ("Equilibrium"; the servo speed is the
  /// walls' own). Built in code the rig keeps its tighter thesis values.
  dem::EquilibriumParameters equilibrium{1.0e-3, 1.0e-3, 400000, 1.0};
};

struct UndrainedStep {
  double total_stress = 0.0;    ///< mean wall (box) or platen (cylinder) stress since seating (Pa)
  double lateral_stress = 0.0;  ///< rigid cylinder: its wall's stress since seating (Pa)
  double volumetric_strain = 0.0;    ///< box volume decrease / seated volume
  double pore_pressure = 0.0;        ///< water elements, Eq. 5.5 (Pa)
  double void_pressure = 0.0;        ///< Eq. 4.58-4.59 (Pa)
  double void_pressure_exact = 0.0;  ///< K_f ln(V_p0 / V_p) (Pa)
  double skempton = 0.0;             ///< B dsigma, Eq. 4.52 (Pa)
  double strain_closed_form = 0.0;   ///< eps_v / (n0 C_w) (Pa)
  double virtual_modulus = 0.0;      ///< E_w at the start of the step (Pa)
  int updates_within = 0;            ///< updates of E_w within the step (update interval > 0)
  bool following_diverged = false;   ///< the updates within the step stopped (see
                                     ///< PoreVolumeFollowing::max_modulus_growth)
  double effective_stress = 0.0;     ///< mean of Eq. 5.6 (Pa)
  long steps = 0;
  bool converged = false;
};

struct UndrainedCompressionResult {
  std::size_t n_particles = 0;
  double time_step_solid = 0.0;           ///< s, during the drained increment
  double time_step_water = 0.0;           ///< s, with the water elements on
  double seated_porosity = 0.0;           ///< n0 (Eq. 4.68-4.74)
  double skeleton_compressibility = 0.0;  ///< C_s (1/Pa), Eq. 4.50
  double skempton_b = 0.0;                ///< Eq. 4.52
  double calibration_pressure = 0.0;      ///< Pa, pore pressure of the drained void change
  double calibrated_modulus = 0.0;        ///< E_w (Pa)
  std::vector<UndrainedStep> steps;
  /// Largest |u - B dsigma| / (B dsigma) and |u - eps_v/(n0 C_w)| / (eps_v/(n0 C_w)).
  double error_against_stress = 0.0;
  double error_against_strain = 0.0;
  bool converged = true;  ///< every stage reached equilibrium
  /// The stages that ended at their step limit, each with its steps, its unbalanced-force ratio
  /// and the loading stress against its target ("drained increment: 400000 steps, ...").
  std::vector<std::string> unconverged_stages;
};

/// Runs the test; `progress(stage, fraction)` is told after each stage when given.
UndrainedCompressionResult run_undrained_compression(
    const UndrainedCompressionParameters& parameters,
    const std::function<void(const std::string&, double)>& progress = {});

}  // namespace sandbridge::bridge::sdp
