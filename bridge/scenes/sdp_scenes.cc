// SDP scenes (thesis chapter 4): isotropic undrained compression of a box sample against
// Skempton's B, and the oedometer consolidation with prescribed Terzaghi targets. Each writes
// its history as CSV, plots it beside the closed form, and reports the errors.
//
// The oedometer checkpoints (subsection Checkpoint, off by default) with the prescribed Terzaghi
// targets: once after the preparation (seated sample, drained increment, calibration, undrained
// load), then after each time factor at which an interval of DEM steps or seconds has passed;
// `sandbridge run --resume DIR` continues at the next time factor and ends with the outputs of
// an uninterrupted run.

#include <deal.II/base/parameter_handler.h>

#include <chrono>
#include <cmath>
#include <string>

#include "bridge/input/dem_schema.h"
#include "bridge/run/checkpointer.h"
#include "bridge/run/run_context.h"
#include "bridge/scenes/scene.h"
#include "bridge/scenes/sdp_rigs/oedometer.h"
#include "bridge/scenes/sdp_rigs/undrained_compression.h"
#include "dem/core/parameters.h"

namespace sandbridge::bridge {

namespace {

// ---- Isotropic undrained compression --------------------------------------------------------

dem::ParameterSchema undrained_schema() {
  dem::ParameterSchema schema;
  sdp::UndrainedCompressionParameters::declare_parameters(schema);
  return schema;
}

void declare_undrained(dealii::ParameterHandler& prm) {
  declare_schema(undrained_schema(), prm);
}

sdp::UndrainedCompressionParameters read_undrained(const dealii::ParameterHandler& prm) {
  sdp::UndrainedCompressionParameters q;
  q.parse_parameters(values_of_schema(undrained_schema(), prm));
  return q;
}

void check_undrained(const dealii::ParameterHandler& prm) {
  read_undrained(prm);
}

void run_undrained(const dealii::ParameterHandler& prm, RunContext& context) {
  const sdp::UndrainedCompressionParameters q = read_undrained(prm);
  context.log("SDP isotropic undrained compression, " + q.packing + " packing, 0 to " +
              dem::format_number(q.maximum_stress * 1e-6) + " MPa");
  auto progress = context.progress("undrained compression", "%", 100);
  const auto t0 = std::chrono::steady_clock::now();
  const sdp::UndrainedCompressionResult r =
      sdp::run_undrained_compression(q, [&](const std::string&, double fraction) {
        progress.update(static_cast<long>(100 * fraction));
      });
  progress.finish();
  context.timer().add("cycling",
                      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());

  CsvTable table;
  table.columns = {"total stress [Pa]",
                   "volumetric strain [1]",
                   "pore pressure water elements [Pa]",
                   "pore pressure void change [Pa]",
                   "pore pressure K_f ln(Vp0/Vp) [Pa]",
                   "Skempton B dsigma [Pa]",
                   "eps_v / (n0 C_w) [Pa]",
                   "mean effective stress [Pa]",
                   "virtual water modulus [Pa]",
                   "steps [1]",
                   "water stiffness updates in the step [1]"};
  table.rows.push_back({0, 0, 0, 0, 0, 0, 0, 0, r.calibrated_modulus, 0, 0});
  for (const auto& s : r.steps)
    table.rows.push_back({s.total_stress, s.volumetric_strain, s.pore_pressure, s.void_pressure,
                          s.void_pressure_exact, s.skempton, s.strain_closed_form,
                          s.effective_stress, s.virtual_modulus, static_cast<double>(s.steps),
                          static_cast<double>(s.updates_within)});
  for (std::size_t k = 0; k < r.steps.size(); ++k)
    if (r.steps[k].following_diverged)
      context.log("warning: undrained step " + std::to_string(k + 1) +
                  ": the water elements could not follow the pore volume (the updates within "
                  "the step would raise E_w more than tenfold: the grains rearrange)");
  for (const std::string& stage : r.unconverged_stages)
    context.log("warning: not in equilibrium at the end of the " + stage);
  context.write_csv("undrained_compression.csv", table);

  auto& res = context.results();
  res["packing"] = q.packing;
  res["particles"] = r.n_particles;
  res["converged"] = r.converged;
  res["stages_not_in_equilibrium"] = r.unconverged_stages;
  res["seated_porosity"] = r.seated_porosity;
  res["skeleton_compressibility_per_Pa"] = r.skeleton_compressibility;
  res["skempton_B"] = r.skempton_b;
  res["calibrated_virtual_water_modulus_Pa"] = r.calibrated_modulus;
  res["time_step_solid_s"] = r.time_step_solid;
  res["time_step_with_water_s"] = r.time_step_water;
  res["max_error_against_B_dsigma"] = r.error_against_stress;
  res["max_error_against_eps_v_over_n0_Cw"] = r.error_against_strain;
  context.log("n0 = " + dem::format_number(r.seated_porosity) +
              ", C_s = " + dem::format_number(r.skeleton_compressibility) + " 1/Pa, B = " +
              dem::format_number(r.skempton_b) + "; largest error of the pore pressure " +
              "against B dsigma " + dem::format_number(100 * r.error_against_stress) +
              " %, against eps_v/(n0 C_w) " + dem::format_number(100 * r.error_against_strain) +
              " %; time step " + dem::format_number(r.time_step_solid) + " s dry, " +
              dem::format_number(r.time_step_water) + " s with water elements");

  PlotSpec by_stress;
  by_stress.title = "Undrained isotropic compression: pore pressure (Eq. 4.52)";
  by_stress.xlabel = "total stress increment [MPa]";
  by_stress.ylabel = "pore pressure [MPa]";
  by_stress.x_scale = by_stress.y_scale = 1e-6;
  by_stress.series = {{"undrained_compression.csv", "total stress [Pa]", "Skempton B dsigma [Pa]",
                       "Skempton B (Eq. 4.52)", "-"},
                      {"undrained_compression.csv", "total stress [Pa]",
                       "pore pressure water elements [Pa]", "DEM water elements (Eq. 5.5)", "o"},
                      {"undrained_compression.csv", "total stress [Pa]",
                       "pore pressure void change [Pa]", "DEM void change (Eq. 4.58)", "x"}};
  context.plot("pore_pressure_vs_stress", by_stress);
  PlotSpec by_strain;
  by_strain.title = "Undrained isotropic compression: pore pressure against volumetric strain";
  by_strain.xlabel = "volumetric strain [1]";
  by_strain.ylabel = "pore pressure [MPa]";
  by_strain.y_scale = 1e-6;
  by_strain.series = {{"undrained_compression.csv", "volumetric strain [1]",
                       "eps_v / (n0 C_w) [Pa]", "eps_v / (n0 C_w) (Eq. 4.2)", "-"},
                      {"undrained_compression.csv", "volumetric strain [1]",
                       "pore pressure water elements [Pa]", "DEM water elements (Eq. 5.5)", "o"}};
  context.plot("pore_pressure_vs_strain", by_strain);
}

// ---- Oedometer consolidation ----------------------------------------------------------------

dem::ParameterSchema oedometer_schema() {
  dem::ParameterSchema schema;
  sdp::OedometerParameters::declare_parameters(schema);
  return schema;
}

const char* const kOedometerSceneName = "sdp-oedometer";

void declare_oedometer(dealii::ParameterHandler& prm) {
  declare_schema(oedometer_schema(), prm);
  CheckpointParameters::declare_parameters(prm);
}

sdp::OedometerParameters read_oedometer(const dealii::ParameterHandler& prm) {
  sdp::OedometerParameters q;
  q.parse_parameters(values_of_schema(oedometer_schema(), prm));
  return q;
}

void check_oedometer(const dealii::ParameterHandler& prm) {
  const sdp::OedometerParameters q = read_oedometer(prm);
  CheckpointParameters checkpoint;
  checkpoint.parse_parameters(prm);
  if (checkpoint.enabled())
    sdp::check_oedometer_checkpoints(q);
}

// The checkpoint's "scene" section, read first: a checkpoint of another scene, or of this one
// with the other packing, is refused by name before anything else is restored.
struct OedometerSceneState : dem::Checkpointable {
  std::string packing;  ///< what the case runs; a checkpoint must have been written so

