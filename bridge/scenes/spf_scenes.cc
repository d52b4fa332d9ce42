// The SPF sanding scene (thesis chapter 3): a bonded DEM sample, a thick-walled cylinder or a
// block, consolidated by servo walls to the far-field effective stresses, drilled, brought to
// equilibrium (the dry state), then coupled to Darcy flow on the cylindrical grid with seepage
// forces and permeability updates while produced grains are removed and counted.
//
// Reports: radial and tangential stress profiles from measurement sectors against Risnes et al.
// (1982, Eq. 3.24-3.28) for the isotropic cylinder, dry and with flow, the plastic radius as the
// location of the sigma_theta peak (section 3.3.3); breakout maps (Fig. 3.15); cumulative sand
// (Fig. 3.17-3.19); how the cost splits between flow and DEM.
//
// Checkpoints (subsection Checkpoint, off by default): the dry state once, then after each
// coupling iteration at which an interval has passed; `sandbridge run --resume DIR` continues
// from the newest and, on the same thread count, ends bit-identical to an uninterrupted run.

#include <deal.II/base/parameter_handler.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "bridge/analytic/risnes.h"
#include "bridge/input/dem_schema.h"
#include "bridge/input/input_checks.h"
#include "bridge/run/checkpointer.h"
#include "bridge/run/run_context.h"
#include "bridge/scenes/dem_material.h"
#include "bridge/scenes/sanding_output.h"
#include "bridge/scenes/sanding_sample.h"
#include "bridge/scenes/scene.h"
#include "bridge/scenes/wellbore_profile.h"
#include "dem/io/particle_snapshot.h"
#include "dem/measure/sector.h"
#include "dem/packing/box_sample.h"
#include "dem/packing/drilling.h"
#include "dem/packing/vessel_walls_checkpoint.h"
#include "dem/production/sand_production.h"
#include "dem/spf/cycle.h"
#include "dem/spf/loading_schedule.h"

