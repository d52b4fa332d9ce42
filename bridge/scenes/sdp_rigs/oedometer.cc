#include "bridge/scenes/sdp_rigs/oedometer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <sstream>

#include "dem/contact/contact_law.h"
#include "dem/core/fluid.h"
#include "dem/core/simulation.h"
#include "dem/packing/box_sample.h"
#include "dem/packing/radius_expansion.h"
#include "dem/packing/size_distribution.h"
#include "dem/sdp/cubic_lattice.h"
#include "dem/sdp/sample_volume.h"
#include "dem/sdp/terzaghi.h"
#include "dem/sdp/water_element.h"
#include "dem/sdp/water_elements.h"
#include "dem/spf/darcy_flow.h"

namespace sandbridge::bridge::sdp {

using namespace dem;       // the engine, walls, packings, measurements
using namespace dem::sdp;  // water elements, sample volumes, lattice, Terzaghi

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

/// Table 4.6's dense sample: equal spheres grown in the box to the target porosity by radius
/// expansion (without friction unless `preparation friction` says otherwise).
PackingResult grow_irregular_sample(Simulation& sim, const OedometerParameters& q) {
  RadiusExpansionParameters p;
  p.vessel.shape = VesselShape::box;
  p.vessel.lower = {0.0, 0.0, 0.0};
  p.vessel.upper = {q.box_length, q.box_length, q.box_height};
  p.sizes = SizeDistribution::uniform(q.radius, q.radius);
  p.density = q.density;
  p.target_porosity = q.target_porosity;
  p.seed = static_cast<std::uint64_t>(q.seed);
  p.friction = q.preparation_friction;
  p.wall_stiffness = q.wall_stiffness;
  return pack_by_radius_expansion(sim, p);
}

/// Empty when the seated porosity (Eq. 4.68-4.74) is within the tolerance of the target, else
/// what was reached: the spheres rearrange during seating, and a box a few diameters high is
/// looser near its walls than the bulk.
std::string porosity_check(const OedometerParameters& q, double seated_porosity) {
  if (std::abs(seated_porosity - q.target_porosity) <= q.porosity_tolerance)
    return {};
  return "Oedometer/target porosity " + format_number(q.target_porosity) +
         " not reached: the seated sample has porosity " + format_number(seated_porosity) +
         " (Eq. 4.68-4.74, tolerance " + format_number(q.porosity_tolerance) + ")";
}

/// Cycles with the top wall under servo at `target` and the other walls fixed until the top
/// stress is within the tolerance and the unbalanced-force ratio below its tolerance.
ConsolidationResult load_through_top(Simulation& sim, std::size_t first, double target,
                                     const OedometerParameters& q) {
  Wall& top = sim.walls()[first + 5];
  top.servo = true;
  top.target_stress = target;
  ConsolidationResult r;
  for (long s = 0; s < q.equilibrium.max_steps; s += 100) {
    sim.step(100);
    r.steps = s + 100;
    r.unbalanced_force_ratio = sim.unbalanced_force_ratio();
    if (std::abs(top.stress() - target) <= q.equilibrium.stress_tolerance * target &&
        r.unbalanced_force_ratio < q.equilibrium.unbalanced_force_tolerance) {
      r.converged = true;
      break;
    }
  }
  return r;
}

/// One layer's beta in the bisection of Eq. 4.48: [left, right] brackets the beta whose DEM
/// pressure ratio meets the target (the ratio grows with beta), 0 and 1 at first.
struct BetaBracket {
  double left = 0.0;
  double right = 1.0;
  double last_beta = -1.0;  ///< the previous trial and its ratio, for the secant
  double last_ratio = 0.0;

  /// Narrows the bracket with the ratio found at `beta` and returns the next trial: the secant
  /// through this trial and the previous one (the first time: beta rescaled by target / ratio, a
  /// secant through the origin) when it falls inside the bracket, else the midpoint (Eq. 4.48).
  /// The rescaling alone assumes the ratio proportional to the layer's own beta; a skeleton that
  /// rearranges under the load its water sheds is steeper than that, and the rescaled beta
  /// then overshoots: it oscillates about the target, and from about twice as steep on never
  /// meets it. The ends of the bracket go stale when the neighbours' betas change (the contacts
  /// between two layers mix their water stiffnesses) or the skeleton creeps: a bracket that the
  /// new ratio contradicts, or that is narrower than `min_width` while the secant points out of
  /// it, is reopened on that side. A trial within `min_width` of 1 is 1.
  double next(double beta, double ratio, double target, double min_width) {
    if (ratio < target) {
      left = beta;
      if (right <= left)
        right = 1.0;
    } else {
      right = beta;
      if (left >= right)
        left = 0.0;
    }
    double trial = ratio > 0.0 ? beta * target / ratio : -1.0;
    // A secant that falls with beta is the neighbours' doing, not this layer's: rescale then.
    if (last_beta >= 0.0 && beta != last_beta) {
      const double slope = (ratio - last_ratio) / (beta - last_beta);
      if (slope > 0.0)
        trial = beta + (target - ratio) / slope;
    }
    last_beta = beta;
    last_ratio = ratio;
    if (right - left < min_width && trial >= 0.0 && trial <= 1.0) {
      if (trial <= left)
        left = 0.0;
      if (trial >= right)
        right = 1.0;
    }
    const double next = trial > left && trial < right ? trial : 0.5 * (left + right);
    // Halving towards beta = 1 never reaches it; a target that only beta > 1 would meet
    // (outside Eq. 4.46) is recognised at the bound.
    return 1.0 - next < min_width ? 1.0 : next;
  }
};

/// The Darcy column's nodes and blocks grouped by drainage layer, `per_layer` blocks in z each.
struct LayeredColumn {
  const spf::CylindricalGrid& grid;
  std::size_t per_layer;

