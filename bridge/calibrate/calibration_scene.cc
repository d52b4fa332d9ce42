// The dem-calibration scene (what `sandbridge calibrate` runs): a cylindrical sample of the
// case's material is packed by radius expansion, consolidated, bonded, and then tested in
// unconfined compression and in triaxial compression at two or more confinements. Young's
// modulus (secant at 50 % of the peak, as the thesis's calibration of Castlegate sandstone),
// Poisson's ratio, the UCS, and the Mohr-Coulomb cohesion and friction angle of the peaks are
// compared with the case's target values.
//
// Checkpoints (subsection Checkpoint, off by default; either interval > 0 turns them on): the
// prepared, bonded sample once, then after each completed test, whose records join the scene
// state. The granularity is one test: the intervals are not checked inside a test, so a run
// killed during a test repeats that test. `sandbridge calibrate --resume DIR` (or `sandbridge
// run --resume DIR`) skips the preparation and the completed tests and writes the same
// summary.json results and CSVs as an uninterrupted run.

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/utilities.h>

#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "bridge/calibrate/calibration.h"
#include "bridge/calibrate/compression_test.h"
#include "bridge/calibrate/strength_analysis.h"
#include "bridge/input/dem_schema.h"
#include "bridge/input/input_checks.h"
#include "bridge/run/checkpointer.h"
#include "bridge/run/run_context.h"
#include "bridge/scenes/dem_material.h"
#include "bridge/scenes/scene.h"
#include "dem/contact/parallel_bond.h"
#include "dem/core/checkpointable.h"
#include "dem/core/scoped_friction.h"
#include "dem/core/simulation.h"
#include "dem/packing/drilling.h"
#include "dem/packing/radius_expansion.h"
#include "dem/packing/vessel_walls_checkpoint.h"