namespace sandbridge::bridge {

namespace {

dem::ParameterSchema flow_schema() {
  dem::ParameterSchema schema;
  spf::GridParameters::declare_parameters(schema);
  spf::FlowParameters::declare_parameters(schema);
  spf::PermeabilityParameters::declare_parameters(schema);
  spf::CycleParameters::declare_parameters(schema);
  spf::ScheduleParameters::declare_parameters(schema);
  dem::ProductionParameters::declare_parameters(schema);
  return schema;
}

void declare_sanding(dealii::ParameterHandler& prm) {
  DemMaterial::declare_parameters(prm);
  declare_schema(flow_schema(), prm);
  SandingTest::declare_parameters(prm);
  CheckpointParameters::declare_parameters(prm);
}

struct SandingScene {
  DemMaterial material;
  SandingTest test;
  RisnesInput reference;
  spf::GridParameters grid;
  spf::FlowParameters flow;
  spf::PermeabilityParameters permeability;
  spf::CycleParameters cycle;
  std::optional<spf::ScheduleParameters> schedule;
  dem::ProductionParameters production;
  CheckpointParameters checkpoint;
};

/// Where the grid and the production zone of a sanding scene take their values from.
constexpr const char* kFromTheSample = " (from the sample and Sanding test/well radius)";

SandingScene read_sanding(const dealii::ParameterHandler& const_prm) {
  SandingScene s;
  s.material.parse_parameters(const_prm);
  const dem::ParameterValues values = values_of_schema(flow_schema(), const_prm);
  s.grid.parse_parameters(values);
  s.flow.parse_parameters(values);
  s.permeability.parse_parameters(values);
  s.cycle.parse_parameters(values);
  s.production.parse_parameters(values);
  {
    dem::ParameterValues v = values;
    v.enter_subsection("Loading schedule");
    if (!v.get_text("steps").empty()) {
      s.schedule.emplace();
      s.schedule->parse_parameters(values);
    }
  }

  SandingTest& t = s.test;
  t.parse_parameters(const_prm);
  s.reference = parse_analytic_reference(const_prm);
  RisnesInput& r = s.reference;

  const dem::Vessel& vessel = s.material.packing.vessel;
  if (vessel.shape == dem::VesselShape::hollow_cylinder)
    throw InputError("Packing/vessel", "hollow cylinder",
                     "'cylinder' (a thick-walled cylinder, drilled) or 'box' (a block, drilled)");
  const SampleFrame f = frame_of(vessel);
  require_input(
      t.well_radius > 0.0 && t.well_radius < 0.5 * f.outer_radius, "Sanding test/well radius",
      t.well_radius,
      "0 < R_w < half the sample's outer radius (" + dem::format_number(f.outer_radius) + " m)");
  if (vessel.shape == dem::VesselShape::cylinder)
    require_input(t.sigma_h == t.sigma_H, "Sanding test/Sigma h", t.sigma_h,
                  "Sigma h = Sigma H for a cylinder, whose one radial wall loads it evenly");
  require_input(t.profile_margin < 0.25 * (f.outer_radius - t.well_radius),
                "Sanding test/profile margin", t.profile_margin,
                "less than a quarter of the wall thickness");
  require_matching(s.grid.inner_radius, t.well_radius, "SPF/Flow grid/inner radius",
                   kFromTheSample);
  require_matching(s.grid.outer_radius, f.outer_radius, "SPF/Flow grid/outer radius",
                   kFromTheSample);
  require_matching(s.grid.bottom, f.bottom, "SPF/Flow grid/bottom", kFromTheSample);
  require_matching(s.grid.height, f.height, "SPF/Flow grid/height", kFromTheSample);
  require_matching(s.grid.centre_x, f.axis_x, "SPF/Flow grid/centre x", kFromTheSample);
  require_matching(s.grid.centre_y, f.axis_y, "SPF/Flow grid/centre y", kFromTheSample);
  require_matching(s.production.well_radius, t.well_radius, "Sand production/well radius",
                   kFromTheSample);
  require_matching(s.production.well_x, f.axis_x, "Sand production/well axis x", kFromTheSample);
  require_matching(s.production.well_y, f.axis_y, "Sand production/well axis y", kFromTheSample);

  r.inner_radius = t.well_radius;
  r.outer_radius = f.outer_radius;
  r.height = f.height;
  r.viscosity = s.flow.viscosity;
  r.permeability_elastic = r.permeability_plastic = s.flow.permeability;
  s.checkpoint.parse_parameters(const_prm);
  return s;
}

void check_sanding(const dealii::ParameterHandler& prm) {
  read_sanding(prm);
}

/// Where the outer boundary of the profile is now: the servo wall of a cylinder, the inscribed
/// circle of a block.
double current_outer_radius(const dem::Simulation& sim, const dem::VesselWalls& walls,
                            const SampleFrame& frame) {
  if (walls.shape == dem::VesselShape::box)
    return frame.outer_radius;
  return sim.walls()[walls.outer].radius;
}

/// The horizontal section of the breakout maps: the whole height, centred on the well.
Section section_of(const SandingScene& scene) {
  const SampleFrame frame = frame_of(scene.material.packing.vessel);
  Section section;
  section.axis_x = frame.axis_x;
  section.axis_y = frame.axis_y;
  section.well_radius = scene.test.well_radius;
  return section;
}

/// What the outer wall imposes now; the hoop force balance needs rings from the hole to the
/// outer wall of a cylinder.
std::optional<RadialLoads> radial_loads(const SandingScene& scene, const dem::Simulation& sim,
                                        const dem::VesselWalls& walls) {
  std::optional<RadialLoads> loads;
  if (scene.material.packing.vessel.shape == dem::VesselShape::cylinder &&
      scene.test.profile_margin == 0.0) {
    const dem::Wall& outer = sim.walls()[walls.outer];
    loads = RadialLoads{outer.stress(), scene.test.well_radius, outer.radius};
  }
  return loads;
}

constexpr const char* kSandingSceneName = "spf-sanding";

/// What the closing log line reports of the dry state.
struct DryStateLog {
  double plastic_radius_dem = 0.0, plastic_radius_risnes = 0.0;
  double elastic_sigma_theta_max_error = 0.0;
};

// What a sanding run carries besides the engine, the flow, the coupling cycle, the production
// and the loading schedule (each a section of its own): from the preparation, the vessel's
// walls and the results of the sample and the dry state; from the coupling, the iteration table,
// the timing sums and whether it converged. It is the checkpoint's "scene" section, read first,
// so that a checkpoint of another scene or of a case with another layout is refused by name
// before anything else is restored.
struct SandingProgress : dem::Checkpointable {
  // What the case promises; a checkpoint must have been written under the same.
  bool expect_schedule = false;
  dem::VesselShape expect_shape = dem::VesselShape::cylinder;