  std::size_t layer_of_block(std::size_t b) const { return grid.block_ijk(b)[2] / per_layer; }

  /// Nodal pressures from layer pressures: a layer's own inside it, the mean of the two on an
  /// interface; the base and the top take their layer's.
  std::vector<double> layered_pressure(const std::vector<double>& layer) const {
    std::vector<double> p(grid.n_nodes());
    for (std::size_t n = 0; n < p.size(); ++n) {
      const std::size_t k = grid.node_ijk(n)[2];
      const std::size_t below = k == 0 ? 0 : (k - 1) / per_layer;
      const std::size_t above = std::min(k / per_layer, layer.size() - 1);
      p[n] = 0.5 * (layer[below] + layer[above]);
    }
    return p;
  }

  /// Layer means of the nodal profile, linear in z between node levels (the trapezoidal rule,
  /// the same weights as the grid's vertex-centred storage).
  std::vector<double> layer_means(const std::vector<double>& nodal) const {
    std::vector<double> level(grid.n_z() + 1, 0.0);
    const double per_level = static_cast<double>(grid.n_theta() * (grid.n_r() + 1));
    for (std::size_t n = 0; n < nodal.size(); ++n)
      level[grid.node_ijk(n)[2]] += nodal[n] / per_level;
    std::vector<double> mean(grid.n_z() / per_layer, 0.0);
    for (std::size_t k = 0; k < grid.n_z(); ++k)
      mean[k / per_layer] += 0.5 * (level[k] + level[k + 1]) / static_cast<double>(per_layer);
    return mean;
  }
};

// Fields of an OedometerState in the checkpoint, the layer arrays after them.
constexpr std::size_t kStateScalars = 13;

std::vector<double> result_scalars(const OedometerResult& r) {
  return {static_cast<double>(r.n_particles),
          r.expansion_porosity,
          r.expansion_stress,
          r.seated_porosity,
          r.height,
          r.undrained_settlement,
          r.drained_settlement,
          r.volume_compressibility,
          r.skempton_b,
          r.initial_pore_pressure,
          r.initial_pore_pressure_exact,
          r.consolidation_coefficient,
          r.final_settlement,
          r.calibrated_modulus,
          r.initial_water_stress[0],
          r.initial_water_stress[1],
          r.initial_water_stress[2],
          r.pressure_error,
          r.settlement_error,
          r.volume_balance_error,
          r.converged ? 1.0 : 0.0,
          r.undrained_void_pressure};
}

void set_result_scalars(OedometerResult& r, const std::vector<double>& v) {
  r.n_particles = static_cast<std::size_t>(v[0]);
  r.expansion_porosity = v[1];
  r.expansion_stress = v[2];
  r.seated_porosity = v[3];
  r.height = v[4];
  r.undrained_settlement = v[5];
  r.drained_settlement = v[6];
  r.volume_compressibility = v[7];
  r.skempton_b = v[8];
  r.initial_pore_pressure = v[9];
  r.initial_pore_pressure_exact = v[10];
  r.consolidation_coefficient = v[11];
  r.final_settlement = v[12];
  r.calibrated_modulus = v[13];
  r.initial_water_stress = {v[14], v[15], v[16]};
  r.pressure_error = v[17];
  r.settlement_error = v[18];
  r.volume_balance_error = v[19];
  r.converged = v[20] != 0.0;
  r.undrained_void_pressure = v[21];
}

/// The run between two time factors, apart from the DEM engine (the section "oedometer"): the
/// results so far, the wall indices and reference heights, each particle's drainage layer, the
/// layer betas and, as a subsection, the water elements.
struct OedometerLoop final : Checkpointable {
  OedometerLoop(Simulation& simulation, OedometerResult& r, int layers)
      : sim(simulation), result(r), n_layers(layers) {}

  Simulation& sim;
  OedometerResult& result;
  int n_layers;
  std::unique_ptr<WaterElements> water;
  std::size_t first = 0;  ///< the box's first wall
  double area = 0.0;      ///< m^2, the sample's cross-section
  double z_bottom = 0.0, z_top0 = 0.0;
  std::vector<int> layer_by_id;
  std::vector<double> layer_beta;

  std::string checkpoint_section() const override { return "oedometer"; }

