#pragma once
// Oedometer consolidation with water elements (thesis 4.3.3.1, Tables 4.4-4.5): a simple cubic
// ("loose") packing between fixed lateral walls, loaded through the top wall, drained at the
// top and closed at the bottom. The dissipation is driven by prescribed targets, the thesis's
// analytic-driven verification: at each time the pore pressure of every layer is set to the
// layer mean of the Terzaghi series (Eq. 4.63) by reducing the water stiffness of its particles
// (Eq. 4.46), the top wall keeps the total stress, and the DEM answers with the layer pore
// pressures it carries (Eq. 5.2) and the settlement of the top wall, compared with Eq. 4.63 and
// Eq. 4.65-4.67.
//
// With `dissipation targets = darcy grid` the targets come from the SPF Darcy grid instead
// (Eq. 3.10): a column of blocks over the sample (radial faces and base closed, top drained)
// starts from the DEM's layer pore pressures after the undrained load; each grid step gives
// the layer targets beta = p_grid / p_layer(0), the DEM meets them (Eq. 4.46-4.49), and the
// measured volume change of each layer is the grid's d(phi)/dt source (the coupled scheme).
// The coupling is solved with a fixed-stress split: the grid carries a stabilising storage
// m_v (the drained increment's) and the source (d(phi)_DEM - m_v dp_grid) / dt; each step is
// repeated until the grid's layer pressures stop changing, and then the m_v terms cancel and
// the grid sees only the DEM's own volume change (without the split the lagged source of a
// grid whose own storage n C_w is 200 times smaller than m_v diverges).
//
// In a simple cubic lattice under one-dimensional compression only the vertical contacts carry
// force, so the pore pressure is read as the vertical water stress u_(m)zz (Eq. 5.2 along z); the
// mean of Eq. 5.1 would be a third of it. The water stiffness is calibrated on that component.
// The irregular packing (4.3.3.2, Tables 4.6-4.7: equal spheres grown by radius expansion in
// the box to a target porosity, then seated) transmits force along every axis, and its pore
// pressure is the mean of Eq. 5.1 (Eq. 4.26), on which the water stiffness is then calibrated.
// Its porosity is measured by Eq. 4.68-4.74; a seated porosity away from the target is
// reported, not forced.
//
// Checkpoints: with OedometerCheckpoints the run offers its state after the preparation (seated
// sample, drained increment, calibration, undrained load) and after each completed time factor:
// the DEM engine (section "dem") and the section "oedometer" (the results so far, the walls'
// reference heights, each particle's drainage layer, the layer betas, the water elements). A run
// restored from them continues at the next time factor as the uninterrupted one. The Darcy-grid
// targets carry the grid and the fixed-stress corrections between time factors as well; they
// are not checkpointed (run_oedometer refuses the combination, naming the parameter).

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "dem/core/checkpointable.h"
#include "dem/core/parameters.h"
#include "dem/packing/equilibrium_parameters.h"

namespace sandbridge::bridge::sdp {

struct OedometerParameters {
  static void declare_parameters(dem::ParameterSchema& schema);
  void parse_parameters(const dem::ParameterValues& values);