namespace sandbridge::bridge {

namespace {

struct Target {
  const char* key;       ///< parameter in Calibration/Targets
  const char* quantity;  ///< as printed
  const char* unit;
  double scale;  ///< printed value = SI value / scale
};

const Target targets[] = {{"Young modulus", "Young's modulus E (secant at 50 %)", "GPa", 1e9},
                          {"Poisson ratio", "Poisson's ratio nu", "1", 1.0},
                          {"UCS", "UCS", "MPa", 1e6},
                          {"Cohesion", "cohesion c", "MPa", 1e6},
                          {"Friction angle", "friction angle phi", "deg", 1.0}};

dem::ParameterSchema equilibrium_schema() {
  dem::ParameterSchema schema;
  dem::EquilibriumParameters::declare_parameters(schema);
  return schema;
}

void declare_calibration(dealii::ParameterHandler& prm) {
  DemMaterial::declare_parameters(prm);
  CheckpointParameters::declare_parameters(prm);
  declare_schema(equilibrium_schema(), prm);
  using namespace dealii::Patterns;
  prm.enter_subsection("Calibration");
  prm.declare_entry("consolidation stress", "1e6", Double(0.0, 1e10),
                    "Units: Pa. Isotropic stress the sample is consolidated to before bonding.");
  prm.declare_entry("confining stresses", "5e6, 10e6", List(Double(0.0, 1e10), 2, 20),
                    "Units: Pa. Confinements of the triaxial tests (two or more, each > 0); an "
                    "unconfined test is always run as well.");
  prm.declare_entry("strain rate", "0.5", Double(0.0, 1e6),
                    "Units: 1/s. Axial strain rate imposed by the platens.");
  prm.declare_entry("max axial strain", "0.02", Double(0.0, 1.0),
                    "Units: 1. A test stops at this axial strain at the latest.");
  prm.declare_entry("post-peak stop fraction", "0.8", Double(0.0, 1.0),
                    "Units: 1. A test stops when the deviator has fallen below this fraction of "
                    "its peak.");
  prm.declare_entry("record interval", "200", Integer(1, 100000000), "Steps between records.");
  prm.declare_entry("threads", "1", Integer(1, 1024), "OpenMP threads of the DEM.");
  prm.enter_subsection("Targets");
  prm.declare_entry("Young modulus", "0", Double(0.0, 1e15),
                    "Units: Pa. Target Young's modulus (0: none).");
  prm.declare_entry("Poisson ratio", "0", Double(0.0, 0.5),
                    "Units: 1. Target Poisson's ratio (0: none).");
  prm.declare_entry("UCS", "0", Double(0.0, 1e12),
                    "Units: Pa. Target unconfined compressive strength (0: none).");
  prm.declare_entry("Cohesion", "0", Double(0.0, 1e12), "Units: Pa. Target cohesion (0: none).");
  prm.declare_entry("Friction angle", "0", Double(0.0, 90.0),
                    "Units: deg. Target friction angle (0: none).");
  prm.leave_subsection();
  prm.leave_subsection();
}

struct CalibrationScene {
  DemMaterial material;
  double consolidation_stress = 1e6;
  std::vector<double> confinements;
  CompressionTestSettings test;
  int threads = 1;
  std::vector<double> target_values;  // in the order of `targets`
  CheckpointParameters checkpoint;
};

CalibrationScene read_calibration(const dealii::ParameterHandler& const_prm) {
  CalibrationScene s;
  s.material.parse_parameters(const_prm);
  s.checkpoint.parse_parameters(const_prm);
  s.test.equilibrium.parse_parameters(values_of_schema(equilibrium_schema(), const_prm));
  auto& prm = const_cast<dealii::ParameterHandler&>(const_prm);  // getters are non-const
  if (s.material.packing.vessel.shape != dem::VesselShape::cylinder) {
    prm.enter_subsection("Packing");
    const std::string vessel = prm.get("vessel");
    prm.leave_subsection();
    throw InputError("Packing/vessel", vessel, "'cylinder' for the calibration tests");
  }
  prm.enter_subsection("Calibration");
  s.consolidation_stress = prm.get_double("consolidation stress");
  for (const std::string& item :
       dealii::Utilities::split_string_list(prm.get("confining stresses")))
    s.confinements.push_back(dealii::Utilities::string_to_double(item));
  s.test.strain_rate = prm.get_double("strain rate");
  s.test.max_axial_strain = prm.get_double("max axial strain");
  s.test.post_peak_fraction = prm.get_double("post-peak stop fraction");
  s.test.record_interval = prm.get_integer("record interval");
  s.threads = static_cast<int>(prm.get_integer("threads"));
  prm.enter_subsection("Targets");
  for (const Target& t : targets)
    s.target_values.push_back(prm.get_double(t.key));
  prm.leave_subsection();
  prm.leave_subsection();

  require_input(s.consolidation_stress > 0.0, "Calibration/consolidation stress",
                s.consolidation_stress, "> 0 Pa");
  for (std::size_t k = 0; k < s.confinements.size(); ++k) {
    require_input(s.confinements[k] > 0.0, "Calibration/confining stresses", s.confinements[k],
                  "each > 0 Pa (the unconfined test is run anyway)");
    require_input(k == 0 || s.confinements[k] > s.confinements[k - 1],
                  "Calibration/confining stresses", s.confinements[k], "increasing values");
  }
  require_input(s.test.strain_rate > 0.0, "Calibration/strain rate", s.test.strain_rate, "> 0 1/s");
  require_input(s.test.max_axial_strain > 0.0, "Calibration/max axial strain",
                s.test.max_axial_strain, "> 0");
  require_input(s.test.post_peak_fraction > 0.0 && s.test.post_peak_fraction < 1.0,
                "Calibration/post-peak stop fraction", s.test.post_peak_fraction, "in (0, 1)");
  return s;
}

void check_calibration(const dealii::ParameterHandler& prm) {
  read_calibration(prm);
}

std::string test_name(double confinement) {
  if (confinement == 0.0)
    return "ucs";
  char b[64];
  std::snprintf(b, sizeof b, "triaxial_%gMPa", confinement * 1e-6);
  return b;
}

/// Grains that touch neither another grain nor a wall: they carry no load, and no bond is
/// installed on them.
std::size_t count_rattlers(const dem::Simulation& sim) {
  std::vector<char> touched(sim.particles().size(), 0);
  sim.for_each_contact([&](std::size_t i, std::size_t j, const dem::Vec3&, const dem::Vec3&) {
    touched[i] = touched[j] = 1;
  });
  sim.for_each_wall_contact(
      [&](std::size_t i, const dem::Vec3&, const dem::Vec3&) { touched[i] = 1; });
  std::size_t n = 0;
  for (std::size_t i = 0; i < touched.size(); ++i)
    n += touched[i] == 0 && !sim.particles().is_removed(i) ? 1 : 0;
  return n;
}

const char* const kCalibrationSceneName = "dem-calibration";

/// The columns of a test's record in a checkpoint, in this order.
const char* const record_columns[] = {"step",           "axial strain",          "axial stress",
                                      "lateral strain", "radial wall strain",    "lateral stress",
                                      "broken bonds",   "unbalanced force ratio"};

std::vector<std::vector<double>*> record_series(CompressionTestRecord& r) {
  return {&r.step,
          &r.curve.axial_strain,
          &r.curve.axial_stress,
          &r.curve.lateral_strain,
          &r.radial_wall_strain,
          &r.lateral_stress,
          &r.broken_bonds,
          &r.unbalanced_force_ratio};
}

/// A finished test: its record (all the reports are made from it) and its wall-clock seconds.
struct CompletedTest {
  CompressionTestRecord record;
  double seconds = 0.0;
};

// The checkpoint's "scene" section, read first (the prepared sample is the "dem" section): a
// checkpoint of another scene, or with another number of tests, is refused by name before
// anything else is restored. It carries the vessel's walls, the preparation's results and
// seconds, and the record of each completed test.
struct CalibrationProgress : dem::Checkpointable {
  std::size_t expect_tests = 0;  ///< what the case runs, the unconfined test included