  void save_checkpoint(SectionWriter& out) const override {
    out.write_integer("layers", n_layers);
    out.write_reals("result", result_scalars(result));
    out.write_text("porosity message", result.porosity_message);
    out.write_reals("initial layer pressure", result.initial_layer_pressure);
    std::vector<double> states;
    for (const OedometerState& st : result.states) {
      states.insert(
          states.end(),
          {st.time_factor, st.time, st.water_stress[0], st.water_stress[1], st.water_stress[2],
           st.settlement, st.settlement_exact, static_cast<double>(st.steps),
           static_cast<double>(st.iterations), static_cast<double>(st.coupling_passes),
           st.coupled ? 1.0 : 0.0, st.converged ? 1.0 : 0.0, st.targets_met ? 1.0 : 0.0});
      states.insert(states.end(), st.layer_pressure_ratio.begin(), st.layer_pressure_ratio.end());
      states.insert(states.end(), st.layer_target.begin(), st.layer_target.end());
    }
    out.write_integer("states", static_cast<std::int64_t>(result.states.size()));
    out.write_reals("state values", states);
    out.write_integers("walls", {static_cast<std::int64_t>(first)});
    out.write_reals("geometry", {area, z_bottom, z_top0});
    out.write_integers("layer by id",
                       std::vector<std::int64_t>(layer_by_id.begin(), layer_by_id.end()));
    out.write_reals("layer beta", layer_beta);
    water->save_checkpoint(*out.subsection(water->checkpoint_section()));
  }

  /// Needs the Simulation restored first (the water elements attach to its particles).
  void load_checkpoint(const SectionReader& in) override {
    const auto layers = in.read_integer("layers");
    if (layers != n_layers)
      throw CheckpointError(in.where() + ": the checkpoint's sample has " + std::to_string(layers) +
                            " drainage layers, this case's " + std::to_string(n_layers) +
                            " (Oedometer/layers)");
    const auto n = static_cast<std::size_t>(n_layers);
    set_result_scalars(result, in.read_reals("result", result_scalars(result).size()));
    result.porosity_message = in.read_text("porosity message");
    result.initial_layer_pressure = in.read_reals("initial layer pressure", n);
    const auto n_states = static_cast<std::size_t>(in.read_integer("states"));
    const std::size_t stride = kStateScalars + 2 * n;
    const std::vector<double> v = in.read_reals("state values", n_states * stride);
    result.states.clear();
    for (std::size_t k = 0; k < n_states; ++k) {
      const double* x = v.data() + k * stride;
      OedometerState st;
      st.time_factor = x[0];
      st.time = x[1];
      st.water_stress = {x[2], x[3], x[4]};
      st.settlement = x[5];
      st.settlement_exact = x[6];
      st.steps = static_cast<long>(x[7]);
      st.iterations = static_cast<int>(x[8]);
      st.coupling_passes = static_cast<int>(x[9]);
      st.coupled = x[10] != 0.0;
      st.converged = x[11] != 0.0;
      st.targets_met = x[12] != 0.0;
      st.layer_pressure_ratio.assign(x + kStateScalars, x + kStateScalars + n);
      st.layer_target.assign(x + kStateScalars + n, x + stride);
      result.states.push_back(st);
    }
    first = static_cast<std::size_t>(in.read_integers("walls", 1)[0]);
    const std::vector<double> g = in.read_reals("geometry", 3);
    area = g[0];
    z_bottom = g[1];
    z_top0 = g[2];
    const auto ids = in.read_integers("layer by id");
    layer_by_id.assign(ids.begin(), ids.end());
    layer_beta = in.read_reals("layer beta", n);
    water = std::make_unique<WaterElements>(sim);
    water->load_checkpoint(*in.subsection(water->checkpoint_section()));
    if (first + 6 > sim.walls().size())
      throw CheckpointError(in.where() + ": the box's walls from " + std::to_string(first) +
                            " do not fit the restored DEM's " + std::to_string(sim.walls().size()) +
                            " walls");
    for (std::size_t i = 0; i < sim.particles().size(); ++i)
      if (sim.particles().id[i] >= layer_by_id.size())
        throw CheckpointError(in.where() + "/layer by id has no layer for particle id " +
                              std::to_string(sim.particles().id[i]));
  }
};

/// The sample up to the start of dissipation: built (lattice or grown), seated, the drained
/// increment (m_v, Eq. 4.60, and the water stiffness, Eq. 4.61), then the undrained load of the
/// seated sample with the water elements; each particle's drainage layer.
void prepare_sample(Simulation& sim, const OedometerParameters& q,
                    const std::array<double, 3>& pressure_weights, OedometerLoop& loop,
                    const std::function<void(const std::string&, double)>& report) {
  sim.contact().contact_modulus = q.particle_stiffness / (4.0 * q.radius);  // Eq. 4.31
  const bool irregular = q.packing == "irregular";
  // The irregular sample grows with the preparation friction (pack_by_radius_expansion sets it
  // and restores the one set here) and is seated with the seating friction; the test runs with
  // `friction`. The grown sample is jammed far above the seating stress, so it swells while its
  // walls settle to the seating stress (0.39 -> 0.44 in a 21 x 21 x 15 mm box, either way).
  sim.set_friction(irregular ? q.seating_friction : q.friction);
  OedometerResult& result = loop.result;
  std::size_t first = 0;
  if (irregular) {
    const PackingResult packing = grow_irregular_sample(sim, q);
    first = packing.walls.first;
    result.expansion_porosity = packing.porosity;
    result.expansion_stress = packing.mean_wall_stress;
  } else {
    CubicLattice lattice;
    lattice.nx = q.nx;
    lattice.ny = q.ny;
    lattice.nz = q.n_layers * q.spheres_per_layer;
    lattice.radius = q.radius;
    lattice.density = q.density;
    first = add_cubic_lattice_in_box(sim, lattice, q.wall_stiffness, 0.0);
  }
  sim.setup();
  result.n_particles = sim.particles().size();

  // Seating under an isotropic load (the grown irregular sample to the thesis's 1 % unbalanced
  // force), then the lateral and bottom walls are fixed.
  const ConsolidationResult seat = consolidate_box(
      sim, first, {q.seating_stress, q.seating_stress, q.seating_stress},
      irregular ? std::max(0.01, q.equilibrium.stress_tolerance) : q.equilibrium.stress_tolerance,
      irregular ? std::max(0.01, q.equilibrium.unbalanced_force_tolerance)
                : q.equilibrium.unbalanced_force_tolerance,
      q.equilibrium.max_steps);
  result.converged = seat.converged;
  sim.set_friction(q.friction);
  for (std::size_t k = 0; k < 6; ++k) {
    sim.walls()[first + k].servo = false;
    sim.walls()[first + k].velocity = Vec3{};
  }
  report("seated", 0.05);
  loop.water = std::make_unique<WaterElements>(sim);
  WaterElements& water = *loop.water;
  water.begin_undrained(0.0);
  const SampleVolumes seated = box_sample_volumes(sim, first);
  result.seated_porosity = seated.porosity();
  if (irregular)
    result.porosity_message = porosity_check(q, result.seated_porosity);
  loop.area = seated.total / (sim.walls()[first + 5].point.z - sim.walls()[first + 4].point.z);
  sim.walls()[first + 5].area = loop.area;
  const double seated_stress = sim.walls()[first + 5].stress();
  const Simulation seated_state = sim;
  const double loaded = q.seating_stress + q.load_increment;
  loop.first = first;

  // Drained increment: m_v (Eq. 4.60) and the water stiffness from the void change (Eq. 4.61).
  result.converged = load_through_top(sim, first, loaded, q).converged && result.converged;
  const SampleVolumes drained = box_sample_volumes(sim, first);
  result.drained_settlement =
      seated_state.walls()[first + 5].point.z - sim.walls()[first + 5].point.z;
  result.volume_compressibility = (seated.total - drained.total) / seated.total /
                                  (sim.walls()[first + 5].stress() - seated_stress);
  result.skempton_b =
      skempton_b(result.seated_porosity, q.water_compressibility, result.volume_compressibility);
  result.calibrated_modulus = calibrate_virtual_modulus(
      water, pore_pressure_from_volumes(seated, drained, q.water_compressibility).linear,
      drained.porosity(), pressure_weights);
  report("drained increment", 0.15);

  // Undrained loading of the seated sample.
  sim = seated_state;
  sim.set_contact_extension(&water);
  water.begin_undrained(result.calibrated_modulus);
  result.converged = load_through_top(sim, first, loaded, q).converged && result.converged;
  result.undrained_void_pressure =
      pore_pressure_from_volumes(seated, box_sample_volumes(sim, first), q.water_compressibility)
          .linear;
  const double z_bottom = loop.z_bottom = sim.walls()[first + 4].point.z;
  const double z_top0 = loop.z_top0 = sim.walls()[first + 5].point.z;
  result.undrained_settlement = seated_state.walls()[first + 5].point.z - z_top0;
  result.height = z_top0 - z_bottom;
  // Each particle keeps the drainage layer its centre is in after the undrained load (Fig. 4.26,
  // 4.32): by stable id, since the engine renumbers particles spatially.
  std::vector<int>& layer_by_id = loop.layer_by_id;
  for (std::size_t i = 0; i < sim.particles().size(); ++i) {
    const std::size_t id = sim.particles().id[i];
    const int l = static_cast<int>((sim.particles().z[i] - z_bottom) / result.height * q.n_layers);
    layer_by_id.resize(std::max(layer_by_id.size(), id + 1), 0);
    layer_by_id[id] = std::clamp(l, 0, q.n_layers - 1);
  }
  result.initial_pore_pressure_exact =
      result.skempton_b * (sim.walls()[first + 5].stress() - seated_stress);
}

}  // namespace