  std::string checkpoint_section() const override { return "scene"; }

  void save_checkpoint(dem::SectionWriter& out) const override {
    out.write_text("scene name", kOedometerSceneName);
    out.write_text("packing", packing);
  }

  void load_checkpoint(const dem::SectionReader& in) override {
    require_scene_name(in, kOedometerSceneName);
    const std::string written = in.read_text("packing");
    if (written != packing)
      throw dem::CheckpointError(in.where() + ": the checkpoint's packing is " + written +
                                 ", this case's " + packing + " (Oedometer/packing)");
  }
};

void run_oedometer_scene(const dealii::ParameterHandler& prm, RunContext& context) {
  const sdp::OedometerParameters q = read_oedometer(prm);
  context.log("SDP oedometer consolidation, " +
              (q.packing == "irregular"
                   ? "irregular packing, " + std::to_string(q.n_layers) + " layers"
                   : std::to_string(q.nx) + " x " + std::to_string(q.ny) + " x " +
                         std::to_string(q.n_layers) + " simple cubic spheres") +
              ", dissipation " + q.dissipation + ", targets " + q.targets);
  CheckpointParameters checkpoint;
  checkpoint.parse_parameters(prm);
  Checkpointer checkpointer(context, checkpoint);
  OedometerSceneState scene;
  scene.packing = q.packing;
  sdp::OedometerCheckpoints hooks;
  if (checkpointer.resuming())
    hooks.restore = [&](const std::vector<dem::Checkpointable*>& sections) {
      std::vector<dem::Checkpointable*> all{&scene};
      all.insert(all.end(), sections.begin(), sections.end());
      checkpointer.restore(all);
    };
  if (checkpoint.enabled())
    hooks.save = [&](bool preparation, long steps, double time,
                     const std::vector<const dem::Checkpointable*>& sections) {
      std::vector<const dem::Checkpointable*> all{&scene};
      all.insert(all.end(), sections.begin(), sections.end());
      if (preparation)
        checkpointer.write(steps, time, all);  // never prepared twice
      else
        checkpointer.maybe_write(steps, time, all);
    };
  auto progress = context.progress("oedometer", "%", 100);
  const auto t0 = std::chrono::steady_clock::now();
  const sdp::OedometerResult r = sdp::run_oedometer(
      q,
      [&](const std::string&, double fraction) {
        progress.update(static_cast<long>(100 * fraction));
      },
      hooks);
  progress.finish();
  context.timer().add("cycling",
                      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());

  const bool grid = q.targets == "darcy grid";
  CsvTable table;
  table.columns = {"time factor [1]", "time [s]", "settlement [m]", "settlement Terzaghi [m]"};
  for (int l = 0; l < q.n_layers; ++l) {
    table.columns.push_back("layer " + std::to_string(l + 1) + " u/u0 DEM [1]");
    table.columns.push_back("layer " + std::to_string(l + 1) + " u/u0 Terzaghi [1]");
    if (grid)
      table.columns.push_back("layer " + std::to_string(l + 1) + " u/u0 grid [1]");
  }
  table.columns.push_back("iterations [1]");
  // 1 when every layer met its target, or sat at the bound of Eq. 4.46 that it points beyond
  table.columns.push_back("targets met (Eq. 4.49 or beta at its bound) [1]");
  if (grid) {
    table.columns.push_back("coupling passes [1]");
    table.columns.push_back("coupled [1]");  // 1 when the fixed-stress passes converged
  }
  for (const auto& s : r.states) {
    std::vector<double> row{s.time_factor, s.time, s.settlement, s.settlement_exact};
    for (std::size_t l = 0; l < s.layer_target.size(); ++l) {
      row.push_back(s.layer_pressure_ratio[l]);
      row.push_back(s.layer_target[l]);
      if (grid)
        row.push_back(s.layer_grid[l]);
    }
    row.push_back(s.iterations);
    row.push_back(s.targets_met ? 1.0 : 0.0);
    if (grid) {
      row.push_back(s.coupling_passes);
      row.push_back(s.coupled ? 1.0 : 0.0);
    }
    table.rows.push_back(row);
  }
  context.write_csv("oedometer.csv", table);

  auto& res = context.results();
  res["particles"] = r.n_particles;
  res["converged"] = r.converged;
  res["seated_porosity"] = r.seated_porosity;
  if (q.packing == "irregular") {
    res["expansion_porosity"] = r.expansion_porosity;
    res["expansion_wall_stress_Pa"] = r.expansion_stress;
    res["target_porosity_reached"] = r.porosity_message.empty();
  }
  if (!r.porosity_message.empty())
    context.log(r.porosity_message);
  res["volume_compressibility_per_Pa"] = r.volume_compressibility;
  res["skempton_B"] = r.skempton_b;
  res["initial_pore_pressure_Pa"] = r.initial_pore_pressure;
  res["initial_pore_pressure_B_dsigma_Pa"] = r.initial_pore_pressure_exact;
  res["consolidation_coefficient_m2_per_s"] = r.consolidation_coefficient;
  res["final_settlement_m"] = r.final_settlement;
  res["drained_increment_settlement_m"] = r.drained_settlement;
  res["undrained_settlement_m"] = r.undrained_settlement;
  res["undrained_void_pressure_Pa"] = r.undrained_void_pressure;
  // The water stress is not isotropic under one-dimensional loading; u_i is its mean (Eq. 4.26).
  res["initial_water_stress_xx_yy_zz_Pa"] = {r.initial_water_stress[0], r.initial_water_stress[1],
                                             r.initial_water_stress[2]};
  res["calibrated_water_modulus_Pa"] = r.calibrated_modulus;
  res["max_layer_pressure_error"] = r.pressure_error;
  res["max_settlement_error"] = r.settlement_error;
  if (grid)
    res["volume_balance_error"] = r.volume_balance_error;
  context.log("m_v = " + dem::format_number(r.volume_compressibility * 1e6) +
              " m^2/MN, B = " + dem::format_number(r.skempton_b) +
              ", u_i = " + dem::format_number(r.initial_pore_pressure) + " Pa (B dsigma " +
              dem::format_number(r.initial_pore_pressure_exact) + ", pore volume " +
              dem::format_number(r.undrained_void_pressure) +
              " Pa), c_v = " + dem::format_number(r.consolidation_coefficient) +
              " m^2/s; largest layer pressure error " + dem::format_number(r.pressure_error) +
              " u0, settlement error " + dem::format_number(100 * r.settlement_error) +
              " % of the final settlement");

  PlotSpec settlement;
  settlement.title = "Oedometer: settlement (Eq. 4.65-4.67)";
  settlement.xlabel = "time [s]";
  settlement.ylabel = "settlement [mm]";
  settlement.y_scale = 1e3;
  settlement.series = {{"oedometer.csv", "time [s]", "settlement Terzaghi [m]", "Terzaghi", "-"},
                       {"oedometer.csv", "time [s]", "settlement [m]", "DEM", "o"}};
  context.plot("settlement", settlement);
  PlotSpec layers;
  layers.title = "Oedometer: layer pore pressures (Eq. 4.63), layer 1 at the closed base";
  layers.xlabel = "time [s]";
  layers.ylabel = "u / u0 [1]";
  for (int l = 0; l < q.n_layers; ++l) {
    const std::string name = "layer " + std::to_string(l + 1);
    layers.series.push_back(
        {"oedometer.csv", "time [s]", name + " u/u0 Terzaghi [1]", name + " Terzaghi", "-"});
    layers.series.push_back(
        {"oedometer.csv", "time [s]", name + " u/u0 DEM [1]", name + " DEM", "o"});
    if (grid)
      layers.series.push_back(
          {"oedometer.csv", "time [s]", name + " u/u0 grid [1]", name + " grid", "x"});
  }
  context.plot("layer_pore_pressures", layers);
}

}  // namespace

std::vector<Scene> sdp_scenes() {
  return {{"sdp-undrained-compression",
           "SDP water elements: isotropic undrained compression against Skempton B",
           declare_undrained, run_undrained, check_undrained},
          {"sdp-oedometer",
           "SDP water elements: oedometer consolidation, targets from Terzaghi or the Darcy grid",
           declare_oedometer, run_oedometer_scene, check_oedometer}};
}

}  // namespace sandbridge::bridge
