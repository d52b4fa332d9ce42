#include "dem/sdp/oedometer.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "dem/core/simulation.h"
#include "dem/packing/box_sample.h"
#include "dem/sdp/cubic_lattice.h"
#include "dem/sdp/sample_volume.h"
#include "dem/sdp/terzaghi.h"
#include "dem/sdp/water_element.h"
#include "dem/sdp/water_elements.h"

namespace sandbridge::dem::sdp {

namespace {

std::vector<double> parse_time_factors(const std::string& path, const std::string& text) {
  std::vector<double> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    std::size_t used = 0;
    double t = 0.0;
    try {
      t = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 ||
        item.find_first_not_of(" \t", item.find_first_not_of(" \t") + used) != std::string::npos)
      throw InputError(path, text, "a comma-separated list of time factors T_v >= 0");
    if (!(t > 0.0) || (!out.empty() && !(t > out.back())))
      throw InputError(path, text, "time factors > 0, increasing");
    out.push_back(t);
  }
  if (out.empty())
    throw InputError(path, text, "at least one time factor");
  return out;
}

/// Cycles with the top wall under servo at `target` and the other walls fixed until the top
/// stress is within the tolerance and the unbalanced-force ratio below its tolerance.
ConsolidationResult load_through_top(Simulation& sim, std::size_t first, double target,
                                     const OedometerParameters& q) {
  Wall& top = sim.walls()[first + 5];
  top.servo = true;
  top.target_stress = target;
  ConsolidationResult r;
  for (long s = 0; s < q.max_steps; s += 100) {
    sim.step(100);
    r.steps = s + 100;
    r.unbalanced_force_ratio = sim.unbalanced_force_ratio();
    if (std::abs(top.stress() - target) <= q.stress_tolerance * target &&
        r.unbalanced_force_ratio < q.unbalanced_force_tolerance) {
      r.converged = true;
      break;
    }
  }
  return r;
}

}  // namespace

void OedometerParameters::declare_parameters(ParameterSchema& s) {
  s.enter_subsection("Oedometer");
  s.declare_integer("spheres along x", 25, 1, 100000, "Simple cubic lattice: spheres along x.");
  s.declare_integer("spheres along y", 25, 1, 100000, "Simple cubic lattice: spheres along y.");
  s.declare_integer("layers", 5, 1, 100000,
                    "Drainage layers of the dissipation, each with its own target (Fig. 4.26).");
  s.declare_integer("spheres per layer", 1, 1, 100000,
                    "Spheres in the height of one drainage layer (1 as Fig. 4.26).");
  s.declare_real("radius", 1.5e-3, 1e-9, 1.0, "m", "Sphere radius (Table 4.4).");
  s.declare_real("density", 2650.0, 1.0, 1e5, "kg/m^3", "Grain density.");
  s.declare_real("particle stiffness", 1.4e5, 1.0, 1e15, "N/m",
                 "Normal stiffness k_s = 4 R E_c of one sphere (Table 4.4).");
  s.declare_real("wall stiffness", 7.0e5, 0.0, 1e15, "N/m",
                 "Wall normal stiffness (Table 4.4: 5 x the particle's); 0 is rigid.");
  s.declare_real("friction", 0.5, 0.0, 10.0, "1", "Particle friction.");
  s.declare_real("water compressibility", 4.6e-10, 0.0, 1e-3, "1/Pa",
                 "Compressibility C_w of the pore water (Table 4.4), > 0.");
  s.declare_real("seating stress", 1.0e4, 0.0, 1e10, "Pa", "Isotropic seating load.");
  s.declare_real("load increment", 1.0e5, 0.0, 1e10, "Pa",
                 "Vertical stress added undrained through the top wall.");
  s.declare_real("hydraulic conductivity", 1.0e-10, 0.0, 1.0, "m/s",
                 "Permeability k of Eq. 4.64 (Table 4.5).");
  s.declare_real("water unit weight", 9810.0, 0.0, 1e6, "N/m^3", "gamma_w of Eq. 4.64.");
  s.declare_text("time factors", "0.005, 0.02, 0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 1, 1.5",
                 "Time factors T_v = c_v t / d^2 at which the dissipated state is computed, "
                 "increasing.");
  s.declare_selection("dissipation", "iterated", {"iterated", "direct"},
                      "direct: each particle's water stiffness from Eq. 4.46 with beta = its "
                      "layer's target; iterated: each layer's beta corrected until its DEM pore "
                      "pressure meets the target (Eq. 4.48-4.49).");
  s.declare_real("target tolerance", 0.005, 0.0, 1.0, "1",
                 "Relative tolerance on each layer's pore pressure ratio (Eq. 4.49).");
  s.declare_integer("target iterations", 40, 1, 10000,
                    "Largest number of DEM equilibria per time to meet the layer targets.");
  s.declare_real("stress tolerance", 1.0e-3, 0.0, 1.0, "1",
                 "Relative distance of the top wall stress from its target at equilibrium.");
  s.declare_real("unbalanced force tolerance", 1.0e-4, 0.0, 1.0, "1",
                 "Mean unbalanced force over mean contact force at equilibrium.");
  s.declare_integer("max steps", 400000, 1, 1000000000, "DEM steps allowed per stage.");
  s.leave_subsection();
}

