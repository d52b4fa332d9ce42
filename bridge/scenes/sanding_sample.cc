// The sanding sample's preparation (thesis section 3.4.1) and its servo-wall controls.

#include "bridge/scenes/sanding_sample.h"

#include <deal.II/base/parameter_handler.h>

#include <algorithm>
#include <cmath>

#include "bridge/input/dem_schema.h"
#include "bridge/run/progress.h"
#include "bridge/run/run_context.h"
#include "bridge/scenes/dem_material.h"
#include "dem/core/scoped_friction.h"
#include "dem/packing/box_sample.h"
#include "dem/packing/equilibrium_parameters.h"

namespace sandbridge::bridge {

namespace {
constexpr double kPi = 3.14159265358979323846;

dem::ParameterSchema equilibrium_schema() {
  dem::ParameterSchema schema;
  dem::EquilibriumParameters::declare_parameters(schema);
  return schema;
}
}  // namespace

void SandingTest::declare_parameters(dealii::ParameterHandler& prm) {
  using dealii::Patterns::Bool;
  using dealii::Patterns::Double;
  using dealii::Patterns::Integer;
  prm.enter_subsection("Sanding test");
  prm.declare_entry("well radius", "0.008", Double(0.0, 1e3),
                    "Radius of the drilled hole (Table 3.1: 8 mm). Units: m.");
  prm.declare_entry("Sigma H", "60e6", Double(0.0, 1e10),
                    "Far-field effective stress: the radial wall of a cylinder, the x walls of a "
                    "block. Units: Pa.");
  prm.declare_entry("Sigma h", "60e6", Double(0.0, 1e10),
                    "Far-field effective stress on the y walls of a block; a cylinder needs Sigma "
                    "h = Sigma H. Units: Pa.");
  prm.declare_entry("axial stress", "60e6", Double(0.0, 1e10),
                    "Platen stress during consolidation; the platens are then held fixed (plane "
                    "strain, section 3.3.2). Units: Pa.");
  prm.declare_entry("bonding stress", "1e6", Double(0.0, 1e10),
                    "Isotropic stress at which the sample is bonded before it is loaded to the "
                    "far-field stresses. Units: Pa.");
  prm.declare_entry("drilling ramp steps", "0", Integer(0, 1000000000),
                    "Steps over which the stiffness of the grains in the hole is lowered to zero "
                    "before they are removed (section 3.4.1); 0 removes them at once.");
  prm.declare_entry("flow", "true", Bool(),
                    "Couple the Darcy flow (SPF) after the dry state; false stops at the dry "
                    "state.");
  prm.declare_entry("profile rings", "8", Integer(2, 1000),
                    "Rings of measurement sectors between the well and the outer wall.");
  prm.declare_entry("profile ring growth", "1", Double(1.0, 3.0),
                    "Width of each profile ring over the width of the one inside it: 1 gives "
                    "rings of equal width; above 1 grades them towards the well, where the "
                    "plastic zone is a few grains thick (1.2 with 18 rings makes the first ring "
                    "0.14 times as wide as a uniform ring). Units: 1.");
  prm.declare_entry("profile sectors", "12", Integer(1, 1000), "Sectors per ring.");
  prm.declare_entry("profile margin", "0", Double(0.0, 1e3),
                    "Band next to the well and the outer wall left out of the profile. Units: m.");
  prm.declare_entry("threads", "1", Integer(1, 1024), "OpenMP threads of the DEM.");
  prm.leave_subsection();
  declare_schema(equilibrium_schema(), prm);

  prm.enter_subsection("Analytic reference");
  prm.declare_entry("Cohesion", "4.3e6", Double(0.0),
                    "Macro cohesion for Risnes (Table 3.1: 4.3 MPa). Units: Pa.");
  prm.declare_entry("Friction angle", "46.5", Double(0.0, 90.0),
                    "Macro friction angle for Risnes (Table 3.1: 46.5). Units: deg.");
  prm.declare_entry("Poisson ratio", "0.2", Double(-1.0, 0.5),
                    "Macro Poisson ratio for Risnes (Table 3.1: 0.2). Units: 1.");
  prm.declare_entry("Beta", "1", Double(0.0, 1.0), "1 - C_r / C_b (Table 3.1: 1). Units: 1.");
  prm.leave_subsection();
}

void SandingTest::parse_parameters(const dealii::ParameterHandler& const_prm) {
  auto& prm = const_cast<dealii::ParameterHandler&>(const_prm);  // getters are non-const
  prm.enter_subsection("Sanding test");
  well_radius = prm.get_double("well radius");
  sigma_H = prm.get_double("Sigma H");
  sigma_h = prm.get_double("Sigma h");
  axial_stress = prm.get_double("axial stress");
  bonding_stress = prm.get_double("bonding stress");
  drilling_ramp_steps = prm.get_integer("drilling ramp steps");
  flow = prm.get_bool("flow");
  profile_rings = static_cast<int>(prm.get_integer("profile rings"));
  profile_ring_growth = prm.get_double("profile ring growth");
  profile_sectors = static_cast<int>(prm.get_integer("profile sectors"));
  profile_margin = prm.get_double("profile margin");
  threads = static_cast<int>(prm.get_integer("threads"));
  prm.leave_subsection();
  dem::EquilibriumParameters equilibrium;
  equilibrium.parse_parameters(values_of_schema(equilibrium_schema(), const_prm));
  stress_tolerance = equilibrium.stress_tolerance;
  force_tolerance = equilibrium.unbalanced_force_tolerance;
  max_equilibrium_steps = equilibrium.max_steps;
  servo_max_velocity = equilibrium.servo_max_velocity;
}

RisnesInput parse_analytic_reference(const dealii::ParameterHandler& const_prm) {
  auto& prm = const_cast<dealii::ParameterHandler&>(const_prm);
  RisnesInput r;
  prm.enter_subsection("Analytic reference");
  r.cohesion = prm.get_double("Cohesion");
  r.friction_angle = prm.get_double("Friction angle") * kPi / 180.0;
  r.poisson_ratio = prm.get_double("Poisson ratio");
  r.beta = prm.get_double("Beta");
  prm.leave_subsection();
  return r;
}

SampleFrame frame_of(const dem::Vessel& v) {
  SampleFrame f;
  if (v.shape == dem::VesselShape::box) {
    f.axis_x = 0.5 * (v.lower.x + v.upper.x);
    f.axis_y = 0.5 * (v.lower.y + v.upper.y);
    f.bottom = v.lower.z;
    f.height = v.upper.z - v.lower.z;
    f.outer_radius = 0.5 * std::min(v.upper.x - v.lower.x, v.upper.y - v.lower.y);
  } else {
    f.bottom = 0.0;
    f.height = v.height;
    f.outer_radius = v.outer_radius;
  }
  return f;
}

void hold_platens(dem::Simulation& sim, const dem::VesselWalls& w) {
  auto fix = [&](std::size_t k) {
    sim.walls()[k].servo = false;
    sim.walls()[k].velocity = {0, 0, 0};
  };
  if (w.shape == dem::VesselShape::box) {
    fix(w.first + 4);
    fix(w.first + 5);
  } else {
    fix(w.bottom);
    fix(w.top);
  }
}

void set_lateral_targets(dem::Simulation& sim, const dem::VesselWalls& w, double sigma_H,
                         double sigma_h) {
  auto target = [&](std::size_t k, double s) {
    sim.walls()[k].servo = true;
    sim.walls()[k].target_stress = s;
  };
  if (w.shape == dem::VesselShape::box) {
    target(w.first, sigma_H);
    target(w.first + 1, sigma_H);
    target(w.first + 2, sigma_h);
    target(w.first + 3, sigma_h);
  } else {
    target(w.outer, sigma_H);
  }
}

double lateral_stress_H(const dem::Simulation& sim, const dem::VesselWalls& w) {
  if (w.shape == dem::VesselShape::box)
    return 0.5 * (sim.walls()[w.first].stress() + sim.walls()[w.first + 1].stress());
  return sim.walls()[w.outer].stress();
}

EquilibriumResult equilibrate(dem::Simulation& sim, dem::SandProduction& production,
                              const SandingTest& t, Progress& progress) {
  EquilibriumResult r;
  const long chunk = 1000;
  while (r.steps < t.max_equilibrium_steps) {
    production.step(sim, std::min(chunk, t.max_equilibrium_steps - r.steps));
    r.steps += std::min(chunk, t.max_equilibrium_steps - r.steps);
    progress.update(r.steps);
    r.unbalanced_force_ratio = sim.unbalanced_force_ratio();
    bool stresses_ok = true;
    for (const dem::Wall& wall : sim.walls())
      if (wall.servo && std::abs(wall.stress() - wall.target_stress) >
                            t.stress_tolerance * std::max(wall.target_stress, 1.0))
        stresses_ok = false;
    if (stresses_ok && r.unbalanced_force_ratio < t.force_tolerance) {
      r.converged = true;
      break;
    }
  }
  return r;
}

LoadedSample prepare_loaded_sample(const DemMaterial& material, const SandingTest& t,
                                   dem::Simulation& sim, RunContext& context) {
  const auto t0 = std::chrono::steady_clock::now();
  const bool isotropic_cylinder = material.packing.vessel.shape == dem::VesselShape::cylinder;
  LoadedSample sample;
  context.set_phase("packing");
  const dem::PackingResult packed = [&] {
    const dem::RadiusExpansionParameters& pk = material.packing;
    StepProgress progress(sim, context, "packing",
                          pk.expansion_stages * pk.steps_per_stage + pk.max_equilibrium_steps);
    return dem::pack_by_radius_expansion(sim, pk);
  }();
  sample.walls = packed.walls;
  sample.n_grains = packed.n_particles;
  const dem::VesselWalls& walls = sample.walls;
  context.log("packing: " + std::to_string(packed.n_particles) + " grains, porosity " +
              dem::format_number(packed.porosity) + " (target " +
              dem::format_number(packed.target_porosity) + ")");
  if (!packed.target_reached)
    context.log("warning: " + packed.message);
  for (dem::Wall& w : sim.walls())
    w.servo_max_velocity = t.servo_max_velocity;
  // Bonds are made at a low isotropic stress, then the bonded sample is loaded to the far field
  // (section 3.4.1: bonds after the material generation, then compaction).
  const auto consolidate = [&](double sH, double sh, double axial) {
    StepProgress progress(sim, context, context.phase(), t.max_equilibrium_steps);
    if (isotropic_cylinder)
      return dem::consolidate_cylinder(sim, walls, sH, axial, t.stress_tolerance, t.force_tolerance,
                                       t.max_equilibrium_steps)
          .converged;
    return dem::consolidate_box(sim, walls.first, {sH, sh, axial}, t.stress_tolerance,
                                t.force_tolerance, t.max_equilibrium_steps)
        .converged;
  };
  // With the packing friction (frictionless by default), as `sandbridge calibrate` prepares the
  // same material, so that the sample is dense when the bonds are installed.
  const bool at_bonding_stress = [&] {
    const dem::ScopedFriction packing_friction(sim, material.packing.friction);
    context.set_phase("consolidation to the bonding stress");
    return consolidate(t.bonding_stress, t.bonding_stress, t.bonding_stress);
  }();
  context.set_phase("bonding");
  sample.n_bonds = material.bond_sample(sim);
  context.log(std::string("consolidation to the bonding stress ") +
              (at_bonding_stress ? "converged" : "did NOT converge") + "; " +
              std::to_string(sample.n_bonds) + " bonds");
  context.set_phase("consolidation to the far-field stresses");
  sample.consolidated = consolidate(t.sigma_H, t.sigma_h, t.axial_stress);
  context.log(std::string("consolidation to the far-field stresses ") +
              (sample.consolidated ? "converged" : "did NOT converge") + "; time step " +
              dem::format_number(sim.time_step()) + " s");
  context.timer().add("sample", seconds_since(t0));
  return sample;
}

dem::DrillResult drill_well(const SampleFrame& frame, const SandingTest& t, dem::Simulation& sim,
                            RunContext& context) {
  context.set_phase("drilling");
  const dem::DrillResult drilled = dem::drill_hole(sim, {frame.axis_x, frame.axis_y, 0.0},
                                                   {0, 0, 1}, t.well_radius, t.drilling_ramp_steps);
  context.log("drilled: " + std::to_string(drilled.n_removed) + " grains removed from the hole");
  return drilled;
}

StepProgress::StepProgress(dem::Simulation& sim, RunContext& context, const std::string& label,
                           long budget)
    : sim_(sim), progress_(std::make_unique<Progress>(context.progress(label, "steps", budget))) {
  const long start = sim.n_steps();
  sim_.set_step_observer([this, start](long n) { progress_->update(n - start); });
}

StepProgress::~StepProgress() {
  sim_.set_step_observer({});
  progress_->finish();
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace sandbridge::bridge