void check_oedometer_checkpoints(const OedometerParameters& q) {
  if (q.targets == "darcy grid")
    throw InputError("Oedometer/dissipation targets", q.targets,
                     "terzaghi when checkpoints are on (the Darcy grid's state between time "
                     "factors is not checkpointed; set Checkpoint/interval steps and interval "
                     "seconds to 0 to run it)");
}

void OedometerParameters::declare_parameters(ParameterSchema& s) {
  s.enter_subsection("Oedometer");
  s.declare_selection("packing", "simple cubic", {"simple cubic", "irregular"},
                      "simple cubic: the loose lattice of Tables 4.4-4.5; irregular: equal "
                      "spheres grown by radius expansion in a box to the target porosity and "
                      "seated isotropically, the dense packing of Tables 4.6-4.7.");
  s.declare_real("box length", 0.075, 1e-6, 100.0, "m",
                 "Irregular packing: x and y side of the box the spheres are grown in (Table 4.6: "
                 "75 mm).");
  s.declare_real("box height", 0.015, 1e-6, 100.0, "m",
                 "Irregular packing: z side of that box (Table 4.6: 15 mm).");
  s.declare_real("target porosity", 0.389, 0.2, 0.95, "1",
                 "Irregular packing: porosity the radius expansion fills the box to; the number "
                 "of spheres follows from it (Table 4.6: 0.389).");
  s.declare_real("porosity tolerance", 0.01, 0.0, 1.0, "1",
                 "Irregular packing: largest distance of the seated porosity (Eq. 4.68-4.74) from "
                 "the target porosity before the run reports the target as not reached.");
  s.declare_real("preparation friction", 0.0, 0.0, 10.0, "1",
                 "Irregular packing: particle friction while the spheres are grown by radius "
                 "expansion (see `seating friction`).");
  s.declare_real("seating friction", 0.5, 0.0, 10.0, "1",
                 "Irregular packing: particle friction while the grown sample is seated; the "
                 "test then uses Contact/friction.");
  s.declare_integer("seed", 1, 0, 2147483647, "Irregular packing: seed of the placement.");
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
  s.declare_selection(
      "dissipation targets", "terzaghi", {"terzaghi", "darcy grid"},
      "terzaghi: each layer's target is the layer mean of Eq. 4.63; darcy grid: the targets come "
      "from the SPF Darcy grid (Eq. 3.10, closed base and sides, drained top), which starts from "
      "the DEM's layer pore pressures and takes each layer's measured volume change as its "
      "d(phi)/dt source.");
  s.declare_integer("grid blocks per layer", 4, 1, 10000,
                    "Darcy grid: blocks in the height of one drainage layer.");
  s.declare_integer("grid steps per interval", 4, 1, 100000,
                    "Darcy grid: implicit Euler steps between two consecutive time factors "
                    "(the first interval starts at T_v = 0).");
  s.declare_integer("coupling iterations", 10, 1, 1000,
                    "Darcy grid: largest number of fixed-stress passes (grid step and DEM "
                    "equilibrium) per grid step.");
  s.declare_real("coupling tolerance", 1.0e-3, 0.0, 1.0, "1",
                 "Darcy grid: a step is converged when no layer's grid pressure changes by more "
                 "than this fraction of u_i between two passes.");
  s.declare_real("target tolerance", 0.005, 0.0, 1.0, "1",
                 "Relative tolerance on each layer's pore pressure ratio (Eq. 4.49).");
  s.declare_integer("target iterations", 40, 1, 10000,
                    "Largest number of DEM equilibria per time to meet the layer targets.");
  s.leave_subsection();
  // The test friction and the equilibrium controls have one home each, shared with the other
  // scenes.
  ContactParameters::declare_rig_subset(s);
  FluidParameters::declare_parameters(s);
  EquilibriumParameters::declare_parameters(s);
}