  dem::VesselWalls walls;
  nlohmann::json packing = nlohmann::json::object();  ///< the preparation's results
  double preparation_seconds = 0.0;
  std::vector<CompletedTest> done;

  std::string checkpoint_section() const override { return "scene"; }

  void save_checkpoint(dem::SectionWriter& out) const override {
    out.write_text("scene name", kCalibrationSceneName);
    out.write_integers("layout", {static_cast<std::int64_t>(expect_tests),
                                  static_cast<std::int64_t>(std::size(record_columns))});
    dem::write_vessel_walls(out, walls);
    out.write_text("packing", packing.dump());
    out.write_real("preparation seconds", preparation_seconds);
    out.write_integer("tests done", static_cast<std::int64_t>(done.size()));
    for (std::size_t k = 0; k < done.size(); ++k) {
      auto t = out.subsection("test " + std::to_string(k));
      CompressionTestRecord r = done[k].record;
      const auto series = record_series(r);
      for (std::size_t c = 0; c < series.size(); ++c)
        t->write_reals(record_columns[c], *series[c]);
      t->write_real("confining stress", r.curve.confining_stress);
      t->write_integers("counters",
                        {r.confinement_converged ? 1 : 0, r.confinement_steps, r.loading_steps});
      t->write_text("stop reason", r.stop_reason);
      t->write_real("seconds", done[k].seconds);
    }
  }

  void load_checkpoint(const dem::SectionReader& in) override {
    check_layout(in);
    walls = dem::read_vessel_walls(in, dem::VesselShape::cylinder);
    try {
      packing = nlohmann::json::parse(in.read_text("packing"));
    } catch (const nlohmann::json::exception& e) {
      throw dem::CheckpointError(in.where() + "/packing is not JSON: " + e.what());
    }
    preparation_seconds = in.read_real("preparation seconds");
    const std::int64_t n = in.read_integer("tests done");
    if (n < 0 || n > static_cast<std::int64_t>(expect_tests))
      throw dem::CheckpointError(in.where() + "/tests done is " + std::to_string(n) +
                                 ", not between 0 and " + std::to_string(expect_tests));
    done.assign(static_cast<std::size_t>(n), {});
    for (std::size_t k = 0; k < done.size(); ++k) {
      const auto t = in.subsection("test " + std::to_string(k));
      CompressionTestRecord& r = done[k].record;
      const auto series = record_series(r);
      for (std::size_t c = 0; c < series.size(); ++c) {
        *series[c] = t->read_reals(record_columns[c]);
        if (series[c]->size() != r.step.size() || r.step.empty())
          throw dem::CheckpointError(t->where() + ": the record's columns differ in length");
      }
      r.curve.confining_stress = t->read_real("confining stress");
      const auto c = t->read_integers("counters", 3);
      r.confinement_converged = c[0] != 0;
      r.confinement_steps = c[1];
      r.loading_steps = c[2];
      r.stop_reason = t->read_text("stop reason");
      done[k].seconds = t->read_real("seconds");
    }
  }

