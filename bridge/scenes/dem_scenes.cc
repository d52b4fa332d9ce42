// DEM scenes: a random sample consolidated by servo walls to a target stress (the first stage
// of every thesis test), optionally bonded and held at that stress, reporting the wall stresses,
// the unbalanced-force ratio and what a central measurement sphere sees. Checkpoints at a set
// interval let `sandbridge run --resume` continue either phase where it stopped.

#include <deal.II/base/parameter_handler.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "bridge/input/dem_schema.h"
#include "bridge/run/checkpointer.h"
#include "bridge/run/run_context.h"
#include "bridge/scenes/scene.h"
#include "dem/core/simulation.h"
#include "dem/io/particle_fields.h"
#include "dem/io/particle_snapshot.h"
#include "dem/measure/measurement.h"
#include "dem/packing/box_sample.h"

namespace sandbridge::bridge {

namespace {

dem::ParameterSchema consolidation_schema() {
  dem::ParameterSchema schema;
  dem::ContactParameters::declare_parameters(schema);
  dem::IntegrationParameters::declare_parameters(schema);
  dem::NeighborList::declare_parameters(schema);
  dem::BoxConsolidationParameters::declare_parameters(schema);
  dem::BondParameters::declare_parameters(schema);
  schema.enter_subsection("Hold");
  schema.declare_integer("steps", 0, 0, 1000000000,
                         "Steps cycled after consolidation with the servo walls kept at the "
                         "target stresses; 0 ends the run at consolidation.");
  schema.declare_bool("bond the sample", false,
                      "Whether the consolidated sample's contacts receive parallel bonds "
                      "(subsection Parallel bond) before the hold.");
  schema.declare_integer("bond seed", 1, 0, 2147483647,
                         "Seed of the degree of bonding and bond radius draws.");
  schema.leave_subsection();
  return schema;
}

void declare_consolidation(dealii::ParameterHandler& prm) {
  declare_schema(consolidation_schema(), prm);
  CheckpointParameters::declare_parameters(prm);
}

struct HoldParameters {
  long steps = 0;
  bool bond = false;
  std::uint64_t bond_seed = 1;
};

struct ConsolidationScene {
  dem::ContactParameters contact;
  dem::IntegrationParameters integration;
  dem::NeighborList neighbors;
  dem::BoxConsolidationParameters box;
  dem::BondParameters bonds;
  HoldParameters hold;
  CheckpointParameters checkpoint;
};

ConsolidationScene read_consolidation(const dealii::ParameterHandler& prm) {
  const dem::ParameterValues values = values_of_schema(consolidation_schema(), prm);
  ConsolidationScene s;
  s.contact.parse_parameters(values);
  s.integration.parse_parameters(values);
  s.neighbors.parse_parameters(values);
  s.box.parse_parameters(values);
  s.bonds.parse_parameters(values);
  dem::ParameterValues v = values;
  v.enter_subsection("Hold");
  s.hold.steps = v.get_integer("steps");
  s.hold.bond = v.get_bool("bond the sample");
  s.hold.bond_seed = static_cast<std::uint64_t>(v.get_integer("bond seed"));
  s.checkpoint.parse_parameters(prm);
  return s;
}

void check_consolidation(const dealii::ParameterHandler& prm) {
  const ConsolidationScene s = read_consolidation(prm);
  dem::check_time_step_for_grains(s.integration, s.contact, s.box.sample.radius_min,
                                  s.box.sample.density);
}

enum class ConsolidationPhase : std::int64_t { consolidation = 0, hold = 1, done = 2 };

// Where the scene is within its phases, everything its loops need to continue mid-phase after a
// restart: the phase, the steps done in each, the history rows so far and the last result.
struct ConsolidationProgress : dem::Checkpointable {
  ConsolidationPhase phase = ConsolidationPhase::consolidation;
  std::size_t first_wall = 0;
  long consolidation_steps = 0;
  long hold_steps = 0;
  long history_rows_since_snapshot = 0;
  bool consolidated = false;  ///< whether the consolidation phase met its tolerances
  bool bonded = false;
  long bonds_created = 0;
  dem::ConsolidationResult result;
  CsvTable history;