void OedometerParameters::parse_parameters(const ParameterValues& given) {
  ParameterValues v = given;
  v.enter_subsection("Oedometer");
  nx = static_cast<int>(v.get_integer("spheres along x"));
  ny = static_cast<int>(v.get_integer("spheres along y"));
  n_layers = static_cast<int>(v.get_integer("layers"));
  spheres_per_layer = static_cast<int>(v.get_integer("spheres per layer"));
  radius = v.get_real("radius");
  density = v.get_real("density");
  particle_stiffness = v.get_real("particle stiffness");
  wall_stiffness = v.get_real("wall stiffness");
  friction = v.get_real("friction");
  water_compressibility = v.get_real("water compressibility");
  seating_stress = v.get_real("seating stress");
  load_increment = v.get_real("load increment");
  conductivity = v.get_real("hydraulic conductivity");
  water_unit_weight = v.get_real("water unit weight");
  time_factors = parse_time_factors(v.full_path("time factors"), v.get_text("time factors"));
  dissipation = v.get_text("dissipation");
  target_tolerance = v.get_real("target tolerance");
  max_target_iterations = static_cast<int>(v.get_integer("target iterations"));
  stress_tolerance = v.get_real("stress tolerance");
  unbalanced_force_tolerance = v.get_real("unbalanced force tolerance");
  max_steps = v.get_integer("max steps");
  if (!(water_compressibility > 0.0))
    throw InputError(v.full_path("water compressibility"), format_number(water_compressibility),
                     "a compressibility > 0 (water at 20 C: 4.5e-10 1/Pa)");
  if (!(target_tolerance > 0.0))
    throw InputError(v.full_path("target tolerance"), format_number(target_tolerance), "> 0");
  if (!(seating_stress > 0.0))
    throw InputError(v.full_path("seating stress"), format_number(seating_stress),
                     "> 0 Pa (the lattice must be in contact before the lateral walls are fixed)");
  if (!(load_increment > 0.0))
    throw InputError(v.full_path("load increment"), format_number(load_increment), "> 0 Pa");
  if (!(conductivity > 0.0))
    throw InputError(v.full_path("hydraulic conductivity"), format_number(conductivity), "> 0 m/s");
  if (!(water_unit_weight > 0.0))
    throw InputError(v.full_path("water unit weight"), format_number(water_unit_weight),
                     "> 0 N/m^3");
  v.leave_subsection();
}

