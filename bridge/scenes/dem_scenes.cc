// DEM scenes: a random sample consolidated by servo walls to a target stress (the first stage
// of every thesis test), reporting the wall stresses, the unbalanced-force ratio and what a
// central measurement sphere sees.

#include <deal.II/base/parameter_handler.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "bridge/input/dem_schema.h"
#include "bridge/run/run_context.h"
#include "bridge/scenes/scene.h"
#include "dem/core/simulation.h"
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
  return schema;
}

void declare_consolidation(dealii::ParameterHandler& prm) {
  declare_schema(consolidation_schema(), prm);
}

struct ConsolidationScene {
  dem::ContactParameters contact;
  dem::IntegrationParameters integration;
  dem::NeighborList neighbors;
  dem::BoxConsolidationParameters box;
};

ConsolidationScene read_consolidation(const dealii::ParameterHandler& prm) {
  const dem::ParameterValues values = values_of_schema(consolidation_schema(), prm);
  ConsolidationScene s;
  s.contact.parse_parameters(values);
  s.integration.parse_parameters(values);
  s.neighbors.parse_parameters(values);
  s.box.parse_parameters(values);
  return s;
}

void check_consolidation(const dealii::ParameterHandler& prm) {
  read_consolidation(prm);
}

void run_consolidation(const dealii::ParameterHandler& prm, RunContext& context) {
  ConsolidationScene scene = read_consolidation(prm);
  dem::Simulation sim;
  sim.contact() = scene.contact;
  sim.integration() = scene.integration;
  sim.neighbors() = scene.neighbors;
  const auto t0 = std::chrono::steady_clock::now();
  dem::add_random_spheres_in_box(sim, scene.box.sample);
  const std::size_t first = dem::add_box_walls(sim, scene.box.sample.lower, scene.box.sample.upper,
                                               scene.box.wall_stiffness, scene.box.wall_friction);
  for (std::size_t k = 0; k < 6; ++k)
    sim.walls()[first + k].servo_max_velocity = scene.box.servo_max_velocity;
  sim.setup();
  context.timer().add("sample",
                      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  context.log("DEM box consolidation: " + std::to_string(sim.particles().size()) +
              " spheres, contact law " + sim.contact().law_name + ", time step " +
              std::to_string(sim.time_step()) + " s");

  CsvTable history;
  history.columns = {"step [1]",
                     "time [s]",
                     "sigma_x [Pa]",
                     "sigma_y [Pa]",
                     "sigma_z [Pa]",
                     "unbalanced force ratio [1]",
                     "contacts per particle [1]"};
  // Snapshots for ParaView: the sample as placed, every 20,000 steps, and as consolidated.
  dem::SnapshotSeries snapshots(context.output_dir() / "particles", "particles");
  const auto snapshot = [&] {
    auto scope = context.timer().scope("snapshots");
    snapshots.write_particles(sim.particles(), sim.time());
  };
  snapshot();
  const long chunk = 2000;
  const long chunks_per_snapshot = 10;
  long n_chunks = 0;
  dem::ConsolidationResult r;
  auto progress = context.progress("consolidation", "steps", scene.box.max_steps);
  const auto t1 = std::chrono::steady_clock::now();
  long done = 0;
  while (done < scene.box.max_steps) {
    const long n = std::min(chunk, scene.box.max_steps - done);
    r = dem::consolidate_box(sim, first, scene.box.target_stress, scene.box.stress_tolerance,
                             scene.box.unbalanced_force_tolerance, n);
    done += r.steps;
    progress.update(done);
    const auto& w = sim.walls();
    history.rows.push_back(
        {static_cast<double>(done), sim.time(), 0.5 * (w[first].stress() + w[first + 1].stress()),
         0.5 * (w[first + 2].stress() + w[first + 3].stress()),
         0.5 * (w[first + 4].stress() + w[first + 5].stress()), r.unbalanced_force_ratio,
         2.0 * static_cast<double>(sim.statistics().n_contacts) /
             static_cast<double>(sim.particles().size())});
    if (r.converged)
      break;
    if (++n_chunks % chunks_per_snapshot == 0)
      snapshot();
  }
  progress.finish();
  snapshot();
  context.log("particles for ParaView: " + snapshots.xdmf_path().string() + " (" +
              std::to_string(snapshots.n_snapshots()) + " snapshots)");
  context.timer().add("cycling",
                      std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count());
  context.write_csv("consolidation_history.csv", history);

  const auto& w = sim.walls();
  const dem::Vec3 lo{w[first].point.x, w[first + 2].point.y, w[first + 4].point.z};
  const dem::Vec3 hi{w[first + 1].point.x, w[first + 3].point.y, w[first + 5].point.z};
  const double radius = 0.4 * std::min({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
  const dem::Measurement m = dem::measure(sim, {0.5 * (lo + hi), radius});
  auto& res = context.results();
  res["converged"] = r.converged;
  res["steps"] = done;
  res["unbalanced_force_ratio"] = r.unbalanced_force_ratio;
  res["wall_stress_Pa"] = {r.wall_stress[0], r.wall_stress[1], r.wall_stress[2],
                           r.wall_stress[3], r.wall_stress[4], r.wall_stress[5]};
  res["measurement_porosity"] = m.porosity;
  res["measurement_coordination"] = m.coordination;
  res["measurement_stress_Pa"] = {m.stress[0], m.stress[4], m.stress[8]};
  res["measurement_particles"] = m.n_particles;
  context.log(std::string(r.converged ? "converged" : "NOT converged") + " after " +
              std::to_string(done) + " steps; unbalanced force ratio " +
              std::to_string(r.unbalanced_force_ratio) + "; measurement sphere porosity " +
              std::to_string(m.porosity) + ", mean stress " + std::to_string(m.mean_stress()) +
              " Pa");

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