 private:
  // The scene and the number of tests, each mismatch named.
  void check_layout(const dem::SectionReader& in) const {
    require_scene_name(in, kCalibrationSceneName);
    const auto layout = in.read_integers("layout", 2);
    if (layout[0] != static_cast<std::int64_t>(expect_tests))
      throw dem::CheckpointError(in.where() + ": the checkpoint's calibration has " +
                                 std::to_string(layout[0]) + " tests, this case's " +
                                 std::to_string(expect_tests) +
                                 " (Calibration/confining stresses and the unconfined test)");
    if (layout[1] != static_cast<std::int64_t>(std::size(record_columns)))
      throw dem::CheckpointError(in.where() + ": the checkpoint's test records have " +
                                 std::to_string(layout[1]) + " columns, this version's " +
                                 std::to_string(std::size(record_columns)));
  }
};

/// Packing by radius expansion, consolidation and bonds; the walls, results and seconds go into
/// the scene state.
void prepare_sample(const CalibrationScene& scene, dem::Simulation& sample,
                    CalibrationProgress& state, RunContext& context) {
  const auto t0 = std::chrono::steady_clock::now();
  const dem::PackingResult packed = dem::pack_by_radius_expansion(sample, scene.material.packing);
  context.log("packing: " + std::to_string(packed.n_particles) + " grains, time step " +
              dem::format_number(sample.time_step()) + " s, porosity " +
              dem::format_number(packed.porosity) + " (target " +
              dem::format_number(packed.target_porosity) + "), unbalanced force ratio " +
              dem::format_number(packed.unbalanced_force_ratio));
  if (!packed.target_reached)
    context.log("warning: " + packed.message);
  // Consolidated with the packing friction too (frictionless in PFC's material genesis, so that
  // the sample is dense and well coordinated when the bonds are installed).
  const dem::CylinderConsolidationResult consolidated = [&] {
    const dem::ScopedFriction packing_friction(sample, scene.material.packing.friction);
    return dem::consolidate_cylinder(
        sample, packed.walls, scene.consolidation_stress, scene.consolidation_stress,
        scene.test.equilibrium.stress_tolerance, scene.test.equilibrium.unbalanced_force_tolerance,
        scene.test.equilibrium.max_steps);
  }();
  const double porosity = dem::vessel_porosity(sample, packed.walls);
  context.log(std::string("consolidation to ") + dem::format_number(scene.consolidation_stress) +
              " Pa " + (consolidated.converged ? "converged" : "did NOT converge") + " after " +
              std::to_string(consolidated.steps) + " steps; porosity " +
              dem::format_number(porosity) + ", contacts per grain " +
              dem::format_number(2.0 * static_cast<double>(sample.statistics().n_contacts) /
                                 static_cast<double>(packed.n_particles)));
  const std::size_t n_rattlers = count_rattlers(sample);
  context.log("grains without a contact (rattlers, which no bond can reach): " +
              std::to_string(n_rattlers) + " of " + std::to_string(packed.n_particles));
  const std::size_t n_bonds = scene.material.bond_sample(sample);
  context.log("bonds: " + std::to_string(n_bonds) + " of " +
              std::to_string(sample.statistics().n_contacts) + " contacts; time step " +
              dem::format_number(sample.time_step()) + " s");
  state.preparation_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  state.walls = packed.walls;
  state.packing = {{"grains", packed.n_particles},
                   {"target_porosity", packed.target_porosity},
                   {"porosity_after_expansion", packed.porosity},
                   {"target_porosity_reached", packed.target_reached},
                   {"message", packed.message},
                   {"porosity_after_consolidation", porosity},
                   {"consolidation_converged", consolidated.converged},
                   {"rattlers", n_rattlers},
                   {"bonds", n_bonds},
                   {"time_step_s", sample.time_step()}};
}

void run_calibration(const dealii::ParameterHandler& prm, RunContext& context) {
  const CalibrationScene scene = read_calibration(prm);
  dem::Simulation sample;
  scene.material.apply_to(sample);
  sample.set_threads(scene.threads);
  std::vector<double> confinements = {0.0};
  confinements.insert(confinements.end(), scene.confinements.begin(), scene.confinements.end());

  // Preparation (radius expansion, consolidation, bonds), or the prepared sample and the
  // completed tests from a checkpoint.
  Checkpointer checkpointer(context, scene.checkpoint);
  CalibrationProgress state;
  state.expect_tests = confinements.size();
  const std::vector<dem::Checkpointable*> sections = {&state, &sample};
  const std::vector<const dem::Checkpointable*> saved(sections.begin(), sections.end());
  if (checkpointer.resuming()) {
    checkpointer.restore(sections);
    context.log("continuing the calibration after " + std::to_string(state.done.size()) + " of " +
                std::to_string(confinements.size()) + " tests");
  } else {
    prepare_sample(scene, sample, state, context);
    if (scene.checkpoint.enabled())
      checkpointer.write(0, sample.time(), saved);  // a resumed run never prepares again
  }
  context.timer().add("preparation", state.preparation_seconds);
  auto& res = context.results();
  res["packing"] = state.packing;
  const dem::VesselWalls& walls = state.walls;

  // The tests, each on a copy of the prepared sample; the checkpoint after test k is named k + 1.
  std::vector<double> sigma_3, peaks;
  std::vector<CurveProperties> properties;
  PlotSpec curves;
  curves.title = "Virtual compression tests";
  curves.xlabel = "axial strain [%]";
  curves.ylabel = "axial stress sigma_1 [MPa]";
  curves.x_scale = 100.0;
  curves.y_scale = 1e-6;
  nlohmann::json tests = nlohmann::json::array();
  for (std::size_t k = 0; k < confinements.size(); ++k) {
    const double confinement = confinements[k];
    const std::string name = test_name(confinement);
    if (k == state.done.size()) {
      dem::Simulation sim = sample;
      CompressionTestSettings settings = scene.test;
      settings.confining_stress = confinement;
      auto progress = context.progress(name, "permille strain",
                                       static_cast<long>(1000.0 * settings.max_axial_strain));
      const auto t1 = std::chrono::steady_clock::now();
      CompletedTest test;
      test.record = run_compression_test(sim, walls, settings, [&](double strain) {
        progress.update(static_cast<long>(1000.0 * strain));
      });
      progress.finish();
      test.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
      state.done.push_back(std::move(test));
      if (scene.checkpoint.enabled())
        checkpointer.write(static_cast<long>(k + 1), sample.time(), saved);
    }
    const CompressionTestRecord& rec = state.done[k].record;
    context.timer().add("test " + name, state.done[k].seconds);
    CsvTable table;
    table.columns = {"step [1]",
                     "axial strain [1]",
                     "axial stress [Pa]",
                     "lateral stress [Pa]",
                     "lateral strain grains [1]",
                     "radial strain wall [1]",
                     "broken bonds [1]",
                     "unbalanced force ratio [1]"};
    for (std::size_t r = 0; r < rec.step.size(); ++r)
      table.rows.push_back({rec.step[r], rec.curve.axial_strain[r], rec.curve.axial_stress[r],
                            rec.lateral_stress[r], rec.curve.lateral_strain[r],
                            rec.radial_wall_strain[r], rec.broken_bonds[r],
                            rec.unbalanced_force_ratio[r]});
    context.write_csv("stress_strain_" + name + ".csv", table);
    curves.series.push_back(
        {"stress_strain_" + name + ".csv", "axial strain [1]", "axial stress [Pa]",
         confinement == 0.0 ? std::string("unconfined")
                            : "sigma_3 = " + dem::format_number(confinement * 1e-6) + " MPa",
         "-"});
    const CurveProperties prop = analyse_curve(rec.curve);
    // Poisson's ratio of a triaxial test from the lateral wall as well.
    CompressionCurve wall_curve = rec.curve;
    wall_curve.lateral_strain = rec.radial_wall_strain;
    const double nu_wall = confinement > 0.0 ? analyse_curve(wall_curve).poisson_ratio : 0.0;
    properties.push_back(prop);
    sigma_3.push_back(confinement);
    peaks.push_back(prop.peak_axial_stress);
    tests.push_back({{"name", name},
                     {"confining_stress_Pa", confinement},
                     {"valid", prop.valid},
                     {"peak_axial_stress_Pa", prop.peak_axial_stress},
                     {"peak_strain", prop.peak_strain},
                     {"peak_deviator_Pa", prop.peak_deviator},
                     {"secant_modulus_Pa", prop.secant_modulus},
                     {"elastic_modulus_Pa", prop.elastic_modulus},
                     {"poisson_ratio_grains", prop.poisson_ratio},
                     {"poisson_ratio_wall", nu_wall},
                     {"confinement_converged", rec.confinement_converged},
                     {"confinement_steps", rec.confinement_steps},
                     {"loading_steps", rec.loading_steps},
                     {"broken_bonds", rec.broken_bonds.back()},
                     {"stop_reason", rec.stop_reason},
                     {"peak_reached", rec.stop_reason == "past the peak"}});
    context.log(name + ": peak sigma_1 " + dem::format_number(prop.peak_axial_stress) +
                " Pa at axial strain " + dem::format_number(prop.peak_strain) + ", E50 " +
                dem::format_number(prop.secant_modulus) + " Pa, nu " +
                dem::format_number(prop.poisson_ratio) + ", " +
                std::to_string(static_cast<long>(rec.broken_bonds.back())) + " broken bonds (" +
                rec.stop_reason + ")");
    if (rec.stop_reason != "past the peak")
      context.log("warning: " + name +
                  ": no peak before the maximum axial strain; its 'peak' is "
                  "the stress there, a lower bound of the strength");
    if (!rec.confinement_converged)
      context.log("warning: " + name + ": the confinement stage did not converge");
  }
  res["tests"] = tests;

  // Macro properties: E and nu averaged over the tests (as the thesis averages nu over the
  // confinements), UCS from the unconfined test, c and phi from the envelope of the peaks.
  double e_sum = 0.0, nu_sum = 0.0;
  int n_valid = 0;
  for (const CurveProperties& p : properties)
    if (p.valid) {
      e_sum += p.secant_modulus;
      nu_sum += p.poisson_ratio;
      ++n_valid;
    }
  const MohrCoulombFit mc = fit_mohr_coulomb(sigma_3, peaks);
  const double nan = std::nan("");
  const std::vector<double> obtained = {
      n_valid > 0 ? e_sum / n_valid : nan, n_valid > 0 ? nu_sum / n_valid : nan,
      properties.front().valid ? properties.front().peak_axial_stress : nan,
      mc.valid ? mc.cohesion : nan, mc.valid ? mc.friction_angle_degrees : nan};
  const auto json_number = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
  };
  res["young_modulus_Pa"] = json_number(obtained[0]);
  res["poisson_ratio"] = json_number(obtained[1]);
  res["ucs_Pa"] = json_number(obtained[2]);
  res["cohesion_Pa"] = json_number(obtained[3]);
  res["friction_angle_deg"] = json_number(obtained[4]);
  res["mohr_coulomb"] = {{"valid", mc.valid},
                         {"intercept_Pa", mc.intercept},
                         {"slope", mc.slope},
                         {"residuals_Pa", mc.residuals}};
  nlohmann::json comparison = nlohmann::json::array();
  for (std::size_t k = 0; k < std::size(targets); ++k) {
    const double target = scene.target_values[k], value = obtained[k];
    comparison.push_back(
        {{"quantity", targets[k].quantity},
         {"unit", targets[k].unit},
         {"scale", targets[k].scale},
         {"target", target > 0.0 ? nlohmann::json(target) : nlohmann::json()},
         {"obtained", json_number(value)},
         {"relative_difference",
          target > 0.0 ? json_number((value - target) / target) : nlohmann::json()}});
  }
  res["comparison"] = comparison;
  if (!mc.valid)
    context.log("warning: the peaks give no Mohr-Coulomb envelope with c > 0 and phi > 0 (slope " +
                dem::format_number(mc.slope) + ", intercept " + dem::format_number(mc.intercept) +
                " Pa)");