  /// "simple cubic" (the loose packing, Tables 4.4-4.5) or "irregular" (random spheres
  /// compacted by servo walls, the dense packing of Tables 4.6-4.7).
  std::string packing = "simple cubic";
  double box_length = 0.075;          ///< irregular: x and y of the box (m), Table 4.6
  double box_height = 0.015;          ///< irregular: z of the box (m), Table 4.6
  double target_porosity = 0.389;     ///< irregular: of the radius expansion (Table 4.6)
  double porosity_tolerance = 0.01;   ///< irregular: seated porosity against the target
  double preparation_friction = 0.0;  ///< irregular: while the spheres grow
  double seating_friction = 0.5;      ///< irregular: while the grown sample is seated
  long seed = 1;                      ///< irregular: seed of the placement
  int nx = 25, ny = 25;               ///< spheres across (Table 4.4: 75 mm / 3 mm)
  int n_layers = 5;                   ///< drainage layers (Fig. 4.26)
  int spheres_per_layer = 1;          ///< spheres in the height of one layer (Table 4.4: 1)
  double radius = 1.5e-3;
  double density = 2650.0;
  double particle_stiffness = 1.4e5;       ///< N/m, Table 4.4
  double wall_stiffness = 7.0e5;           ///< N/m, 5 x particle (Table 4.4)
  double friction = 0.5;                   ///< during the test (Contact/friction)
  bool vector_pair_loop = true;            ///< dry contacts eight at a time (Contact/pair loop)
  double water_compressibility = 4.6e-10;  ///< C_w (1/Pa), Fluid/compressibility (Table 4.4)
  double seating_stress = 1.0e4;           ///< Pa, isotropic seating load
  double load_increment = 1.0e5;           ///< Pa, vertical, undrained
  double conductivity = 1.0e-10;           ///< m/s, Table 4.5
  double water_unit_weight = 9810.0;       ///< N/m^3
  std::vector<double> time_factors{0.005, 0.02, 0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 1.0, 1.5};
  /// "direct": beta = target in Eq. 4.46 for every particle of a layer (the thesis's loose
  /// packing); "iterated": beta of each layer corrected until the layer's DEM pressure meets its
  /// target within the tolerance of Eq. 4.49 (the contacts between two layers mix their betas).
  std::string dissipation = "iterated";
  /// "terzaghi": layer targets from the series Eq. 4.63; "darcy grid": from the SPF Darcy grid
  /// coupled to the DEM's layer volume change.
  std::string targets = "terzaghi";
  int grid_blocks_per_layer = 4;       ///< grid blocks in the height of one drainage layer
  int grid_steps_per_interval = 4;     ///< implicit Euler steps between two time factors
  int coupling_iterations = 10;        ///< fixed-stress passes per grid step, at most
  double coupling_tolerance = 1.0e-3;  ///< change of the grid's layer pressures / u_i
  double viscosity = 1.0e-3;           ///< Pa s, Fluid/viscosity; the grid's k / mu is K / gamma_w
  double target_tolerance = 0.005;     ///< Eq. 4.49
  int max_target_iterations = 40;
  /// Tolerances and step limit of every DEM equilibrium ("Equilibrium"; the servo speed is the
  /// walls' own). Built in code the rig keeps its tighter thesis values.
  dem::EquilibriumParameters equilibrium{1.0e-4, 1.0e-3, 400000, 1.0};
};

struct OedometerState {
  double time_factor = 0.0;                  ///< T_v
  double time = 0.0;                         ///< s, from T_v = c_v t / d^2
  std::vector<double> layer_pressure_ratio;  ///< DEM u_layer / u_layer(0), bottom layer first
  std::vector<double> layer_target;          ///< Eq. 4.63 layer mean, bottom layer first
  /// Darcy grid: the grid's layer mean pressure / u_layer(0), the DEM's target (else empty).
  std::vector<double> layer_grid;
  /// Sample means of the water stress components u_(m)xx, yy, zz (Eq. 5.2), Pa.
  std::array<double, 3> water_stress{};
  double settlement = 0.0;        ///< m, top wall since dissipation began
  double settlement_exact = 0.0;  ///< m, Eq. 4.65-4.67
  long steps = 0;
  int iterations = 0;  ///< DEM equilibria to meet the targets (Darcy grid: since the last time)
  int coupling_passes = 0;  ///< Darcy grid: fixed-stress passes since the last time
  /// Darcy grid: every step since the last time met the coupling tolerance.
  bool coupled = true;
  bool converged = false;  ///< every DEM equilibrium since the last time converged
  /// Every layer met its target within Eq. 4.49 (or sat at beta = 1 below it, the bound of
  /// Eq. 4.46) before the target iterations ran out, in every DEM solve since the last time.
  bool targets_met = true;
};

struct OedometerResult {
  std::size_t n_particles = 0;
  double expansion_porosity = 0.0;  ///< irregular: after the radius expansion, each point once
  double expansion_stress = 0.0;    ///< irregular: mean wall stress after the expansion (Pa)
  double seated_porosity = 0.0;     ///< Eq. 4.68-4.74
  /// Irregular: empty when the seated porosity is within the tolerance of the target, else what
  /// was reached.
  std::string porosity_message;
  double height = 0.0;                       ///< m, at the start of dissipation (drainage path)
  double undrained_settlement = 0.0;         ///< m, top wall during the undrained load
  double drained_settlement = 0.0;           ///< m, top wall during the drained increment
  double volume_compressibility = 0.0;       ///< m_v (1/Pa), Eq. 4.60, drained increment
  double skempton_b = 0.0;                   ///< 1 / (1 + n0 C_w / m_v)
  double initial_pore_pressure = 0.0;        ///< u_i of the DEM after undrained loading (Pa)
  double initial_pore_pressure_exact = 0.0;  ///< B dsigma (Pa)
  double consolidation_coefficient = 0.0;    ///< c_v (m^2/s), Eq. 4.64
  double final_settlement = 0.0;             ///< m_v u_i H (m), Eq. 4.65
  double calibrated_modulus = 0.0;           ///< E_w (Pa)
  /// Pore pressure of the seated sample's void change under the undrained load (Eq. 4.58-4.59,
  /// Pa), reported beside the water elements' u_i.
  double undrained_void_pressure = 0.0;
  std::vector<OedometerState> states;
  std::vector<double> initial_layer_pressure;    ///< u_layer(0) after undrained loading (Pa)
  std::array<double, 3> initial_water_stress{};  ///< u_(m)xx, yy, zz after undrained loading (Pa)
  /// Largest |u_layer/u_layer(0) - target| over layers and times (each layer's pressure over its
  /// own initial pressure, as the thesis's Fig. 4.28 and 4.33), and |s - s_exact| / final
  /// settlement.
  double pressure_error = 0.0;
  double settlement_error = 0.0;
  /// Darcy grid: |water out through the top - (void volume change of the DEM + water
  /// compression in the grid)| over the water out, at the last time (the coupled balance).
  double volume_balance_error = 0.0;
  bool converged = true;
};

/// Where the run may be saved and what it continues from. `save(preparation, dem_steps, time,
/// sections)` is called after the preparation (preparation = true) and after each completed time
/// factor; `restore(sections)`, when given, fills the same sections (the DEM engine first) from a
/// checkpoint instead of preparing, and the run continues at the next time factor.
struct OedometerCheckpoints {
  std::function<void(bool, long, double, const std::vector<const dem::Checkpointable*>&)> save;
  std::function<void(const std::vector<dem::Checkpointable*>&)> restore;
  bool enabled() const { return save || restore; }
};

/// Throws InputError naming `Oedometer/dissipation targets` when checkpoints are asked of the
/// Darcy-grid targets.
void check_oedometer_checkpoints(const OedometerParameters& parameters);

OedometerResult run_oedometer(const OedometerParameters& parameters,
                              const std::function<void(const std::string&, double)>& progress = {},
                              const OedometerCheckpoints& checkpoints = {});

}  // namespace sandbridge::bridge::sdp
