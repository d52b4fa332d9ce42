#include "bridge/scenes/sdp_rigs/undrained_compression.h"

#include "dem/sdp/pore_volume_following.h"

#include <algorithm>
#include <cmath>

#include "dem/contact/contact_law.h"
#include "dem/core/fluid.h"
#include "dem/core/simulation.h"
#include "dem/packing/box_sample.h"
#include "dem/packing/radius_expansion.h"
#include "dem/packing/size_distribution.h"
#include "dem/sdp/cubic_lattice.h"
#include "dem/sdp/pore_volume_following.h"
#include "dem/sdp/sample_volume.h"
#include "dem/sdp/water_element.h"
#include "dem/sdp/water_elements.h"

namespace sandbridge::bridge::sdp {

using namespace dem;       // the engine, walls, packings, measurements
using namespace dem::sdp;  // water elements, pore-volume following, sample volumes, lattice

void UndrainedCompressionParameters::declare_parameters(ParameterSchema& s) {
  s.enter_subsection("Undrained compression");
  s.declare_selection("vessel", "box", {"box", "rigid cylinder"},
                      "box: six servo walls load the sample isotropically (Tables 4.1-4.2); rigid "
                      "cylinder: seated by the cylinder wall and the platens, then loaded by the "
                      "platens alone with the cylinder wall fixed (Table 4.3).");
  s.declare_real("cylinder radius", 5.0e-3, 1e-6, 100.0, "m",
                 "Rigid cylinder: inner radius of the cylinder wall (Table 4.3: 25 mm).");
  s.declare_real("cylinder height", 20.0e-3, 1e-6, 100.0, "m",
                 "Rigid cylinder: height between the platens (Table 4.3: 100 mm).");
  s.declare_real("target porosity", 0.37, 0.2, 0.95, "1",
                 "Rigid cylinder: porosity the radius expansion aims at (Table 4.3: 0.359).");
  s.declare_selection("packing", "regular", {"regular", "irregular"},
                      "regular: simple cubic lattice of equal spheres (Table 4.1); irregular: "
                      "random spheres compacted by servo walls (Table 4.2).");
  s.declare_integer("lattice size", 8, 1, 1000,
                    "Regular packing: spheres along each side of the cube.");
  s.declare_integer("number of particles", 600, 1, 100000000,
                    "Irregular packing: spheres placed in the box.");
  s.declare_real("box size", 9.0e-3, 1e-6, 100.0, "m",
                 "Irregular packing: side of the box the spheres are placed in.");
  s.declare_integer("seed", 1, 0, 2147483647, "Irregular packing: seed of the placement.");
  s.declare_real("radius", 0.5e-3, 1e-9, 1.0, "m", "Sphere radius (Table 4.1: 0.5 mm).");
  s.declare_real("density", 2650.0, 1.0, 1e5, "kg/m^3", "Grain density.");
  s.declare_real("particle stiffness", 1.4e7, 1.0, 1e15, "N/m",
                 "Normal stiffness k_s = 4 R E_c of one sphere (Table 4.1).");
  s.declare_real("wall stiffness", 7.0e7, 0.0, 1e15, "N/m",
                 "Wall normal stiffness, in series with the sphere's (Eq. 4.9); 0 is rigid.");
  s.declare_real("preparation friction", 0.0, 0.0, 10.0, "1",
                 "Irregular packing: particle friction while the sample is compacted to the "
                 "seating stress (0 gives a dense sample); the test then uses Contact/friction.");
  s.declare_real("seating stress", 0.0, 0.0, 1e10, "Pa",
                 "Isotropic stress of the seated sample, where undrained loading starts.");
  s.declare_real("calibration stress", 1.0e6, 0.0, 1e10, "Pa",
                 "End of the drained increment that gives C_s and the water stiffness.");
  s.declare_real("load increment", 1.0e6, 0.0, 1e10, "Pa", "Total stress step, undrained.");
  s.declare_real("maximum stress", 5.0e6, 0.0, 1e10, "Pa", "Largest total stress, undrained.");
  s.declare_bool("incremental update", true,
                 "Update the water stiffness between load steps from the pore pressure the void "
                 "change implies (Eq. 4.53-4.55).");
  s.declare_integer("update interval", 0, 0, 1000000000,
                    "DEM steps between updates of the water stiffness within an undrained load "
                    "step (Eq. 4.53-4.55 applied during the step, so that the water elements "
                    "follow the pore-volume pressure also while the grains rearrange); 0: "
                    "update between load steps only, as the thesis.");
  s.declare_real("update tolerance", 2.0e-3, 0.0, 1.0, "1",
                 "Within-step updates: relative difference of the water-element and the "
                 "pore-volume pressure at which a load step is in equilibrium.");
  s.leave_subsection();
  // The test friction and the equilibrium controls have one home each, shared with the other
  // scenes.
  ContactParameters::declare_rig_subset(s);
  FluidParameters::declare_parameters(s);
  EquilibriumParameters::declare_parameters(s);
}

void UndrainedCompressionParameters::parse_parameters(const ParameterValues& given) {
  ParameterValues v = given;
  v.enter_subsection("Undrained compression");
  vessel = v.get_text("vessel");
  cylinder_radius = v.get_real("cylinder radius");
  cylinder_height = v.get_real("cylinder height");
  target_porosity = v.get_real("target porosity");
  packing = v.get_text("packing");
  lattice_size = static_cast<int>(v.get_integer("lattice size"));
  n_particles = v.get_integer("number of particles");
  box_size = v.get_real("box size");
  seed = static_cast<std::uint64_t>(v.get_integer("seed"));
  radius = v.get_real("radius");
  density = v.get_real("density");
  particle_stiffness = v.get_real("particle stiffness");
  wall_stiffness = v.get_real("wall stiffness");
  preparation_friction = v.get_real("preparation friction");
  seating_stress = v.get_real("seating stress");
  calibration_stress = v.get_real("calibration stress");
  load_increment = v.get_real("load increment");
  maximum_stress = v.get_real("maximum stress");
  incremental_update = v.get_bool("incremental update");
  update_interval = v.get_integer("update interval");
  update_tolerance = v.get_real("update tolerance");
  friction = ContactParameters::parse_friction(given);
  vector_pair_loop = ContactParameters::parse_pair_loop(given);
  equilibrium.parse_parameters(given);
  FluidParameters fluid;
  fluid.parse_parameters(given);
  water_compressibility = fluid.compressibility;
  if (!(calibration_stress > seating_stress))
    throw InputError(v.full_path("calibration stress"), format_number(calibration_stress),
                     "above the seating stress " + format_number(seating_stress) + " Pa");
  if (!(load_increment > 0.0))
    throw InputError(v.full_path("load increment"), format_number(load_increment), "> 0 Pa");
  if (!(maximum_stress >= calibration_stress))
    throw InputError(
        v.full_path("maximum stress"), format_number(maximum_stress),
        "at least the calibration stress " + format_number(calibration_stress) + " Pa");
  if (vessel == "rigid cylinder" && packing != "irregular")
    throw InputError(v.full_path("packing"), packing,
                     "irregular in a rigid cylinder (the cubic lattice fills a box)");
  if (vessel == "rigid cylinder" && !(2.0 * radius < std::min(cylinder_radius, cylinder_height)))
    throw InputError(
        v.full_path("cylinder radius"), format_number(cylinder_radius),
        "a cylinder wider and taller than a sphere diameter " + format_number(2.0 * radius) + " m");
  if (packing == "irregular" && vessel == "box" && !(2.0 * radius < box_size))
    throw InputError(v.full_path("box size"), format_number(box_size),
                     "larger than a sphere diameter " + format_number(2.0 * radius) + " m");
  v.leave_subsection();
}

namespace {

double mean_wall_stress(const Simulation& sim, std::size_t first) {
  double s = 0.0;
  for (std::size_t k = 0; k < 6; ++k)
    s += sim.walls()[first + k].stress();
  return s / 6.0;
}

double axial_stress(const Simulation& sim, const VesselWalls& w) {
  return 0.5 * (sim.walls()[w.bottom].stress() + sim.walls()[w.top].stress());
}

}  // namespace

UndrainedCompressionResult run_undrained_compression(
    const UndrainedCompressionParameters& q,
    const std::function<void(const std::string&, double)>& progress) {
  const auto report = [&](const std::string& stage, double fraction) {
    if (progress)
      progress(stage, fraction);
  };
  Simulation sim;
  sim.set_batched_contacts(q.vector_pair_loop);
  sim.contact().law = ContactLaw::linear;
  sim.contact().law_name = "linear";
  sim.contact().contact_modulus = q.particle_stiffness / (4.0 * q.radius);  // Eq. 4.31
  sim.set_friction(q.packing == "irregular" ? q.preparation_friction : q.friction);
  const bool cylinder = q.vessel == "rigid cylinder";
  VesselWalls walls;
  walls.shape = VesselShape::box;
  if (cylinder) {
    RadiusExpansionParameters packing;
    packing.vessel.shape = VesselShape::cylinder;
    packing.vessel.outer_radius = q.cylinder_radius;
    packing.vessel.height = q.cylinder_height;
    packing.sizes = SizeDistribution::uniform(q.radius, q.radius);
    packing.density = q.density;
    packing.target_porosity = q.target_porosity;
    packing.seed = q.seed;
    packing.friction = q.preparation_friction;
    packing.wall_stiffness = q.wall_stiffness;
    walls = pack_by_radius_expansion(sim, packing).walls;
  } else if (q.packing == "regular") {
    CubicLattice lattice;
    lattice.nx = lattice.ny = lattice.nz = q.lattice_size;
    lattice.radius = q.radius;
    lattice.density = q.density;
    walls.first = add_cubic_lattice_in_box(sim, lattice, q.wall_stiffness, 0.0);
  } else {
    BoxSampleRequest request;
    request.upper = {q.box_size, q.box_size, q.box_size};
    request.n_particles = static_cast<std::size_t>(q.n_particles);
    request.radius_min = request.radius_max = q.radius;
    request.density = q.density;
    request.seed = q.seed;
    add_random_spheres_in_box(sim, request);
    walls.first = add_box_walls(sim, request.lower, request.upper, q.wall_stiffness, 0.0);
  }
  const std::size_t first = walls.first;
  sim.setup();
  UndrainedCompressionResult result;
  result.n_particles = sim.particles().size();
  // Seating is isotropic in both vessels; the measured stages load the box on all six walls and
  // the cylinder through its platens only.
  bool seated_yet = false;
  const auto loading_stress = [&] {
    return cylinder ? axial_stress(sim, walls) : mean_wall_stress(sim, first);
  };
  const auto equilibrate_for = [&](double stress, double stress_tolerance, double force_tolerance,
                                   long max_steps) {
    ConsolidationResult r;
    if (!cylinder) {
      r = consolidate_box(sim, first, {stress, stress, stress}, stress_tolerance, force_tolerance,
                          max_steps);
    } else {
      const CylinderConsolidationResult c =
          seated_yet ? compress_cylinder_axially(sim, walls, stress, stress_tolerance,
                                                 force_tolerance, max_steps)
                     : consolidate_cylinder(sim, walls, stress, stress, stress_tolerance,
                                            force_tolerance, max_steps);
      r.converged = c.converged;
      r.steps = c.steps;
      r.unbalanced_force_ratio = c.unbalanced_force_ratio;
    }
    return r;
  };
  // Says which stage missed its equilibrium and by how much, so that a step limit reached is
  // told apart from a sample that fails.
  const auto record_stage = [&](const std::string& stage, bool converged, long steps,
                                double unbalanced, double target) {
    result.converged = result.converged && converged;
    if (converged)
      return;
    char text[256];
    std::snprintf(text, sizeof text,
                  "%s: %ld steps, unbalanced-force ratio %.3g, loading stress %.6g of %.6g Pa",
                  stage.c_str(), steps, unbalanced, loading_stress(), target);
    result.unconverged_stages.emplace_back(text);
  };
  const auto equilibrate = [&](const std::string& stage, double stress, double stress_tolerance,
                               double force_tolerance) {
    const ConsolidationResult r =
        equilibrate_for(stress, stress_tolerance, force_tolerance, q.equilibrium.max_steps);
    record_stage(stage, r.converged, r.steps, r.unbalanced_force_ratio, stress);
    return r;
  };
  const auto volumes = [&] { return vessel_sample_volumes(sim, walls); };

  // 1. Seating (solid only), to the thesis's 1 % unbalanced-force criterion; the stages that are
  // measured go to the tighter tolerances.
  if (q.seating_stress > 0.0)
    equilibrate("seating", q.seating_stress, std::max(0.01, q.equilibrium.stress_tolerance),
                std::max(0.01, q.equilibrium.unbalanced_force_tolerance));
  seated_yet = true;
  sim.set_friction(q.friction);
  report("seated", 0.1);
  WaterElements water(sim);
  water.begin_undrained(0.0);  // reference: the seated sample
  const SampleVolumes seated = volumes();
  const double seated_stress = q.seating_stress > 0.0 ? loading_stress() : 0.0;
  const double seated_lateral = cylinder ? sim.walls()[walls.outer].stress() : 0.0;
  result.seated_porosity = seated.porosity();
  const Simulation seated_state = sim;

  // 2. Drained increment: C_s (Eq. 4.50-4.51) and the water stiffness (Eq. 4.30).
  result.time_step_solid = sim.time_step();
  equilibrate("drained increment", q.calibration_stress, q.equilibrium.stress_tolerance,
              q.equilibrium.unbalanced_force_tolerance);
  const SampleVolumes drained = volumes();
  const double strain = (seated.total - drained.total) / seated.total;
  result.skeleton_compressibility =
      skeleton_compressibility(strain, loading_stress() - seated_stress);
  result.skempton_b =
      skempton_b(result.seated_porosity, q.water_compressibility, result.skeleton_compressibility);
  result.calibration_pressure =
      pore_pressure_from_volumes(seated, drained, q.water_compressibility).linear;
  result.calibrated_modulus = calibrate_virtual_modulus(
      water, result.calibration_pressure, drained.porosity(), {1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0});
  report("drained increment", 0.2);

  // 3. Back to the seated sample, water on, undrained steps.
  sim = seated_state;
  sim.set_contact_extension(&water);
  water.begin_undrained(result.calibrated_modulus);
  result.time_step_water = sim.time_step();
  // The first undrained step goes to the calibration stress, the next ones up by the load
  // increment to the largest stress (thesis: 0.1 to 1 MPa, then 1 MPa steps to 5 MPa).
  std::vector<double> targets{q.calibration_stress};
  while (targets.back() + q.load_increment <= q.maximum_stress * (1.0 + 1e-12))
    targets.push_back(targets.back() + q.load_increment);
  const int n_steps = static_cast<int>(targets.size());
  // Eq. 4.53-4.55 within the load step, when asked for (pore_volume_following.h).
  PoreVolumeFollowing following;
  following.update_interval = q.update_interval;
  following.tolerance = q.update_tolerance;
  following.max_steps = q.equilibrium.max_steps;
  UndrainedStepDriver driver;
  driver.pore_volume_pressure = [&] {
    return pore_pressure_from_volumes(seated, volumes(), q.water_compressibility).linear;
  };
  driver.water_pressure = [&] {
    return average_stresses(measure_particle_stresses(sim, water, volumes().porosity()))
        .pore_pressure;
  };
  const auto equilibrate_undrained = [&](int k, double stress) {
    driver.equilibrate = [&, stress](long budget) {
      return equilibrate_for(stress, q.equilibrium.stress_tolerance,
                             q.equilibrium.unbalanced_force_tolerance, budget);
    };
    const FollowingResult f = undrained_step_following_pore_volume(water, following, driver);
    record_stage("undrained step " + std::to_string(k), f.converged, f.steps,
                 sim.unbalanced_force_ratio(), stress);
    return f;
  };
  for (int k = 1; k <= n_steps; ++k) {
    UndrainedStep step;
    step.virtual_modulus = water.virtual_modulus();
    const FollowingResult r = equilibrate_undrained(k, targets[static_cast<std::size_t>(k - 1)]);
    step.steps = r.steps;
    step.converged = r.converged;
    step.updates_within = r.updates;
    step.following_diverged = r.diverged;
    const SampleVolumes now = volumes();
    step.total_stress = loading_stress() - seated_stress;
    step.lateral_stress = cylinder ? sim.walls()[walls.outer].stress() - seated_lateral : 0.0;
    step.volumetric_strain = (seated.total - now.total) / seated.total;
    const SampleStresses s =
        average_stresses(measure_particle_stresses(sim, water, now.porosity()));
    step.pore_pressure = s.pore_pressure;
    step.effective_stress =
        (s.effective_stress[0] + s.effective_stress[1] + s.effective_stress[2]) / 3.0;
    const VoidChangePressure u = pore_pressure_from_volumes(seated, now, q.water_compressibility);
    step.void_pressure = u.linear;
    step.void_pressure_exact = u.exact;
    step.skempton = result.skempton_b * step.total_stress;  // Eq. 4.52
    step.strain_closed_form =
        step.volumetric_strain / (result.seated_porosity * q.water_compressibility);
    result.error_against_stress = std::max(
        result.error_against_stress, std::abs(step.pore_pressure - step.skempton) / step.skempton);
    result.error_against_strain =
        std::max(result.error_against_strain,
                 std::abs(step.pore_pressure - step.strain_closed_form) / step.strain_closed_form);
    result.steps.push_back(step);
    // Eq. 4.53-4.55: the next increment's water stiffness follows the pressure difference
    // dU' between the void change and the water elements; the pressure is linear in K_w on the
    // same contacts, so K_w + dK_w = K_w u_void / u_water.
    if (q.incremental_update && k < n_steps && step.pore_pressure > 0.0)
      water.set_virtual_modulus(water.virtual_modulus() * step.void_pressure / step.pore_pressure);
    report("undrained step " + std::to_string(k), 0.2 + 0.8 * k / static_cast<double>(n_steps));
  }
  return result;
}

}  // namespace sandbridge::bridge::sdp