  std::string checkpoint_section() const override { return "scene"; }
  void save_checkpoint(dem::SectionWriter& out) const override {
    out.write_integers(
        "counters", {static_cast<std::int64_t>(phase), static_cast<std::int64_t>(first_wall),
                     consolidation_steps, hold_steps, history_rows_since_snapshot, bonded ? 1 : 0,
                     bonds_created, result.converged ? 1 : 0, result.steps, consolidated ? 1 : 0});
    std::vector<double> last = {result.unbalanced_force_ratio};
    last.insert(last.end(), result.wall_stress.begin(), result.wall_stress.end());
    out.write_reals("result", last);
    std::vector<double> rows;
    for (const auto& row : history.rows)
      rows.insert(rows.end(), row.begin(), row.end());
    out.write_reals("history", rows);
  }
  void load_checkpoint(const dem::SectionReader& in) override {
    const auto c = in.read_integers("counters", 10);
    if (c[0] < 0 || c[0] > static_cast<std::int64_t>(ConsolidationPhase::done))
      throw dem::CheckpointError(in.where() + ": phase " + std::to_string(c[0]) + " is unknown");
    phase = static_cast<ConsolidationPhase>(c[0]);
    first_wall = static_cast<std::size_t>(c[1]);
    consolidation_steps = c[2];
    hold_steps = c[3];
    history_rows_since_snapshot = c[4];
    bonded = c[5] != 0;
    bonds_created = c[6];
    result.converged = c[7] != 0;
    result.steps = c[8];
    consolidated = c[9] != 0;
    const auto last = in.read_reals("result", 7);
    result.unbalanced_force_ratio = last[0];
    std::copy(last.begin() + 1, last.end(), result.wall_stress.begin());
    const auto rows = in.read_reals("history");
    const std::size_t width = history.columns.size();
    if (rows.size() % width != 0)
      throw dem::CheckpointError(in.where() + "/history does not hold rows of " +
                                 std::to_string(width) + " columns");
    history.rows.clear();
    for (std::size_t k = 0; k < rows.size(); k += width)
      history.rows.emplace_back(rows.begin() + static_cast<long>(k),
                                rows.begin() + static_cast<long>(k + width));
  }
};

// The servo and convergence check run every 100 steps (consolidate_box); history rows are
// taken every 2000 steps and particle snapshots every 10 rows.
constexpr long check_interval = 100;
constexpr long history_interval = 2000;
constexpr long rows_per_snapshot = 10;

void add_history_row(const dem::Simulation& sim, ConsolidationProgress& state) {
  const auto& w = sim.walls();
  const dem::EnergyBudget& e = sim.energy();
  const std::size_t f = state.first_wall;
  state.history.rows.push_back(
      {static_cast<double>(state.consolidation_steps + state.hold_steps), sim.time(),
       0.5 * (w[f].stress() + w[f + 1].stress()), 0.5 * (w[f + 2].stress() + w[f + 3].stress()),
       0.5 * (w[f + 4].stress() + w[f + 5].stress()), state.result.unbalanced_force_ratio,
       2.0 * static_cast<double>(sim.statistics().n_contacts) /
           static_cast<double>(sim.particles().size()),
       e.external_work, e.strain, e.kinetic, e.friction, e.contact_damping + e.local_damping,
       e.balance_error()});
}

void run_consolidation(const dealii::ParameterHandler& prm, RunContext& context) {
  ConsolidationScene scene = read_consolidation(prm);
  dem::Simulation sim;
  sim.contact() = scene.contact;
  sim.integration() = scene.integration;
  sim.neighbors() = scene.neighbors;

  ConsolidationProgress state;
  state.history.columns = {"step [1]",
                           "time [s]",
                           "sigma_x [Pa]",
                           "sigma_y [Pa]",
                           "sigma_z [Pa]",
                           "unbalanced force ratio [1]",
                           "contacts per particle [1]",
                           "boundary work [J]",
                           "strain energy [J]",
                           "kinetic energy [J]",
                           "friction loss [J]",
                           "damping loss [J]",
                           "energy balance error [1]"};
  // Snapshots for ParaView: the sample as placed, every 20,000 steps, and at the end, with the
  // per-particle contact force, stress and bonded neighbours; the broken bonds so far as their
  // own point set.
  dem::SnapshotSeries snapshots(context.output_dir() / "particles", "particles");
  dem::SnapshotSeries broken_bonds(context.output_dir() / "particles", "broken_bonds");
  const auto snapshot = [&] {
    auto scope = context.timer().scope("snapshots");
    snapshots.write_particles(sim.particles(), sim.time(), dem::particle_fields(sim));
    if (!sim.bonds().breaks.empty())
      dem::write_broken_bonds(broken_bonds, sim, sim.time());
  };
  Checkpointer checkpointer(context, scene.checkpoint);
  const std::vector<const dem::Checkpointable*> sections = {&sim, &state, &snapshots,
                                                            &broken_bonds};

  if (checkpointer.resuming()) {
    checkpointer.restore({&sim, &state, &snapshots, &broken_bonds});
  } else {
    const auto t0 = std::chrono::steady_clock::now();
    dem::add_random_spheres_in_box(sim, scene.box.sample);
    state.first_wall = dem::add_box_walls(sim, scene.box.sample.lower, scene.box.sample.upper,
                                          scene.box.wall_stiffness, scene.box.wall_friction);
    for (std::size_t k = 0; k < 6; ++k)
      sim.walls()[state.first_wall + k].servo_max_velocity =
          scene.box.equilibrium.servo_max_velocity;
    sim.setup();
    // The energy budget from the first step: the walls' work against what the sample stores
    // and dissipates (a restored run carries it on from its checkpoint).
    sim.enable_energy(true);
    context.timer().add(
        "sample", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    snapshot();
  }
  context.log("DEM box consolidation: " + std::to_string(sim.particles().size()) +
              " spheres, contact law " + sim.contact().law_name + ", time step " +
              std::to_string(sim.time_step()) + " s");

  const auto t1 = std::chrono::steady_clock::now();
  if (state.phase == ConsolidationPhase::consolidation) {
    auto progress = context.progress("consolidation", "steps", scene.box.equilibrium.max_steps);
    while (state.phase == ConsolidationPhase::consolidation) {
      const long n =
          std::min(check_interval, scene.box.equilibrium.max_steps - state.consolidation_steps);
      state.result = dem::consolidate_box(sim, state.first_wall, scene.box.target_stress,
                                          scene.box.equilibrium.stress_tolerance,
                                          scene.box.equilibrium.unbalanced_force_tolerance, n);
      state.consolidation_steps += state.result.steps;
      progress.update(state.consolidation_steps);
      const bool last =
          state.result.converged || state.consolidation_steps >= scene.box.equilibrium.max_steps;
      if (last || state.consolidation_steps % history_interval == 0) {
        add_history_row(sim, state);
        if (!last && ++state.history_rows_since_snapshot % rows_per_snapshot == 0)
          snapshot();
      }
      if (last) {
        state.consolidated = state.result.converged;
        state.phase = scene.hold.steps > 0 ? ConsolidationPhase::hold : ConsolidationPhase::done;
      }
      checkpointer.maybe_write(sim.n_steps(), sim.time(), sections);
    }
    progress.finish();
    context.log(std::string(state.consolidated ? "converged" : "NOT converged") + " after " +
                std::to_string(state.consolidation_steps) + " steps; unbalanced force ratio " +
                std::to_string(state.result.unbalanced_force_ratio));
  }

  if (state.phase == ConsolidationPhase::hold) {
    if (scene.hold.bond && !state.bonded) {
      state.bonds_created = static_cast<long>(sim.bond_contacts(scene.bonds, scene.hold.bond_seed));
      state.bonded = true;
      context.log("bonded " + std::to_string(state.bonds_created) + " contacts");
    }
    auto progress = context.progress("hold", "steps", scene.hold.steps);
    while (state.phase == ConsolidationPhase::hold) {
      // The servo keeps the walls at their targets; a zero force tolerance never counts as
      // converged, so exactly n steps are cycled.
      const long n = std::min(check_interval, scene.hold.steps - state.hold_steps);
      state.result = dem::consolidate_box(sim, state.first_wall, scene.box.target_stress,
                                          scene.box.equilibrium.stress_tolerance, 0.0, n);
      state.hold_steps += state.result.steps;
      progress.update(state.hold_steps);
      const bool last = state.hold_steps >= scene.hold.steps;
      if (last || state.hold_steps % history_interval == 0) {
        add_history_row(sim, state);
        if (!last && ++state.history_rows_since_snapshot % rows_per_snapshot == 0)
          snapshot();
      }
      if (last)
        state.phase = ConsolidationPhase::done;
      checkpointer.maybe_write(sim.n_steps(), sim.time(), sections);
    }
    progress.finish();
  }
  snapshot();
  context.log("particles for ParaView: " + snapshots.xdmf_path().string() + " (" +
              std::to_string(snapshots.n_snapshots()) + " snapshots)");
  if (broken_bonds.n_snapshots() > 0)
    context.log("broken bonds for ParaView: " + broken_bonds.xdmf_path().string());
  context.timer().add("cycling",
                      std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count());
  context.write_csv("consolidation_history.csv", state.history);

  const auto& w = sim.walls();
  const std::size_t first = state.first_wall;
  const dem::ConsolidationResult& r = state.result;
  const dem::Vec3 lo{w[first].point.x, w[first + 2].point.y, w[first + 4].point.z};
  const dem::Vec3 hi{w[first + 1].point.x, w[first + 3].point.y, w[first + 5].point.z};
  const double radius = 0.4 * std::min({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
  const dem::Measurement m = dem::measure(sim, {0.5 * (lo + hi), radius});
  auto& res = context.results();
  res["converged"] = state.consolidated;
  res["steps"] = state.consolidation_steps;
  res["hold_steps"] = state.hold_steps;
  res["time_s"] = sim.time();
  res["unbalanced_force_ratio"] = r.unbalanced_force_ratio;
  res["wall_stress_Pa"] = {r.wall_stress[0], r.wall_stress[1], r.wall_stress[2],
                           r.wall_stress[3], r.wall_stress[4], r.wall_stress[5]};
  res["bonds_created"] = state.bonds_created;
  res["bonds_intact"] = sim.bonds().n_intact();
  res["bonds_broken"] = sim.bonds().breaks.size();
  res["measurement_porosity"] = m.porosity;
  res["measurement_coordination"] = m.coordination;
  res["measurement_stress_Pa"] = {m.stress[0], m.stress[4], m.stress[8]};
  res["measurement_particles"] = m.n_particles;
  const dem::EnergyBudget& e = sim.energy();
  res["energy_J"] = {{"boundary_work", e.external_work},
                     {"strain", e.strain},
                     {"kinetic", e.kinetic},
                     {"friction", e.friction},
                     {"damping", e.contact_damping + e.local_damping},
                     {"balance_error", e.balance_error()}};
  context.log("energy: boundary work " + dem::format_number(e.external_work) + " J, stored " +
              dem::format_number(e.strain + e.kinetic) + " J, dissipated " +
              dem::format_number(e.friction + e.contact_damping + e.local_damping) +
              " J, balance error " + dem::format_number(e.balance_error()));
  context.log("measurement sphere porosity " + std::to_string(m.porosity) + ", mean stress " +
              std::to_string(m.mean_stress()) + " Pa");

  PlotSpec plot;
  plot.title = "Servo consolidation of a DEM box";
  plot.xlabel = "step";
  plot.ylabel = "wall stress [Pa]";
  plot.series = {{"consolidation_history.csv", "step [1]", "sigma_x [Pa]", "x walls", "-"},
                 {"consolidation_history.csv", "step [1]", "sigma_y [Pa]", "y walls", "-"},
                 {"consolidation_history.csv", "step [1]", "sigma_z [Pa]", "z walls", "-"}};
  context.plot("consolidation_history", plot);
}

}  // namespace

std::vector<Scene> dem_scenes() {
  return {{"dem-box-consolidation",
           "DEM sample in a box of servo walls consolidated to a target stress",
           declare_consolidation, run_consolidation, check_consolidation}};
}

}  // namespace sandbridge::bridge