  dem::VesselWalls walls;
  nlohmann::json results = nlohmann::json::object();  ///< of the preparation and dry state
  DryStateLog dry;
  CsvTable iterations;
  long coupling_steps = 0;  ///< DEM steps since the dry state: what checkpoints count
  bool converged = false;
  std::string last_change;  ///< the largest change of the last iteration, for the log
  double flow_seconds = 0.0, dem_seconds = 0.0, update_seconds = 0.0;

  std::string checkpoint_section() const override { return "scene"; }

  void save_checkpoint(dem::SectionWriter& out) const override {
    out.write_text("scene name", kSandingSceneName);
    out.write_integers("layout", {expect_schedule ? 1 : 0, static_cast<std::int64_t>(walls.shape),
                                  static_cast<std::int64_t>(iterations.columns.size())});
    dem::write_vessel_walls(out, walls);
    out.write_text("results", results.dump());
    out.write_reals("dry state", {dry.plastic_radius_dem, dry.plastic_radius_risnes,
                                  dry.elastic_sigma_theta_max_error});
    out.write_integers("counters", {coupling_steps, converged ? 1 : 0});
    out.write_reals("timings", {flow_seconds, dem_seconds, update_seconds});
    std::vector<double> rows;
    for (const auto& row : iterations.rows)
      rows.insert(rows.end(), row.begin(), row.end());
    out.write_reals("iterations", rows);
  }

  void load_checkpoint(const dem::SectionReader& in) override {
    check_layout(in);
    walls = dem::read_vessel_walls(in, expect_shape);
    try {
      results = nlohmann::json::parse(in.read_text("results"));
    } catch (const nlohmann::json::exception& e) {
      throw dem::CheckpointError(in.where() + "/results is not JSON: " + e.what());
    }
    const auto d = in.read_reals("dry state", 3);
    dry = {d[0], d[1], d[2]};
    const auto c = in.read_integers("counters", 2);
    coupling_steps = c[0];
    converged = c[1] != 0;
    const auto t = in.read_reals("timings", 3);
    flow_seconds = t[0];
    dem_seconds = t[1];
    update_seconds = t[2];
    const auto rows = in.read_reals("iterations");
    const std::size_t width = iterations.columns.size();
    if (rows.size() % width != 0)
      throw dem::CheckpointError(in.where() + "/iterations does not hold rows of " +
                                 std::to_string(width) + " columns");
    iterations.rows.clear();
    for (std::size_t k = 0; k < rows.size(); k += width)
      iterations.rows.emplace_back(rows.begin() + static_cast<long>(k),
                                   rows.begin() + static_cast<long>(k + width));
  }

 private:
  static std::string shape_name(std::int64_t shape) {
    switch (shape) {
      case static_cast<std::int64_t>(dem::VesselShape::box):
        return "box";
      case static_cast<std::int64_t>(dem::VesselShape::cylinder):
        return "cylinder";
      default:
        return "vessel shape " + std::to_string(shape);
    }
  }

