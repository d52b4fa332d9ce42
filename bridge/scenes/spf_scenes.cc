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
#include "bridge/scenes/scene.h"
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

constexpr double kPi = 3.14159265358979323846;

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

/// How the test is loaded and measured; the sample itself is the DemMaterial's.
struct SandingTest {
  double well_radius = 0.008;    ///< m, drilled hole
  double sigma_H = 60e6;         ///< Pa, effective, x walls of a block; radial of a cylinder
  double sigma_h = 60e6;         ///< Pa, y walls of a block
  double axial_stress = 60e6;    ///< Pa, platens during consolidation (then held fixed)
  double bonding_stress = 1e6;   ///< Pa, isotropic, at which the bonds are made
  long drilling_ramp_steps = 0;  ///< stiffness ramp before the hole's grains are removed
  double stress_tolerance = 0.01;
  double force_tolerance = 0.01;
  long max_equilibrium_steps = 200000;
  double servo_max_velocity = 1.0;  ///< m/s
  bool flow = true;                 ///< couple the Darcy flow after the dry state
  int profile_rings = 8;
  int profile_sectors = 12;
  double profile_margin = 0.0;  ///< m kept free of rings next to the walls
  int threads = 1;
};

void declare_sanding_test(dealii::ParameterHandler& prm) {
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
  prm.declare_entry("stress tolerance", "0.01", Double(0.0, 1.0),
                    "Relative wall stress error accepted at equilibrium. Units: 1.");
  prm.declare_entry("unbalanced force tolerance", "0.01", Double(0.0, 1.0),
                    "Mean unbalanced force over mean contact force at equilibrium (1 % in the "
                    "thesis). Units: 1.");
  prm.declare_entry("max equilibrium steps", "200000", Integer(1, 1000000000),
                    "Step limit of each equilibrium stage (consolidation, after drilling).");
  prm.declare_entry("servo max velocity", "1", Double(0.0, 1e3),
                    "Speed limit of the servo walls. Units: m/s.");
  prm.declare_entry("flow", "true", Bool(),
                    "Couple the Darcy flow (SPF) after the dry state; false stops at the dry "
                    "state.");
  prm.declare_entry("profile rings", "8", Integer(2, 1000),
                    "Rings of measurement sectors between the well and the outer wall.");
  prm.declare_entry("profile sectors", "12", Integer(1, 1000), "Sectors per ring.");
  prm.declare_entry("profile margin", "0", Double(0.0, 1e3),
                    "Band next to the well and the outer wall left out of the profile. Units: m.");
  prm.declare_entry("threads", "1", Integer(1, 1024), "OpenMP threads of the DEM.");
  prm.leave_subsection();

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

void declare_sanding(dealii::ParameterHandler& prm) {
  DemMaterial::declare_parameters(prm);
  declare_schema(flow_schema(), prm);
  declare_sanding_test(prm);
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

/// Centre of the sample's well axis and the radius of the largest circle inside the sample.
struct SampleFrame {
  double axis_x = 0.0, axis_y = 0.0;
  double bottom = 0.0, height = 0.0;
  double outer_radius = 0.0;
};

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

/// The grid and the production zone must sit where the sample and its hole are: a mismatch is
/// an input error naming the parameter and the value that fits.
void require_matching(double given, double expected, const std::string& parameter) {
  if (std::abs(given - expected) > 1e-9 * std::max(1.0, std::abs(expected)))
    throw InputError(parameter, dem::format_number(given),
                     dem::format_number(expected) +
                         " (from the sample and Sanding test/well "
                         "radius)");
}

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

  auto& prm = const_cast<dealii::ParameterHandler&>(const_prm);  // getters are non-const
  SandingTest& t = s.test;
  prm.enter_subsection("Sanding test");
  t.well_radius = prm.get_double("well radius");
  t.sigma_H = prm.get_double("Sigma H");
  t.sigma_h = prm.get_double("Sigma h");
  t.axial_stress = prm.get_double("axial stress");
  t.bonding_stress = prm.get_double("bonding stress");
  t.drilling_ramp_steps = prm.get_integer("drilling ramp steps");
  t.stress_tolerance = prm.get_double("stress tolerance");
  t.force_tolerance = prm.get_double("unbalanced force tolerance");
  t.max_equilibrium_steps = prm.get_integer("max equilibrium steps");
  t.servo_max_velocity = prm.get_double("servo max velocity");
  t.flow = prm.get_bool("flow");
  t.profile_rings = static_cast<int>(prm.get_integer("profile rings"));
  t.profile_sectors = static_cast<int>(prm.get_integer("profile sectors"));
  t.profile_margin = prm.get_double("profile margin");
  t.threads = static_cast<int>(prm.get_integer("threads"));
  prm.leave_subsection();
  prm.enter_subsection("Analytic reference");
  RisnesInput& r = s.reference;
  r.cohesion = prm.get_double("Cohesion");
  r.friction_angle = prm.get_double("Friction angle") * kPi / 180.0;
  r.poisson_ratio = prm.get_double("Poisson ratio");
  r.beta = prm.get_double("Beta");
  prm.leave_subsection();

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
  require_matching(s.grid.inner_radius, t.well_radius, "SPF/Flow grid/inner radius");
  require_matching(s.grid.outer_radius, f.outer_radius, "SPF/Flow grid/outer radius");
  require_matching(s.grid.bottom, f.bottom, "SPF/Flow grid/bottom");
  require_matching(s.grid.height, f.height, "SPF/Flow grid/height");
  require_matching(s.grid.centre_x, f.axis_x, "SPF/Flow grid/centre x");
  require_matching(s.grid.centre_y, f.axis_y, "SPF/Flow grid/centre y");
  require_matching(s.production.well_radius, t.well_radius, "Sand production/well radius");
  require_matching(s.production.well_x, f.axis_x, "Sand production/well axis x");
  require_matching(s.production.well_y, f.axis_y, "Sand production/well axis y");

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

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// The lateral walls keep their stresses by servo; the platens stay where consolidation left
/// them (plane strain between fixed platens, section 3.3.2).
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

/// Mean normal stress of the lateral walls toward which sigma_H is applied (Pa).
double lateral_stress_H(dem::Simulation& sim, const dem::VesselWalls& w) {
  if (w.shape == dem::VesselShape::box)
    return 0.5 * (sim.walls()[w.first].stress() + sim.walls()[w.first + 1].stress());
  return sim.walls()[w.outer].stress();
}

struct EquilibriumResult {
  bool converged = false;
  long steps = 0;
  double unbalanced_force_ratio = 0.0;
};

/// Cycles (removing produced grains) until the unbalanced-force ratio is below the tolerance
/// and the lateral wall stresses are within tolerance of their targets, or the step limit.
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

/// Radial and tangential stress (Pa, compression positive) from measurement sectors, averaged
/// around each ring: the sector's tensor is rotated to the polar frame at its middle angle.
struct Profile {
  std::vector<double> r, sigma_r, sigma_theta, porosity, pressure;
  std::vector<double> pressure_gradient;  ///< dp/dr at the ring (Pa/m)
  std::vector<std::size_t> particles;
};

Profile measure_profile(dem::Simulation& sim, const dem::VesselWalls& walls, SampleFrame f,
                        const SandingTest& t, const spf::DarcyFlow* flow) {
  if (walls.shape != dem::VesselShape::box)
    f.outer_radius = sim.walls()[walls.outer].radius;  // where the servo wall is now
  Profile p;
  const double r0 = t.well_radius + t.profile_margin;
  const double r1 = f.outer_radius - t.profile_margin;
  const double dr = (r1 - r0) / t.profile_rings;
  const double dtheta = 2.0 * kPi / t.profile_sectors;
  for (int ring = 0; ring < t.profile_rings; ++ring) {
    double sr = 0.0, st = 0.0, phi = 0.0;
    std::size_t n = 0;
    for (int k = 0; k < t.profile_sectors; ++k) {
      dem::CylindricalSector s;
      s.origin = {f.axis_x, f.axis_y, 0.0};
      s.r_inner = r0 + ring * dr;
      s.r_outer = s.r_inner + dr;
      s.theta_begin = k * dtheta;
      s.theta_end = s.theta_begin + dtheta;
      s.z_bottom = f.bottom;
      s.z_top = f.bottom + f.height;
      const dem::Measurement m = dem::measure(sim, s);
      const double th = s.theta_begin + 0.5 * dtheta;
      const double c = std::cos(th), sn = std::sin(th);
      const auto& S = m.stress;  // row-major xx xy xz yx yy ...
      sr += c * c * S[0] + 2.0 * c * sn * S[1] + sn * sn * S[4];
      st += sn * sn * S[0] - 2.0 * c * sn * S[1] + c * c * S[4];
      phi += m.porosity;
      n += m.n_particles;
    }
    const double rm = r0 + (ring + 0.5) * dr;
    p.r.push_back(rm);
    p.sigma_r.push_back(sr / t.profile_sectors);
    p.sigma_theta.push_back(st / t.profile_sectors);
    p.porosity.push_back(phi / t.profile_sectors);
    p.particles.push_back(n);
    const dem::Vec3 at{f.axis_x + rm, f.axis_y, f.bottom + 0.5 * f.height};
    p.pressure.push_back(flow ? flow->grid().interpolate(flow->pressure(), at) : 0.0);
    p.pressure_gradient.push_back(flow ? flow->grid().gradient(flow->pressure(), at).x : 0.0);
  }
  return p;
}

/// Location of the sigma_theta peak (section 3.3.3: the plastic zone reaches from the wall to
/// it), refined by the vertex of the parabola through the peak ring and its neighbours.
double peak_radius(const Profile& p) {
  const auto it = std::max_element(p.sigma_theta.begin(), p.sigma_theta.end());
  const std::size_t k = static_cast<std::size_t>(it - p.sigma_theta.begin());
  if (k == 0 || k + 1 == p.r.size())
    return p.r[k];
  const double y0 = p.sigma_theta[k - 1], y1 = p.sigma_theta[k], y2 = p.sigma_theta[k + 1];
  const double h = p.r[k + 1] - p.r[k];
  const double curvature = y0 - 2.0 * y1 + y2;
  if (!(curvature < 0.0))
    return p.r[k];
  return p.r[k] + 0.5 * h * (y0 - y2) / curvature;
}

struct ProfileComparison {
  double plastic_radius_dem = 0.0, plastic_radius_risnes = 0.0;
  double elastic_sigma_theta_max_error = 0.0;  ///< relative, rings beyond the Risnes R_c
  double elastic_sigma_theta_mean_error = 0.0;
  /// Equilibrium of half the ring, a closed form for any material: in compression-positive
  /// effective stresses with the seepage body force (1 - n) grad p of Eq. 3.18 per unit volume,
  /// integral sigma'_theta dr = R_0 sigma'_r(R_0) - R_i sigma'_r(R_i)
  ///                            + integral r (1 - n) dp/dr dr,
  /// with sigma'_r(R_i) = 0 on the open hole. Relative error of the measured profile; negative
  /// when the rings do not span the whole wall.
  double hoop_force_balance_error = -1.0;
};

/// What the outer wall imposes, for the hoop force balance.
struct RadialLoads {
  double outer_effective = 0.0;  ///< servo wall stress (Pa)
  double inner_radius = 0.0, outer_radius = 0.0;
};

/// Writes <name>.csv (DEM effective and total stresses, Risnes) and its plot; compares.
ProfileComparison report_profile(RunContext& context, const std::string& name,
                                 const std::string& title, const Profile& p,
                                 const std::optional<RisnesSolution>& risnes,
                                 const std::optional<RadialLoads>& loads) {
  CsvTable table;
  table.columns = {"r [m]",
                   "sigma_r DEM [Pa]",
                   "sigma_theta DEM [Pa]",
                   "pressure [Pa]",
                   "sigma_r total DEM [Pa]",
                   "sigma_theta total DEM [Pa]",
                   "sigma_r Risnes [Pa]",
                   "sigma_theta Risnes [Pa]",
                   "porosity [1]",
                   "particles [1]"};
  ProfileComparison c;
  c.plastic_radius_dem = peak_radius(p);
  std::size_t n_elastic = 0;
  for (std::size_t k = 0; k < p.r.size(); ++k) {
    const double srt = p.sigma_r[k] + p.pressure[k], stt = p.sigma_theta[k] + p.pressure[k];
    double sr_a = 0.0, st_a = 0.0;
    if (risnes) {
      const RisnesPoint a = risnes->at(p.r[k]);
      sr_a = a.sigma_r;
      st_a = a.sigma_theta;
      if (!a.plastic) {
        const double e = std::abs(stt - st_a) / std::abs(st_a);
        c.elastic_sigma_theta_max_error = std::max(c.elastic_sigma_theta_max_error, e);
        c.elastic_sigma_theta_mean_error += e;
        ++n_elastic;
      }
    }
    table.rows.push_back({p.r[k], p.sigma_r[k], p.sigma_theta[k], p.pressure[k], srt, stt, sr_a,
                          st_a, p.porosity[k], static_cast<double>(p.particles[k])});
  }
  if (n_elastic > 0)
    c.elastic_sigma_theta_mean_error /= static_cast<double>(n_elastic);
  if (loads) {
    const double dr = (loads->outer_radius - loads->inner_radius) / static_cast<double>(p.r.size());
    double hoop = 0.0, exact = loads->outer_effective * loads->outer_radius;
    for (std::size_t k = 0; k < p.r.size(); ++k) {
      hoop += p.sigma_theta[k] * dr;
      exact += p.r[k] * (1.0 - p.porosity[k]) * p.pressure_gradient[k] * dr;
    }
    c.hoop_force_balance_error = std::abs(hoop - exact) / std::abs(exact);
  }
  context.write_csv(name + ".csv", table);

  PlotSpec plot;
  plot.title = title;
  plot.xlabel = "r [mm]";
  plot.ylabel = "total stress [MPa]";
  plot.x_scale = 1e3;
  plot.y_scale = 1e-6;
  plot.series = {{name + ".csv", "r [m]", "sigma_r total DEM [Pa]", "sigma_r DEM", "o"},
                 {name + ".csv", "r [m]", "sigma_theta total DEM [Pa]", "sigma_theta DEM", "s"}};
  plot.vertical_lines = {c.plastic_radius_dem};
  if (risnes) {
    c.plastic_radius_risnes = risnes->plastic_radius();
    plot.series.push_back({name + ".csv", "r [m]", "sigma_r Risnes [Pa]", "sigma_r Risnes", "-"});
    plot.series.push_back(
        {name + ".csv", "r [m]", "sigma_theta Risnes [Pa]", "sigma_theta Risnes", "--"});
    plot.vertical_lines.push_back(c.plastic_radius_risnes);
  }
  context.plot(name, plot);
  return c;
}

nlohmann::json to_json(const ProfileComparison& c, bool with_reference) {
  nlohmann::json j = {{"plastic_radius_dem_m", c.plastic_radius_dem}};
  if (c.hoop_force_balance_error >= 0.0)
    j["hoop_force_balance_relative_error"] = c.hoop_force_balance_error;
  if (with_reference) {
    j["plastic_radius_risnes_m"] = c.plastic_radius_risnes;
    j["elastic_sigma_theta_max_relative_error"] = c.elastic_sigma_theta_max_error;
    j["elastic_sigma_theta_mean_relative_error"] = c.elastic_sigma_theta_mean_error;
  }
  return j;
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

  auto t0 = std::chrono::steady_clock::now();
  context.set_phase("packing");
  const dem::PackingResult packed = dem::pack_by_radius_expansion(sim, scene.material.packing);
  state.walls = packed.walls;
  const dem::VesselWalls& walls = state.walls;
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
  const double friction = sim.contact().friction;
  sim.contact().friction = scene.material.packing.friction;
  context.set_phase("consolidation to the bonding stress");
  const bool at_bonding_stress = consolidate(t.bonding_stress, t.bonding_stress, t.bonding_stress);
  sim.contact().friction = friction;
  context.set_phase("bonding");
  const std::size_t n_bonds = scene.material.bond_sample(sim);
  context.log(std::string("consolidation to the bonding stress ") +
              (at_bonding_stress ? "converged" : "did NOT converge") + "; " +
              std::to_string(n_bonds) + " bonds");
  context.set_phase("consolidation to the far-field stresses");
  const bool consolidated = consolidate(t.sigma_H, t.sigma_h, t.axial_stress);
  context.log(std::string("consolidation to the far-field stresses ") +
              (consolidated ? "converged" : "did NOT converge") + "; time step " +
              dem::format_number(sim.time_step()) + " s");
  context.timer().add("sample", seconds_since(t0));

  // 2. Drilling and the dry equilibrium under the far-field stresses.
  t0 = std::chrono::steady_clock::now();
  context.set_phase("drilling");
  const dem::DrillResult drilled = dem::drill_hole(sim, {frame.axis_x, frame.axis_y, 0.0},
                                                   {0, 0, 1}, t.well_radius, t.drilling_ramp_steps);
  context.log("drilled: " + std::to_string(drilled.n_removed) + " grains removed from the hole");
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
  const ProfileComparison dry_cmp =
      report_profile(context, "profile_dry", "Stresses around the hole, dry",
                     measure_profile(sim, walls, frame, t, nullptr), dry_reference,
                     radial_loads(scene, sim, walls));
  state.dry = {dry_cmp.plastic_radius_dem, dry_cmp.plastic_radius_risnes,
               dry_cmp.elastic_sigma_theta_max_error};
  res["dry"] = to_json(dry_cmp, isotropic_cylinder);
  res["dry"]["equilibrium_converged"] = dry.converged;
  res["dry"]["bond_breaks_tension"] = dry_breaks.tension;
  res["dry"]["bond_breaks_shear"] = dry_breaks.shear;
  res["grains"] = packed.n_particles;
  res["bonds"] = n_bonds;
  res["drilled_grains"] = drilled.n_removed;
  res["consolidation_converged"] = consolidated;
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
      measure_profile(sim, state.walls, frame_of(scene.material.packing.vessel), t, &flow),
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