void OedometerParameters::parse_parameters(const ParameterValues& given) {
  ParameterValues v = given;
  v.enter_subsection("Oedometer");
  packing = v.get_text("packing");
  box_length = v.get_real("box length");
  box_height = v.get_real("box height");
  target_porosity = v.get_real("target porosity");
  porosity_tolerance = v.get_real("porosity tolerance");
  preparation_friction = v.get_real("preparation friction");
  seating_friction = v.get_real("seating friction");
  seed = v.get_integer("seed");
  nx = static_cast<int>(v.get_integer("spheres along x"));
  ny = static_cast<int>(v.get_integer("spheres along y"));
  n_layers = static_cast<int>(v.get_integer("layers"));
  spheres_per_layer = static_cast<int>(v.get_integer("spheres per layer"));
  radius = v.get_real("radius");
  density = v.get_real("density");
  particle_stiffness = v.get_real("particle stiffness");
  wall_stiffness = v.get_real("wall stiffness");
  seating_stress = v.get_real("seating stress");
  load_increment = v.get_real("load increment");
  conductivity = v.get_real("hydraulic conductivity");
  water_unit_weight = v.get_real("water unit weight");
  time_factors = parse_time_factors(v.full_path("time factors"), v.get_text("time factors"));
  dissipation = v.get_text("dissipation");
  targets = v.get_text("dissipation targets");
  grid_blocks_per_layer = static_cast<int>(v.get_integer("grid blocks per layer"));
  grid_steps_per_interval = static_cast<int>(v.get_integer("grid steps per interval"));
  coupling_iterations = static_cast<int>(v.get_integer("coupling iterations"));
  coupling_tolerance = v.get_real("coupling tolerance");
  target_tolerance = v.get_real("target tolerance");
  max_target_iterations = static_cast<int>(v.get_integer("target iterations"));
  friction = ContactParameters::parse_friction(given);
  vector_pair_loop = ContactParameters::parse_pair_loop(given);
  equilibrium.parse_parameters(given);
  FluidParameters fluid;
  fluid.parse_parameters(given);
  water_compressibility = fluid.compressibility;
  viscosity = fluid.viscosity;  // the grid's k = K mu / gamma_w: the flow follows K alone
  if (!(target_tolerance > 0.0))
    throw InputError(v.full_path("target tolerance"), format_number(target_tolerance), "> 0");
  if (!(seating_stress > 0.0))
    throw InputError(v.full_path("seating stress"), format_number(seating_stress),
                     "> 0 Pa (the lattice must be in contact before the lateral walls are fixed)");
  if (!(load_increment > 0.0))
    throw InputError(v.full_path("load increment"), format_number(load_increment), "> 0 Pa");
  if (!(conductivity > 0.0))
    throw InputError(v.full_path("hydraulic conductivity"), format_number(conductivity), "> 0 m/s");
  if (packing == "irregular" && !(2.0 * radius < box_length))
    throw InputError(v.full_path("box length"), format_number(box_length),
                     "longer than one sphere diameter " + format_number(2.0 * radius) + " m");
  if (packing == "irregular" && !(2.0 * radius * n_layers <= box_height))
    throw InputError(v.full_path("box height"), format_number(box_height),
                     "at least one sphere diameter per drainage layer: " +
                         std::to_string(n_layers) + " x " + format_number(2.0 * radius) + " m");
  if (!(water_unit_weight > 0.0))
    throw InputError(v.full_path("water unit weight"), format_number(water_unit_weight),
                     "> 0 N/m^3");
  v.leave_subsection();
}