OedometerResult run_oedometer(const OedometerParameters& q,
                              const std::function<void(const std::string&, double)>& progress) {
  const auto report = [&](const std::string& stage, double fraction) {
    if (progress)
      progress(stage, fraction);
  };
  Simulation sim;
  sim.contact().contact_modulus = q.particle_stiffness / (4.0 * q.radius);  // Eq. 4.31
  sim.contact().friction = q.friction;
  CubicLattice lattice;
  lattice.nx = q.nx;
  lattice.ny = q.ny;
  lattice.nz = q.n_layers * q.spheres_per_layer;
  lattice.radius = q.radius;
  lattice.density = q.density;
  const std::size_t first = add_cubic_lattice_in_box(sim, lattice, q.wall_stiffness, 0.0);
  sim.setup();
  OedometerResult result;
  result.n_particles = sim.particles().size();

  // Seating under an isotropic load, then the lateral and bottom walls are fixed.
  const ConsolidationResult seat =
      consolidate_box(sim, first, {q.seating_stress, q.seating_stress, q.seating_stress},
                      q.stress_tolerance, q.unbalanced_force_tolerance, q.max_steps);
  result.converged = seat.converged;
  for (std::size_t k = 0; k < 6; ++k) {
    sim.walls()[first + k].servo = false;
    sim.walls()[first + k].velocity = Vec3{};
  }
  report("seated", 0.05);
  WaterElements water(sim);
  water.begin_undrained(0.0);
  const SampleVolumes seated = box_sample_volumes(sim, first);
  result.seated_porosity = seated.porosity();
  const double area =
      seated.total / (sim.walls()[first + 5].point.z - sim.walls()[first + 4].point.z);
  sim.walls()[first + 5].area = area;
  const double seated_stress = sim.walls()[first + 5].stress();
  const Simulation seated_state = sim;
  const double loaded = q.seating_stress + q.load_increment;

  // Drained increment: m_v (Eq. 4.60) and the water stiffness from the void change (Eq. 4.61).
  result.converged = load_through_top(sim, first, loaded, q).converged && result.converged;
  const SampleVolumes drained = box_sample_volumes(sim, first);
  result.volume_compressibility = (seated.total - drained.total) / seated.total /
                                  (sim.walls()[first + 5].stress() - seated_stress);
  result.skempton_b =
      skempton_b(result.seated_porosity, q.water_compressibility, result.volume_compressibility);
  result.calibrated_modulus = calibrate_virtual_modulus(
      water, pore_pressure_from_volumes(seated, drained, q.water_compressibility).linear,
      drained.porosity(), {0.0, 0.0, 1.0});
  report("drained increment", 0.15);

  // Undrained loading of the seated sample.
  sim = seated_state;
  sim.set_contact_extension(&water);
  water.begin_undrained(result.calibrated_modulus);
  result.converged = load_through_top(sim, first, loaded, q).converged && result.converged;
  const double z_bottom = sim.walls()[first + 4].point.z;
  const double z_top0 = sim.walls()[first + 5].point.z;
  result.height = z_top0 - z_bottom;
  const auto layer_of = [&](std::size_t i) {
    const int l = static_cast<int>((sim.particles().z[i] - z_bottom) / result.height * q.n_layers);
    return std::clamp(l, 0, q.n_layers - 1);
  };
  const auto layer_pressures = [&]() {
    const ParticleStresses s =
        measure_particle_stresses(sim, water, box_sample_volumes(sim, first).porosity());
    std::vector<double> sum(static_cast<std::size_t>(q.n_layers), 0.0), count(sum);
    double all = 0.0;
    for (std::size_t i = 0; i < sim.particles().size(); ++i) {
      sum[static_cast<std::size_t>(layer_of(i))] += s.water[i][2];  // Eq. 5.2 along z
      count[static_cast<std::size_t>(layer_of(i))] += 1.0;
      all += s.water[i][2];
    }
    for (std::size_t l = 0; l < sum.size(); ++l)
      sum[l] /= std::max(1.0, count[l]);
    sum.push_back(all / static_cast<double>(sim.particles().size()));  // sample mean last
    return sum;
  };
  const std::vector<double> initial = layer_pressures();
  result.initial_pore_pressure = initial.back();
  result.initial_layer_pressure.assign(initial.begin(), initial.end() - 1);
  result.initial_pore_pressure_exact =
      result.skempton_b * (sim.walls()[first + 5].stress() - seated_stress);
  result.consolidation_coefficient =
      consolidation_coefficient(q.conductivity, result.volume_compressibility, q.water_unit_weight);
  result.final_settlement = result.volume_compressibility * result.initial_pore_pressure_exact *
                            result.height;  // Eq. 4.65 with dsigma' = u_i
  report("undrained loading", 0.25);
  const auto layer_ratios = [&]() {
    const std::vector<double> u = layer_pressures();
    std::vector<double> r(static_cast<std::size_t>(q.n_layers));
    for (std::size_t l = 0; l < r.size(); ++l)
      r[l] = u[l] / result.initial_layer_pressure[l];
    return r;
  };

  // Dissipation with prescribed Terzaghi targets.
  water.begin_dissipation();
  const double d = result.height;  // drained at the top only
  std::vector<double> times{0.0};
  times.insert(times.end(), q.time_factors.begin(), q.time_factors.end());
  std::vector<double> layer_beta(static_cast<std::size_t>(q.n_layers), 1.0);
  for (std::size_t k = 0; k < times.size(); ++k) {
    OedometerState state;
    state.time_factor = times[k];
    state.time = times[k] * d * d / result.consolidation_coefficient;
    for (int l = 0; l < q.n_layers; ++l) {
      const double top = static_cast<double>(q.n_layers - 1 - l) / q.n_layers;
      const double bottom = static_cast<double>(q.n_layers - l) / q.n_layers;
      state.layer_target.push_back(
          std::clamp(terzaghi_layer_pressure_ratio(top, bottom, times[k]), 0.0, 1.0));
    }
    state.converged = true;
    if (k > 0) {
      // First trial beta = target (Eq. 4.48); "iterated" then rescales each layer's beta by
      // target / DEM ratio until Eq. 4.49 holds in every layer (the DEM ratio is close to
      // proportional to the layer's own beta; its neighbours' betas enter through the shared
      // contacts).
      for (std::size_t l = 0; l < layer_beta.size(); ++l)
        layer_beta[l] = state.layer_target[l];
      const int max_iterations = q.dissipation == "iterated" ? q.max_target_iterations : 1;
      for (int it = 1; it <= max_iterations; ++it) {
        std::vector<double> beta(sim.particles().size());
        for (std::size_t i = 0; i < beta.size(); ++i)
          beta[i] = layer_beta[static_cast<std::size_t>(layer_of(i))];
        water.set_dissipation(beta);  // Eq. 4.46
        const ConsolidationResult r = load_through_top(sim, first, loaded, q);
        state.steps += r.steps;
        state.iterations = it;
        state.converged = state.converged && r.converged;
        if (it == max_iterations)
          break;
        const std::vector<double> ratio = layer_ratios();
        bool met = true;
        for (std::size_t l = 0; l < layer_beta.size(); ++l) {
          const double target = state.layer_target[l];
          if (std::abs(ratio[l] - target) <= q.target_tolerance * target)
            continue;
          met = false;
          if (ratio[l] > 0.0)
            layer_beta[l] = std::clamp(layer_beta[l] * target / ratio[l], 0.0, 1.0);
        }
        if (met)
          break;
      }
      result.converged = result.converged && state.converged;
    }
    state.layer_pressure_ratio = layer_ratios();
    for (std::size_t l = 0; l < layer_beta.size(); ++l)
      result.pressure_error = std::max(
          result.pressure_error, std::abs(state.layer_pressure_ratio[l] - state.layer_target[l]));
    state.settlement = z_top0 - sim.walls()[first + 5].point.z;
    state.settlement_exact =
        result.final_settlement * terzaghi_average_consolidation(times[k]);  // Eq. 4.66
    result.settlement_error =
        std::max(result.settlement_error,
                 std::abs(state.settlement - state.settlement_exact) / result.final_settlement);
    result.states.push_back(state);
    report("T_v = " + format_number(times[k]),
           0.25 + 0.75 * static_cast<double>(k + 1) / static_cast<double>(times.size()));
  }
  return result;
}

}  // namespace sandbridge::dem::sdp