  // The scene and the case's layout, each mismatch named.
  void check_layout(const dem::SectionReader& in) const {
    require_scene_name(in, kSandingSceneName);
    const auto layout = in.read_integers("layout", 3);
    if ((layout[0] != 0) != expect_schedule)
      throw dem::CheckpointError(
          in.where() + ": the checkpoint's run " +
          (layout[0] != 0 ? "follows a loading schedule" : "has no loading schedule") +
          ", this case " + (expect_schedule ? "has one" : "has none") +
          " (Loading schedule/steps)");
    if (layout[1] != static_cast<std::int64_t>(expect_shape))
      throw dem::CheckpointError(in.where() + ": the checkpoint's sample is a " +
                                 shape_name(layout[1]) + ", this case's a " +
                                 shape_name(static_cast<std::int64_t>(expect_shape)) +
                                 " (Packing/vessel)");
    if (layout[2] != static_cast<std::int64_t>(iterations.columns.size()))
      throw dem::CheckpointError(in.where() + ": the checkpoint's iteration table has " +
                                 std::to_string(layout[2]) + " columns, this version's " +
                                 std::to_string(iterations.columns.size()));
  }
};

/// 1-2. The sample (radius expansion, consolidation to the bonding stress, bonds, consolidation
/// to the far-field stresses), drilling and the dry equilibrium, and the dry state's reports.
void prepare_dry_state(const SandingScene& scene, dem::Simulation& sim,
                       dem::SandProduction& production, dem::SnapshotSeries& snapshots,
                       SandingProgress& state, RunContext& context) {
  const SandingTest& t = scene.test;
  const SampleFrame frame = frame_of(scene.material.packing.vessel);
  const bool isotropic_cylinder = scene.material.packing.vessel.shape == dem::VesselShape::cylinder;
  auto& res = context.results();

  const LoadedSample sample = prepare_loaded_sample(scene.material, t, sim, context);
  state.walls = sample.walls;
  const dem::VesselWalls& walls = state.walls;

  // 2. Drilling and the dry equilibrium under the far-field stresses.
  const auto t0 = std::chrono::steady_clock::now();
  const dem::DrillResult drilled = drill_well(frame, t, sim, context);
  hold_platens(sim, walls);
  set_lateral_targets(sim, walls, t.sigma_H, t.sigma_h);
  EquilibriumResult dry;
  {
    auto progress = context.progress("dry equilibrium", "steps", t.max_equilibrium_steps);
    dry = equilibrate(sim, production, t, progress);
    progress.finish();
  }
  context.timer().add("drilling and dry equilibrium", seconds_since(t0));
  context.log(std::string("dry equilibrium ") + (dry.converged ? "reached" : "NOT reached") +
              " after " + std::to_string(dry.steps) + " steps, unbalanced force ratio " +
              dem::format_number(dry.unbalanced_force_ratio));

  context.set_phase("dry state reports");
  snapshots.write_particles(sim.particles(), sim.time());
  const BreakCounts dry_breaks =
      write_breakout_map(context, "breakout_dry", "Bond breaks, dry (red tension, blue shear)",
                         sim.bonds(), section_of(scene));
  std::optional<RisnesSolution> dry_reference;
  if (isotropic_cylinder) {
    RisnesInput in = scene.reference;
    in.outer_effective_radial_stress = lateral_stress_H(sim, walls);
    in.outer_pressure = in.inner_pressure = 0.0;
    dry_reference.emplace(in);
  }
  const ProfileComparison dry_cmp = report_profile(
      context, "profile_dry", "Stresses around the hole, dry",
      measure_profile(sim, frame, current_outer_radius(sim, walls, frame), t, nullptr),
      dry_reference, radial_loads(scene, sim, walls));
  state.dry = {dry_cmp.plastic_radius_dem, dry_cmp.plastic_radius_risnes,
               dry_cmp.elastic_sigma_theta_max_error};
  res["dry"] = to_json(dry_cmp, isotropic_cylinder);
  res["dry"]["equilibrium_converged"] = dry.converged;
  res["dry"]["bond_breaks_tension"] = dry_breaks.tension;
  res["dry"]["bond_breaks_shear"] = dry_breaks.shear;
  res["grains"] = sample.n_grains;
  res["bonds"] = sample.n_bonds;
  res["drilled_grains"] = drilled.n_removed;
  res["consolidation_converged"] = sample.consolidated;
}

/// "largest change 0.12 (permeability) at block (0, 3, 0) [r, theta, z]": what keeps an SPF
/// iteration from converging, and where.
std::string describe_change(const spf::UpdateChange& c, const spf::CylindricalGrid& grid) {
  std::string where;
  if (c.largest != spf::UpdateChange::Quantity::none) {
    const auto ijk = grid.block_ijk(c.block);
    where = " at block (" + std::to_string(ijk[0]) + ", " + std::to_string(ijk[1]) + ", " +
            std::to_string(ijk[2]) + ") [r, theta, z]";
  }
  return "largest change " + dem::format_number(c.max()) + " (" +
         spf::UpdateChange::name(c.largest) + ")" + where;
}

/// 3. SPF: flow on the grid, seepage forces, N DEM steps with production, update; repeat. A
/// checkpoint is written at the start (the dry state, when checkpoints are on) and after every
/// coupling iteration at which an interval has passed, where the sections hold everything; a
/// resumed run starts here from the restored sections.
void run_coupling(const SandingScene& scene, dem::Simulation& sim, dem::SandProduction& production,
                  dem::SnapshotSeries& snapshots, SandingProgress& state,
                  Checkpointer& checkpointer, RunContext& context) {
  const SandingTest& t = scene.test;
  spf::DarcyFlow flow(scene.grid, scene.flow);
  spf::SpfCycle cycle(sim, flow, scene.permeability, scene.cycle);
  cycle.set_dem_stepper([&](dem::Simulation& s, long n) { production.step(s, n); });
  std::optional<spf::LoadingSchedule> schedule;
  if (scene.schedule)
    schedule.emplace(*scene.schedule, sim.time(), production.cumulative_mass());

  std::vector<dem::Checkpointable*> sections = {&state,      &sim,   &flow,
                                                &production, &cycle, &snapshots};
  if (schedule)
    sections.push_back(&*schedule);
  const std::vector<const dem::Checkpointable*> saved(sections.begin(), sections.end());
  if (checkpointer.resuming()) {
    checkpointer.restore(sections);
    context.results() = state.results;
  } else {
    context.set_phase("SPF initialisation (measurement spheres of the flow grid)");
    cycle.initialise();
    state.results = context.results();
    if (scene.checkpoint.enabled())
      checkpointer.write(0, sim.time(), saved);  // a resumed run never repeats the preparation
  }

  auto record = [&](const spf::IterationReport& r, double p0, double sH) {
    state.flow_seconds += r.flow_seconds;
    state.dem_seconds += r.dem_seconds;
    state.update_seconds += r.update_seconds;
    state.coupling_steps += scene.cycle.dem_steps;
    state.iterations.rows.push_back(
        {static_cast<double>(state.iterations.rows.size() + 1), sim.time(), r.fluxes.well,
         r.change.max(), production.cumulative_mass(), r.flow_seconds, r.dem_seconds,
         r.update_seconds, p0, sH, static_cast<double>(r.change.block)});
    state.last_change = describe_change(r.change, flow.grid());
    context.log("SPF iteration " + std::to_string(state.iterations.rows.size()) + ": " +
                state.last_change);
  };
  const auto t0 = std::chrono::steady_clock::now();
  if (schedule) {
    auto progress = context.progress("loading schedule", "steps",
                                     static_cast<long>(scene.schedule->steps.size()));
    while (!schedule->finished()) {
      const spf::LoadStep step = schedule->current();
      set_lateral_targets(sim, state.walls, step.sigma_H, step.sigma_h);
      flow.set_outer_pressure(step.outer_pressure);

      const spf::IterationReport r = cycle.iterate();
      record(r, step.outer_pressure, step.sigma_H);
      if (schedule->record(sim.time(), production.cumulative_mass()))
        progress.update(static_cast<long>(schedule->current_index()));
      checkpointer.maybe_write(state.coupling_steps, sim.time(), saved);
    }
    progress.finish();
  } else {
    auto progress = context.progress("SPF iterations", "iterations", scene.cycle.max_iterations);
    while (static_cast<int>(state.iterations.rows.size()) < scene.cycle.max_iterations &&
           !state.converged) {
      const spf::IterationReport r = cycle.iterate();
      record(r, scene.flow.outer_pressure, t.sigma_H);
      state.converged = r.converged;
      progress.update(static_cast<long>(state.iterations.rows.size()));
      checkpointer.maybe_write(state.coupling_steps, sim.time(), saved);
    }
    progress.finish();
  }
  context.log("SPF coupling: " + dem::format_number(seconds_since(t0)) + " s in this run");

  auto& res = context.results();
  if (schedule) {
    nlohmann::json steps = nlohmann::json::array();
    for (std::size_t k = 0; k < schedule->outcomes().size(); ++k) {
      const spf::StepOutcome& o = schedule->outcomes()[k];
      const spf::LoadStep& s = scene.schedule->steps[k];
      steps.push_back({{"sigma_H_Pa", s.sigma_H},
                       {"sigma_h_Pa", s.sigma_h},
                       {"outer_pressure_Pa", s.outer_pressure},
                       {"start_s", o.start},
                       {"end_s", o.end},
                       {"produced_sand_kg", o.produced_mass},
                       {"ended", o.ended_by == spf::StepEnd::steady ? "steady" : "duration"}});
    }
    res["schedule"] = steps;
  }
  context.timer().add("SPF flow solves", state.flow_seconds);
  context.timer().add("SPF DEM steps", state.dem_seconds);
  context.timer().add("SPF permeability updates", state.update_seconds);
  context.write_csv("spf_iterations.csv", state.iterations);
  const double total = state.flow_seconds + state.dem_seconds + state.update_seconds;
  const auto& rows = state.iterations.rows;
  res["flow"] = {{"iterations", rows.size()},
                 {"converged", state.converged},
                 {"flow_solve_fraction", total > 0.0 ? state.flow_seconds / total : 0.0},
                 {"flow_seconds", state.flow_seconds},
                 {"dem_seconds", state.dem_seconds},
                 {"well_inflow_m3_per_s", rows.empty() ? 0.0 : rows.back()[2]}};
  context.log("SPF: " + std::to_string(rows.size()) + " iterations" +
              (scene.schedule ? ""
                              : (state.converged ? ", converged"
                                                 : ", NOT converged (" + state.last_change + ")")) +
              "; flow solves take " + dem::format_number(100.0 * state.flow_seconds / total) +
              " % of the coupled time");

  const bool isotropic_cylinder = scene.material.packing.vessel.shape == dem::VesselShape::cylinder;
  std::optional<RisnesSolution> flow_reference;
  if (isotropic_cylinder && !scene.schedule) {
    RisnesInput in = scene.reference;
    in.outer_effective_radial_stress = lateral_stress_H(sim, state.walls);
    in.outer_pressure = scene.flow.outer_pressure;
    in.inner_pressure = scene.flow.well_pressure;
    flow_reference.emplace(in);
  }
  const ProfileComparison flow_cmp = report_profile(
      context, "profile_flow", "Stresses around the hole, with flow",
      measure_profile(
          sim, frame_of(scene.material.packing.vessel),
          current_outer_radius(sim, state.walls, frame_of(scene.material.packing.vessel)), t,
          &flow),
      flow_reference, radial_loads(scene, sim, state.walls));
  res["with_flow"] = to_json(flow_cmp, flow_reference.has_value());
  const BreakCounts final_breaks = write_breakout_map(
      context, "breakout_final", "Bond breaks after flow (red tension, blue shear)", sim.bonds(),
      section_of(scene));
  res["with_flow"]["bond_breaks_tension"] = final_breaks.tension;
  res["with_flow"]["bond_breaks_shear"] = final_breaks.shear;

  snapshots.write_particles(sim.particles(), sim.time());
}

void run_sanding(const dealii::ParameterHandler& prm, RunContext& context) {
  const SandingScene scene = read_sanding(prm);
  const SandingTest& t = scene.test;
  dem::Simulation sim;
  scene.material.apply_to(sim);
  sim.set_threads(t.threads);
  dem::SandProduction production(scene.production);
  dem::SnapshotSeries snapshots(context.output_dir() / "particles", "particles");
  Checkpointer checkpointer(context, scene.checkpoint);
  SandingProgress state;
  state.expect_schedule = scene.schedule.has_value();
  state.expect_shape = scene.material.packing.vessel.shape;
  state.iterations.columns = {
      "iteration [1]",       "time [s]",       "well inflow [m^3/s]",     "largest change [1]",
      "produced sand [kg]",  "flow solve [s]", "DEM steps [s]",           "update [s]",
      "outer pressure [Pa]", "Sigma H [Pa]",   "largest change block [1]"};

  if (checkpointer.resuming() && !t.flow)
    throw dem::CheckpointError(
        "a case without flow (Sanding test/flow = false) writes no "
        "checkpoints; there is nothing to resume");
  if (!checkpointer.resuming())
    prepare_dry_state(scene, sim, production, snapshots, state, context);
  if (t.flow)
    run_coupling(scene, sim, production, snapshots, state, checkpointer, context);

  auto& res = context.results();
  write_sand_production(context, production, sim.time());
  std::size_t remaining = 0;
  for (std::size_t i = 0; i < sim.particles().size(); ++i)
    remaining += sim.particles().is_removed(i) ? 0 : 1;
  res["grains_remaining"] = remaining;
  context.log("particles for ParaView: " + snapshots.xdmf_path().string());
  if (scene.material.packing.vessel.shape == dem::VesselShape::cylinder)
    context.log("dry plastic radius: DEM " + dem::format_number(state.dry.plastic_radius_dem) +
                " m (sigma_theta peak), Risnes " +
                dem::format_number(state.dry.plastic_radius_risnes) + " m; elastic-zone " +
                "sigma_theta error max " +
                dem::format_number(100.0 * state.dry.elastic_sigma_theta_max_error) + " %");
}

}  // namespace

std::vector<Scene> spf_scenes() {
  return {{"spf-sanding",
           "bonded DEM cylinder or block, drilled, with Darcy flow, seepage forces and sand "
           "production (SPF)",
           declare_sanding, run_sanding, check_sanding}};
}

}  // namespace sandbridge::bridge