OedometerResult run_oedometer(const OedometerParameters& q,
                              const std::function<void(const std::string&, double)>& progress,
                              const OedometerCheckpoints& checkpoints) {
  if (checkpoints.enabled())
    check_oedometer_checkpoints(q);
  const auto report = [&](const std::string& stage, double fraction) {
    if (progress)
      progress(stage, fraction);
  };
  Simulation sim;
  sim.set_batched_contacts(q.vector_pair_loop);
  OedometerResult result;
  OedometerLoop loop(sim, result, q.n_layers);
  const bool irregular = q.packing == "irregular";
  // Pore pressure: the vertical water stress in the lattice (only its vertical contacts carry
  // force), the mean of Eq. 5.1 in the irregular packing.
  const std::array<double, 3> pressure_weights =
      irregular ? std::array<double, 3>{1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0}
                : std::array<double, 3>{0.0, 0.0, 1.0};
  const double loaded = q.seating_stress + q.load_increment;
  const bool resumed = static_cast<bool>(checkpoints.restore);
  if (resumed)
    checkpoints.restore({&sim, &loop});
  else
    prepare_sample(sim, q, pressure_weights, loop, report);
  WaterElements& water = *loop.water;
  const std::size_t first = loop.first;
  const double area = loop.area;
  const double z_bottom = loop.z_bottom;
  const double z_top0 = loop.z_top0;
  const std::vector<int>& layer_by_id = loop.layer_by_id;
  const auto layer_of = [&](std::size_t i) { return layer_by_id[sim.particles().id[i]]; };
  // Layer means of the particle pore pressure (Eq. 5.1-5.2 with `weights` over the three water
  // stress components), the sample mean last.
  const auto layer_pressures = [&](const std::array<double, 3>& weights) {
    const ParticleStresses s =
        measure_particle_stresses(sim, water, box_sample_volumes(sim, first).porosity());
    std::vector<double> sum(static_cast<std::size_t>(q.n_layers), 0.0), count(sum);
    double all = 0.0;
    for (std::size_t i = 0; i < sim.particles().size(); ++i) {
      const double u =
          weights[0] * s.water[i][0] + weights[1] * s.water[i][1] + weights[2] * s.water[i][2];
      sum[static_cast<std::size_t>(layer_of(i))] += u;
      count[static_cast<std::size_t>(layer_of(i))] += 1.0;
      all += u;
    }
    for (std::size_t l = 0; l < sum.size(); ++l)
      sum[l] /= std::max(1.0, count[l]);
    sum.push_back(all / static_cast<double>(sim.particles().size()));
    return sum;
  };
  // The sample means of the three water stress components u_(m)ii (Eq. 5.2).
  const auto water_stress = [&]() {
    return average_stresses(
               measure_particle_stresses(sim, water, box_sample_volumes(sim, first).porosity()))
        .water_stress;
  };
  // Dissipation: the water stiffness of each layer is reduced (Eq. 4.46) until the layer's DEM
  // pore pressure meets its target, from Terzaghi or from the Darcy grid.
  const auto save = [&](bool preparation) {
    if (checkpoints.save)
      checkpoints.save(preparation, sim.n_steps(), sim.time(), {&sim, &loop});
  };
  if (!resumed) {
    const std::vector<double> initial = layer_pressures(pressure_weights);
    result.initial_pore_pressure = initial.back();
    result.initial_water_stress = water_stress();
    result.initial_layer_pressure.assign(initial.begin(), initial.end() - 1);
    result.consolidation_coefficient = consolidation_coefficient(
        q.conductivity, result.volume_compressibility, q.water_unit_weight);
    result.final_settlement = result.volume_compressibility * result.initial_pore_pressure_exact *
                              result.height;  // Eq. 4.65 with dsigma' = u_i
    water.begin_dissipation();
    loop.layer_beta.assign(static_cast<std::size_t>(q.n_layers), 1.0);
    save(true);
  }
  report("undrained loading", 0.25);
  const auto layer_ratios = [&]() {
    const std::vector<double> u = layer_pressures(pressure_weights);
    std::vector<double> r(static_cast<std::size_t>(q.n_layers));
    for (std::size_t l = 0; l < r.size(); ++l)
      r[l] = u[l] / result.initial_layer_pressure[l];
    return r;
  };

  const double d = result.height;  // drained at the top only
  std::vector<double> times{0.0};
  times.insert(times.end(), q.time_factors.begin(), q.time_factors.end());
  const auto terzaghi_targets = [&](double t_v) {
    std::vector<double> t;
    for (int l = 0; l < q.n_layers; ++l) {
      const double top = static_cast<double>(q.n_layers - 1 - l) / q.n_layers;
      const double bottom = static_cast<double>(q.n_layers - l) / q.n_layers;
      t.push_back(std::clamp(terzaghi_layer_pressure_ratio(top, bottom, t_v), 0.0, 1.0));
    }
    return t;
  };
  std::vector<double>& layer_beta = loop.layer_beta;
  // First trial beta = target (Eq. 4.48), or with `warm` the current beta rescaled by target /
  // DEM ratio (a grid step moves the targets little); "iterated" then brackets each layer's beta
  // (BetaBracket, Eq. 4.48) until Eq. 4.49 holds in every layer (its neighbours' betas enter
  // through the shared contacts).
  const auto meet_targets = [&](const std::vector<double>& targets, bool warm,
                                OedometerState& state) {
    if (warm) {
      const std::vector<double> ratio = layer_ratios();
      for (std::size_t l = 0; l < layer_beta.size(); ++l)
        if (ratio[l] > 0.0)
          layer_beta[l] = std::clamp(layer_beta[l] * targets[l] / ratio[l], 0.0, 1.0);
    } else {
      layer_beta = targets;
    }
    const int max_iterations = q.dissipation == "iterated" ? q.max_target_iterations : 1;
    std::vector<BetaBracket> bracket(layer_beta.size());
    for (int it = 1; it <= max_iterations; ++it) {
      std::vector<double> beta(sim.particles().size());
      for (std::size_t i = 0; i < beta.size(); ++i)
        beta[i] = layer_beta[static_cast<std::size_t>(layer_of(i))];
      water.set_dissipation(beta);  // Eq. 4.46
      const ConsolidationResult r = load_through_top(sim, first, loaded, q);
      state.steps += r.steps;
      ++state.iterations;
      state.converged = state.converged && r.converged;
      const std::vector<double> ratio = layer_ratios();
      bool met = true;
      for (std::size_t l = 0; l < layer_beta.size(); ++l) {
        const double target = targets[l];
        if (std::abs(ratio[l] - target) <= q.target_tolerance * target)
          continue;
        // Eq. 4.46 spans beta in [0, 1]: a layer whose beta sits at the bound the correction
        // points beyond has no further move (its neighbours may still have).
        if ((ratio[l] < target && layer_beta[l] >= 1.0) ||
            (ratio[l] > target && layer_beta[l] <= 0.0))
          continue;
        met = false;
        // A bracket a tenth of the tolerance of Eq. 4.49 wide (in beta, whose relative change
        // moves the ratio at least as much) cannot hold an unmet target: its ends are stale.
        if (it < max_iterations)
          layer_beta[l] = bracket[l].next(layer_beta[l], ratio[l], target,
                                          0.1 * q.target_tolerance * layer_beta[l]);
      }
      if (met)
        break;
      if (it == max_iterations)
        state.targets_met = false;
    }
  };
  const auto record = [&](OedometerState& state, double t_v) {
    state.time_factor = t_v;
    state.time = t_v * d * d / result.consolidation_coefficient;
    state.layer_target = terzaghi_targets(t_v);
    state.layer_pressure_ratio = layer_ratios();
    state.water_stress = water_stress();
    for (std::size_t l = 0; l < state.layer_target.size(); ++l)
      result.pressure_error = std::max(
          result.pressure_error, std::abs(state.layer_pressure_ratio[l] - state.layer_target[l]));
    state.settlement = z_top0 - sim.walls()[first + 5].point.z;
    state.settlement_exact =
        result.final_settlement * terzaghi_average_consolidation(t_v);  // Eq. 4.66
    result.settlement_error =
        std::max(result.settlement_error,
                 std::abs(state.settlement - state.settlement_exact) / result.final_settlement);
    result.converged = result.converged && state.converged;
    result.states.push_back(state);
    report("T_v = " + format_number(t_v), 0.25 + 0.75 * static_cast<double>(result.states.size()) /
                                                     static_cast<double>(times.size()));
  };

  if (q.targets == "terzaghi") {
    if (result.states.size() > times.size())
      throw CheckpointError("the checkpoint holds " + std::to_string(result.states.size() - 1) +
                            " completed time factors, this case's Oedometer/time factors has " +
                            std::to_string(q.time_factors.size()));
    for (std::size_t k = result.states.size(); k < times.size(); ++k) {
      OedometerState state;
      state.converged = true;
      if (k > 0)
        meet_targets(terzaghi_targets(times[k]), false, state);
      record(state, times[k]);
      save(false);
    }
    return result;
  }

  // Darcy grid over the sample: one annulus block across with the sample's cross-section,
  // `grid blocks per layer` blocks per layer in z; base and sides closed, top drained (p = 0).
  const std::size_t n_layers = static_cast<std::size_t>(q.n_layers);
  const std::size_t per_layer = static_cast<std::size_t>(q.grid_blocks_per_layer);
  spf::GridParameters g;
  g.inner_radius = std::sqrt(area / M_PI);
  g.outer_radius = std::sqrt(2.0 * area / M_PI);  // pi (R_0^2 - R_i^2) = area
  g.bottom = z_bottom;
  g.height = result.height;
  g.n_r = 1;
  g.n_theta = 3;
  g.n_z = q.n_layers * q.grid_blocks_per_layer;
  g.spacing = spf::RadialSpacing::uniform;
  spf::FlowParameters f;
  f.viscosity = q.viscosity;
  f.compressibility = q.water_compressibility;
  f.permeability = q.conductivity * q.viscosity / q.water_unit_weight;  // k/mu = K / gamma_w
  f.porosity = box_sample_volumes(sim, first).porosity();
  f.boundaries = {spf::FlowBoundary::no_flow, spf::FlowBoundary::no_flow,
                  spf::FlowBoundary::no_flow, spf::FlowBoundary::given_pressure};
  f.top_pressure = 0.0;
  spf::DarcyFlow flow(g, f);
  const LayeredColumn column{flow.grid(), per_layer};
  const double m_v = result.volume_compressibility;
  flow.set_skeleton_compressibility(std::vector<double>(flow.grid().n_blocks(), m_v));
  flow.set_pressure(column.layered_pressure(result.initial_layer_pressure));

  const auto grid_ratios = [&]() {
    std::vector<double> r = column.layer_means(flow.pressure());
    for (std::size_t l = 0; l < n_layers; ++l)
      r[l] /= result.initial_layer_pressure[l];
    return r;
  };
  // Layer thicknesses between the walls and the midpoints between the centroids of adjacent
  // layers: each sphere owns the void of its cell up to half way to its neighbours (the cells
  // over which its pore pressure, Eq. 5.2, is measured).
  const auto layer_heights = [&]() {
    std::vector<double> centre(n_layers, 0.0), count(n_layers, 0.0);
    for (std::size_t i = 0; i < sim.particles().size(); ++i) {
      centre[static_cast<std::size_t>(layer_of(i))] += sim.particles().z[i];
      count[static_cast<std::size_t>(layer_of(i))] += 1.0;
    }
    std::vector<double> h(n_layers);
    double below = sim.walls()[first + 4].point.z;
    for (std::size_t l = 0; l < n_layers; ++l) {
      const double above = l + 1 < n_layers
                               ? 0.5 * (centre[l] / count[l] + centre[l + 1] / count[l + 1])
                               : sim.walls()[first + 5].point.z;
      h[l] = above - below;
      below = above;
    }
    return h;
  };
  const std::vector<double> h0 = layer_heights();
  const std::vector<double> grid0 = column.layer_means(flow.pressure());
  // Fixed-stress source per layer, (d(phi)_DEM - m_v dp_grid) / dt: from the last pass, and
  // carried into the next step as its first guess.
  std::vector<double> correction(n_layers, 0.0);
  double outflow = 0.0;
  {
    OedometerState state;
    state.converged = true;
    state.layer_grid = grid_ratios();
    record(state, 0.0);
  }
  for (std::size_t k = 1; k < times.size(); ++k) {
    OedometerState state;
    state.converged = true;
    const double dt = (times[k] - times[k - 1]) * d * d / result.consolidation_coefficient /
                      q.grid_steps_per_interval;
    for (int step = 0; step < q.grid_steps_per_interval; ++step) {
      const std::vector<double> p_start = flow.pressure();
      const double t_start = flow.time();
      const std::vector<double> grid_start = column.layer_means(p_start);
      const std::vector<double> h_start = layer_heights();
      std::vector<double> previous;
      bool coupled = q.coupling_iterations == 1;  // one pass: staggered, the source lags a step
      for (int pass = 1; pass <= q.coupling_iterations; ++pass) {
        flow.set_pressure(p_start);
        flow.set_time(t_start);
        std::vector<double> rate(flow.grid().n_blocks());
        for (std::size_t b = 0; b < rate.size(); ++b)
          rate[b] = correction[column.layer_of_block(b)];
        flow.set_porosity_rate(rate);  // Eq. 3.10, right side
        flow.advance(dt);
        const std::vector<double> grid = column.layer_means(flow.pressure());
        std::vector<double> targets(n_layers);
        for (std::size_t l = 0; l < n_layers; ++l)
          targets[l] = std::clamp(grid[l] / result.initial_layer_pressure[l], 0.0, 1.0);
        meet_targets(targets, true, state);
        ++state.coupling_passes;
        const std::vector<double> h = layer_heights();
        for (std::size_t l = 0; l < n_layers; ++l)
          correction[l] = ((h[l] - h_start[l]) / h0[l] - m_v * (grid[l] - grid_start[l])) / dt;
        if (!previous.empty()) {
          double change = 0.0;
          for (std::size_t l = 0; l < n_layers; ++l)
            change = std::max(change, std::abs(grid[l] - previous[l]));
          if (change <= q.coupling_tolerance * result.initial_pore_pressure) {
            coupled = true;
            break;
          }
        }
        previous = grid;
      }
      state.coupled = state.coupled && coupled;
      outflow += flow.boundary_fluxes().top * dt;
    }
    state.layer_grid = grid_ratios();
    record(state, times[k]);
  }
  // Water balance of the coupled column: out through the top = void volume lost by the DEM +
  // water decompressed in the grid (phi C_w V dp).
  const std::vector<double> grid_end = column.layer_means(flow.pressure());
  const std::vector<double> h_end = layer_heights();
  double voids_lost = 0.0, decompression = 0.0;
  for (std::size_t l = 0; l < n_layers; ++l) {
    voids_lost += area * (h0[l] - h_end[l]);
    decompression += f.porosity * f.compressibility * area * result.height / q.n_layers *
                     (grid0[l] - grid_end[l]);
  }
  result.volume_balance_error = std::abs(outflow - voids_lost - decompression) / outflow;
  return result;
}

}  // namespace sandbridge::bridge::sdp