  context.plot("stress_strain", curves);
  CsvTable envelope;
  envelope.columns = {"sigma_3 [Pa]", "peak sigma_1 [Pa]", "envelope sigma_1 [Pa]"};
  for (std::size_t k = 0; k < sigma_3.size(); ++k)
    envelope.rows.push_back({sigma_3[k], peaks[k], mc.sigma_1(sigma_3[k])});
  context.write_csv("mohr_coulomb.csv", envelope);
  PlotSpec mc_plot;
  mc_plot.title = "Peak strength and Mohr-Coulomb envelope";
  mc_plot.xlabel = "confining stress sigma_3 [MPa]";
  mc_plot.ylabel = "sigma_1 [MPa]";
  mc_plot.x_scale = 1e-6;
  mc_plot.y_scale = 1e-6;
  mc_plot.series = {{"mohr_coulomb.csv", "sigma_3 [Pa]", "peak sigma_1 [Pa]", "DEM peaks", "o"},
                    {"mohr_coulomb.csv", "sigma_3 [Pa]", "envelope sigma_1 [Pa]", "fit", "-"}};
  context.plot("mohr_coulomb", mc_plot);
}

}  // namespace

std::vector<Scene> calibration_scenes() {
  return {{"dem-calibration",
           "virtual UCS and triaxial tests on a bonded DEM cylinder: E, nu, UCS, c, phi against "
           "targets",
           declare_calibration, run_calibration, check_calibration}};
}

}  // namespace sandbridge::bridge
