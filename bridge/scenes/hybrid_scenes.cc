// The hybrid thick-walled cylinder: a bonded DEM slab near the well (R_w to R_b2) joined to a
// plane-strain FEM far field (R_b1 to R_far) in an overlap band R_b1..R_b2, loaded by the in-situ
// effective stress at R_far and drilled; with `Sanding test/flow`, then coupled to the steady
// Darcy flow from the outer pore pressure P_0 at R_far to the well: the far field's Biot flow
// from R_far to R_b1, the SPF flow grid of the DEM zone from R_b1 to the well (seepage forces on
// the grains, permeability from porosity and produced sand), joined at R_b1 by pressure and flux.
//
// Method (docs/architecture.md, "The hybrid"): a surface handshake. The DEM grains of the band
// are driven by the far field's displacement; the forces the free grains exert on them go to
// the far field as consistent point loads; the serial implicit scheme (coupling_scheme.h)
// iterates the two with Aitken relaxation to a common answer in every load step.
//
// Steps: 1. the DEM sample of radius R_b2 is prepared under the far-field stress (the sanding
// sample, servo wall); 2. the band grains take over from the wall and the far field from the
// band, the reference state (no displacement); 3. drilling and the load step that follows,
// iterated to convergence; 4. profiles of sigma_r and sigma_theta through both models against
// Risnes (1982) for the whole cylinder R_w..R_far; 5. with flow, SPF iterations: the flow
// through both models (flow_participants.h), the mechanical load step it makes, the blocks'
// porosity and permeability, until they stop changing; the profiles again, against Risnes with
// flow.
//
// Stresses: the DEM carries effective stress (the sample is loaded by Sigma H as an effective
// stress, as the thesis's wall); the far field is a Biot continuum with alpha = 1 whose total
// in-situ stress is Sigma H + P_0. Its interface carries the band forces (effective) and the
// pore pressure of the near field pushing on it (total traction -p n), so that the total stress
// is continuous across the band. Profiles and errors are in effective stress.

#include <deal.II/base/parameter_handler.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <memory>

#include "bridge/analytic/risnes.h"
#include "bridge/coupling/coupling_scheme.h"
#include "bridge/coupling/dem_participant.h"
#include "bridge/coupling/fem_participant.h"
#include "bridge/coupling/flow_participants.h"
#include "bridge/input/dem_schema.h"
#include "bridge/input/input_checks.h"
#include "bridge/run/run_context.h"
#include "bridge/scenes/dem_material.h"
#include "bridge/scenes/sanding_output.h"
#include "bridge/scenes/sanding_sample.h"
#include "bridge/scenes/scene.h"
#include "bridge/scenes/wellbore_profile.h"
#include "dem/io/particle_snapshot.h"
#include "dem/production/sand_production.h"
#include "dem/spf/cycle.h"
#include "dem/spf/darcy_flow.h"
#include "dem/spf/permeability.h"

namespace sandbridge::bridge {

namespace {

constexpr double kPi = 3.14159265358979323846;

dem::ParameterSchema production_schema() {
  dem::ParameterSchema schema;
  dem::ProductionParameters::declare_parameters(schema);
  spf::GridParameters::declare_parameters(schema);
  spf::FlowParameters::declare_parameters(schema);
  spf::PermeabilityParameters::declare_parameters(schema);
  return schema;
}

/// The near field's flow (Sanding test/flow = true).
struct NearFlow {
  spf::GridParameters grid;  ///< geometry follows the loaded sample and the band at run time
  spf::FlowParameters flow;  ///< P_0 (also the far field's, at R_far), P_w, k_0, mu
  spf::PermeabilityParameters permeability;
  double pressure_tolerance = 1e-3;  ///< flow coupling, relative
  double flux_tolerance = 1e-3;
  unsigned int iterations = 5;  ///< SPF iterations: flow, load step, block update
  double block_tolerance = 0.05;
  /// Well pressures (Pa) after the first, SPF/Darcy flow/well pressure, each held for the SPF
  /// iterations; empty: that one only.
  std::vector<double> drawdown;
};

/// The far field and the band between it and the DEM zone.
struct FarField {
  double outer_radius = 0.08;  ///< R_far, m
  double young_modulus = 0.0;  ///< drained, Pa; 0: from the DEM's stiffness probe
  double poisson_ratio = 0.3;
  unsigned int radial_cells = 12;
  unsigned int circumferential_cells = 8;  ///< per quarter
  double band_width = 0.004;               ///< R_b2 - R_b1, m
  unsigned int profile_points = 24;        ///< per radial line of the far field's profile
  double probe_step = 0.05;                ///< relative stress step of the probe and patch test
};

struct HybridScene {
  DemMaterial material;
  SandingTest test;
  RisnesInput reference;
  dem::ProductionParameters production;
  FarField far;
  coupling::SchemeParameters scheme;
  double displacement_tolerance = 0.01;
  double force_tolerance = 0.01;
  coupling::DemParticipantSettings dem;
  NearFlow near_flow;
};

void declare_hybrid(dealii::ParameterHandler& prm) {
  using dealii::Patterns::Double;
  using dealii::Patterns::Integer;
  using dealii::Patterns::Selection;
  DemMaterial::declare_parameters(prm);
  SandingTest::declare_parameters(prm);
  declare_schema(production_schema(), prm);
  prm.enter_subsection("Far field");
  prm.declare_entry("outer radius", "0.08", Double(0.0, 1e4),
                    "R_far, where the in-situ effective stress (Sanding test/Sigma H) acts "
                    "(Table 3.1: 80 mm). Units: m.");
  prm.declare_entry("Young modulus", "0", Double(0.0),
                    "Drained Young's modulus of the far field. 0: the DEM material's as it is, "
                    "from the stiffness probe of the loaded sample (its in-plane bulk modulus "
                    "lambda + G matched at the far field's Poisson ratio); a value: that modulus, "
                    "with the mismatch reported. Units: Pa.");
  prm.declare_entry("Poisson ratio", "0.3", Double(0.0, 0.49),
                    "Drained Poisson's ratio of the far field (the DEM material's). Units: 1.");
  prm.declare_entry("radial cells", "12", Integer(1, 10000),
                    "Cells from R_b1 to R_far, graded with r.");
  prm.declare_entry("circumferential cells", "8", Integer(1, 10000), "Cells per quarter turn.");
  prm.declare_entry("profile points", "24", Integer(2, 10000),
                    "Points of the far field's stress profile from R_b1 to R_far.");
  prm.declare_entry("probe stress step", "0.05", Double(0.001, 0.5),
                    "Relative isotropic stress step of the stiffness probe (servo wall, before "
                    "the band takes over) and of the patch test (at R_far, before drilling). "
                    "Units: 1.");
  prm.leave_subsection();
  prm.enter_subsection("Overlap band");
  prm.declare_entry("width", "0.004", Double(0.0, 1e4),
                    "R_b2 - R_b1: the outer ring of the DEM sample whose grains the far field "
                    "drives; at least two mean grain diameters. Units: m.");
  prm.leave_subsection();
  prm.enter_subsection("Coupling scheme");
  prm.declare_entry("relaxation", "aitken", Selection("aitken|fixed"),
                    "Relaxation of the band force: Aitken's dynamic factor or a fixed one.");
  prm.declare_entry("initial relaxation factor", "0.3", Double(0.0, 1.0),
                    "omega of the first iteration (of every iteration when fixed); the "
                    "Dirichlet-Neumann iteration needs omega < 2 / (1 + S_DEM / S_FEM).");
  prm.declare_entry("max iterations", "30", Integer(1, 10000), "Iterations per load step.");
  prm.declare_entry("displacement tolerance", "0.01", Double(0.0, 1.0),
                    "Relative change of the band displacement at convergence. Units: 1.");
  prm.declare_entry("force tolerance", "0.01", Double(0.0, 1.0),
                    "Relative change of the band force at convergence. Units: 1.");
  prm.declare_entry("DEM steps per iteration", "20000", Integer(1, 1000000000),
                    "DEM steps of one iteration at most (the ramp included).");
  prm.declare_entry("ramp steps", "500", Integer(1, 1000000000),
                    "Steps over which the band grains move to the far field's displacement.");
  prm.declare_entry("DEM unbalanced force tolerance", "0.002", Double(0.0, 1.0),
                    "Unbalanced-force ratio of the free grains at which an iteration's DEM run "
                    "ends: the band force must be an equilibrium force, or the iteration follows "
                    "the DEM's own creep. Units: 1.");
  prm.declare_entry("smallest relaxation factor", "0.05", Double(0.0, 1.0),
                    "Lower bound of Aitken's factor: below it the band force would stop following "
                    "a near field that still changes. Units: 1.");
  prm.declare_entry("pressure tolerance", "0.001", Double(0.0, 1.0),
                    "With flow: relative change of the interface pressure at convergence of the "
                    "flow coupling. Units: 1.");
  prm.declare_entry("flux tolerance", "0.001", Double(0.0, 1.0),
                    "With flow: relative change of the interface flux at convergence of the flow "
                    "coupling. Units: 1.");
  prm.declare_entry("flow iterations", "5", Integer(1, 10000),
                    "With flow: SPF iterations after drilling at most, each the flow through both "
                    "models, the load step its pressures make and the update of the blocks' "
                    "porosity and permeability.");
  prm.declare_entry("block change tolerance", "0.05", Double(0.0, 1.0),
                    "With flow: the SPF iterations end when no block's particle count, "
                    "permeability or porosity changes by more than this between two of them "
                    "(section 3.4.1). Units: 1.");
  prm.leave_subsection();
  prm.enter_subsection("Drawdown");
  prm.declare_entry("well pressures", "", dealii::Patterns::Anything(),
                    "With flow: the well pressures that follow SPF/Darcy flow/well pressure, "
                    "separated by ';', each held for the SPF iterations of Coupling scheme/flow "
                    "iterations (a drawdown schedule: each below the last, at least the fluid's "
                    "cavitation floor 0). Empty: the first well pressure only. Units: Pa.");
  prm.leave_subsection();
}

/// The flow grid spans the free grains, from the well to the band's inner edge R_b1, platen to
/// platen: the case's nominal geometry must say so (the run then follows the loaded sample).
void check_near_flow_grid(const spf::GridParameters& g, const dem::Vessel& vessel, double r_w,
                          double band_width) {
  const SampleFrame f = frame_of(vessel);
  const std::string source = " (the sample's, from Packing, Sanding test and Overlap band)";
  require_matching(g.inner_radius, r_w, "SPF/Flow grid/inner radius", source);
  require_matching(g.outer_radius, f.outer_radius - band_width, "SPF/Flow grid/outer radius",
                   source);
  require_matching(g.bottom, f.bottom, "SPF/Flow grid/bottom", source);
  require_matching(g.height, f.height, "SPF/Flow grid/height", source);
  require_matching(g.centre_x, f.axis_x, "SPF/Flow grid/centre x", source);
  require_matching(g.centre_y, f.axis_y, "SPF/Flow grid/centre y", source);
}

HybridScene read_hybrid(const dealii::ParameterHandler& const_prm) {
  HybridScene s;
  s.material.parse_parameters(const_prm);
  s.test.parse_parameters(const_prm);
  s.reference = parse_analytic_reference(const_prm);
  s.production.parse_parameters(values_of_schema(production_schema(), const_prm));
  auto& prm = const_cast<dealii::ParameterHandler&>(const_prm);  // getters are non-const
  prm.enter_subsection("Far field");
  s.far.outer_radius = prm.get_double("outer radius");
  s.far.young_modulus = prm.get_double("Young modulus");
  s.far.poisson_ratio = prm.get_double("Poisson ratio");
  s.far.radial_cells = static_cast<unsigned int>(prm.get_integer("radial cells"));
  s.far.circumferential_cells = static_cast<unsigned int>(prm.get_integer("circumferential cells"));
  s.far.profile_points = static_cast<unsigned int>(prm.get_integer("profile points"));
  s.far.probe_step = prm.get_double("probe stress step");
  prm.leave_subsection();
  prm.enter_subsection("Overlap band");
  s.far.band_width = prm.get_double("width");
  prm.leave_subsection();
  prm.enter_subsection("Coupling scheme");
  s.scheme.relaxation =
      prm.get("relaxation") == "fixed" ? coupling::Relaxation::fixed : coupling::Relaxation::aitken;
  s.scheme.initial_omega = prm.get_double("initial relaxation factor");
  s.scheme.max_iterations = static_cast<unsigned int>(prm.get_integer("max iterations"));
  s.displacement_tolerance = prm.get_double("displacement tolerance");
  s.force_tolerance = prm.get_double("force tolerance");
  s.dem.max_steps = prm.get_integer("DEM steps per iteration");
  s.dem.ramp_steps = prm.get_integer("ramp steps");
  s.dem.force_tolerance = prm.get_double("DEM unbalanced force tolerance");
  s.scheme.aitken_omega_min = prm.get_double("smallest relaxation factor");
  s.near_flow.pressure_tolerance = prm.get_double("pressure tolerance");
  s.near_flow.flux_tolerance = prm.get_double("flux tolerance");
  s.near_flow.iterations = static_cast<unsigned int>(prm.get_integer("flow iterations"));
  s.near_flow.block_tolerance = prm.get_double("block change tolerance");
  prm.leave_subsection();
  prm.enter_subsection("Drawdown");
  s.near_flow.drawdown = parse_real_list(prm.get("well pressures"), "Drawdown/well pressures");
  prm.leave_subsection();
  {
    const dem::ParameterValues values = values_of_schema(production_schema(), const_prm);
    s.near_flow.grid.parse_parameters(values);
    s.near_flow.flow.parse_parameters(values);
    s.near_flow.permeability.parse_parameters(values);
  }

  const dem::Vessel& vessel = s.material.packing.vessel;
  require_input(vessel.shape == dem::VesselShape::cylinder, "Packing/vessel", 0.0,
                "'cylinder': the DEM zone of the hybrid is a drilled cylinder");
  const double r_dem = vessel.outer_radius, r_w = s.test.well_radius;
  const double mean_diameter =
      s.material.packing.sizes.smallest_radius() + s.material.packing.sizes.largest_radius();
  require_input(s.test.profile_margin == 0.0, "Sanding test/profile margin", s.test.profile_margin,
                "0: the DEM rings of a hybrid run span the hole to the band");
  require_input(s.test.sigma_h == s.test.sigma_H, "Sanding test/Sigma h", s.test.sigma_h,
                "Sigma h = Sigma H (the cylinder's wall loads it evenly)");
  require_input(
      r_w > 0.0 && r_w < r_dem, "Sanding test/well radius", r_w,
      "inside the DEM zone: 0 < R_w < Packing/outer radius (" + dem::format_number(r_dem) + " m)");
  require_input(
      s.far.band_width >= 2.0 * mean_diameter, "Overlap band/width", s.far.band_width,
      "at least two mean grain diameters (" + dem::format_number(2.0 * mean_diameter) + " m)");
  require_input(r_dem - s.far.band_width > r_w + 2.0 * mean_diameter, "Overlap band/width",
                s.far.band_width,
                "a band inside the DEM zone that leaves at least two grain diameters of free "
                "grains around the well: width < " +
                    dem::format_number(r_dem - r_w - 2.0 * mean_diameter) + " m");
  require_input(
      s.far.outer_radius > 2.0 * r_dem, "Far field/outer radius", s.far.outer_radius,
      "more than twice the DEM zone's radius (" + dem::format_number(2.0 * r_dem) + " m)");
  require_input(s.production.well_radius == r_w, "Sand production/well radius",
                s.production.well_radius, "Sanding test/well radius");
  if (s.test.flow)
    check_near_flow_grid(s.near_flow.grid, vessel, r_w, s.far.band_width);
  require_input(s.test.flow || s.near_flow.drawdown.empty(), "Drawdown/well pressures",
                static_cast<double>(s.near_flow.drawdown.size()),
                "empty without flow (Sanding test/flow = false)");
  double previous = s.near_flow.flow.well_pressure;
  for (const double p : s.near_flow.drawdown) {
    require_input(p >= 0.0 && p < previous, "Drawdown/well pressures", p,
                  "each below the well pressure before it (" + dem::format_number(previous) +
                      " Pa) and at least 0");
    previous = p;
  }
  require_input(!s.test.flow || s.near_flow.flow.outer_pressure >= s.near_flow.flow.well_pressure,
                "SPF/Darcy flow/well pressure", s.near_flow.flow.well_pressure,
                "at most the outer pressure P_0 (the flow goes to the well)");
  s.reference.inner_radius = r_w;
  s.reference.outer_radius = s.far.outer_radius;
  s.reference.height = vessel.height;
  s.reference.outer_effective_radial_stress = s.test.sigma_H;
  s.reference.outer_pressure = s.reference.inner_pressure = 0.0;  // dry; with flow: 5.
  s.reference.permeability_elastic = s.reference.permeability_plastic =
      s.near_flow.flow.permeability;
  s.reference.viscosity = s.near_flow.flow.viscosity;
  s.scheme.check();
  return s;
}

void check_hybrid(const dealii::ParameterHandler& prm) {
  read_hybrid(prm);
}

/// Outer pore pressure P_0 of the run (Pa): 0 when dry.
double outer_pore_pressure(const HybridScene& s) {
  return s.test.flow ? s.near_flow.flow.outer_pressure : 0.0;
}

/// The far field: a full plane-strain annulus R_b1..R_far. At R_far the total in-situ stress
/// (Sigma H + P_0) and the pore pressure P_0; at the interface the band forces carry the near
/// field's effective push and the normal stress P_0 its fluid's, with the pressure P_0 held
/// until the flow starts (the flux across the interface is then given point by point).
fem::BiotParameters far_field_parameters(const HybridScene& s, double r_b1) {
  fem::BiotParameters b;
  b.mesh.geometry = fem::Geometry::annulus;
  b.mesh.inner_radius = r_b1;
  b.mesh.outer_radius = s.far.outer_radius;
  b.mesh.inner_boundary_is_interface = true;
  b.mesh.n_radial_cells = s.far.radial_cells;
  b.mesh.n_circumferential_cells = s.far.circumferential_cells;
  b.mesh.geometric_radial_spacing = true;
  b.material.youngs_modulus = s.far.young_modulus;
  b.material.poisson_ratio = s.far.poisson_ratio;
  b.material.biot_coefficient = 1.0;  // the DEM's effective stress is Terzaghi's
  b.material.permeability = s.near_flow.flow.permeability;
  b.material.viscosity = s.near_flow.flow.viscosity;
  b.solver.mode = fem::Mode::steady;
  const double p0 = outer_pore_pressure(s);
  b.initial.sigma_H = b.initial.sigma_h = s.test.sigma_H + p0;
  b.initial.sigma_v = s.test.axial_stress + p0;
  b.initial.pore_pressure = p0;
  fem::MechanicalCondition outer;
  outer.boundary = fem::BoundaryId::outer;
  outer.type = fem::MechanicalType::in_situ;
  fem::MechanicalCondition interface;
  interface.boundary = fem::BoundaryId::interface;
  interface.type = fem::MechanicalType::normal_stress;
  interface.value = p0;
  b.boundary.mechanical = {outer, interface};
  fem::HydraulicCondition outer_pressure, interface_pressure;
  outer_pressure.boundary = fem::BoundaryId::outer;
  outer_pressure.type = interface_pressure.type = fem::HydraulicType::pressure;
  interface_pressure.boundary = fem::BoundaryId::interface;
  outer_pressure.value = interface_pressure.value = p0;
  b.boundary.hydraulic = {outer_pressure, interface_pressure};
  b.boundary.pin_rigid_body_modes = true;  // tractions and band forces only
  b.check(2);
  return b;
}

/// The band: grains whose centre lies at r >= R_b1 (stable ids and positions).
struct Band {
  std::vector<std::uint32_t> ids;
  std::vector<std::array<double, 3>> points;
};

Band select_band(const dem::Simulation& sim, const SampleFrame& f, double r_b1) {
  Band band;
  const dem::ParticleSystem& p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.is_removed(i))
      continue;
    const double r = std::hypot(p.x[i] - f.axis_x, p.y[i] - f.axis_y);
    if (r >= r_b1) {
      band.ids.push_back(p.id[i]);
      band.points.push_back({p.x[i], p.y[i], 0.0});
    }
  }
  return band;
}

/// Effective sigma_r and sigma_theta of the far field (Pa, compression positive; total minus the
/// pore pressure, alpha = 1) and the pore pressure, averaged over eight directions, at radii from
/// R_b1 to R_far.
Profile far_field_profile(const fem::BiotSolver<2>& solver, const SampleFrame& f, double r_b1,
                          double r_far, unsigned int n_points) {
  const int n_angles = 8;
  std::vector<std::array<double, 3>> points;
  std::vector<double> radii;
  for (unsigned int k = 0; k < n_points; ++k) {
    const double r = r_b1 + (r_far - r_b1) * (k + 0.5) / n_points;
    radii.push_back(r);
    for (int a = 0; a < n_angles; ++a) {
      const double th = 2.0 * kPi * (a + 0.5) / n_angles;
      points.push_back({f.axis_x + r * std::cos(th), f.axis_y + r * std::sin(th), 0.0});
    }
  }
  const std::vector<fem::FieldSample> samples = solver.evaluate(points);
  Profile p;
  for (unsigned int k = 0; k < n_points; ++k) {
    double sr = 0.0, st = 0.0, pressure = 0.0;
    for (int a = 0; a < n_angles; ++a) {
      const double th = 2.0 * kPi * (a + 0.5) / n_angles;
      const double c = std::cos(th), s = std::sin(th);
      const fem::FieldSample& sample = samples[k * n_angles + a];
      const auto& S = sample.total_stress;  // xx yy zz xy xz yz
      sr += c * c * S[0] + 2.0 * c * s * S[3] + s * s * S[1] - sample.pressure;
      st += s * s * S[0] - 2.0 * c * s * S[3] + c * c * S[1] - sample.pressure;
      pressure += sample.pressure;
    }
    p.r.push_back(radii[k]);
    p.sigma_r.push_back(sr / n_angles);
    p.sigma_theta.push_back(st / n_angles);
    p.porosity.push_back(0.0);
    p.pressure.push_back(pressure / n_angles);
    p.pressure_gradient.push_back(0.0);
    p.particles.push_back(0);
  }
  return p;
}

struct ZoneErrors {
  double mean = 0.0, max = 0.0;
  std::size_t points = 0;  ///< where Risnes is elastic; none: no error to report
};

/// The errors of both zones, null where a zone has no point that Risnes calls elastic (a plastic
/// zone reaching beyond the DEM zone), never a 0 that reads as a perfect match.
nlohmann::json to_json(const ZoneErrors& dem_zone, const ZoneErrors& far_zone) {
  const auto value = [](const ZoneErrors& e, double v) {
    return e.points > 0 ? nlohmann::json(v) : nlohmann::json(nullptr);
  };
  return {{"dem_zone_mean", value(dem_zone, dem_zone.mean)},
          {"dem_zone_max", value(dem_zone, dem_zone.max)},
          {"dem_zone_elastic_points", dem_zone.points},
          {"far_field_mean", value(far_zone, far_zone.mean)},
          {"far_field_max", value(far_zone, far_zone.max)},
          {"far_field_elastic_points", far_zone.points}};
}

/// The plastic radius by the Mohr-Coulomb envelope of the Risnes input (wellbore_profile.h).
nlohmann::json envelope_json(const Profile& dem_zone, const HybridScene& scene) {
  const EnvelopeRadius e = envelope_radius(
      dem_zone, scene.test.well_radius, scene.reference.cohesion, scene.reference.friction_angle);
  return {{"radius_m", e.radius},
          {"uncertainty_m", e.uncertainty},
          {"reaches_the_band", e.beyond_profile}};
}

/// "0.0142 +- 0.001 m (Mohr-Coulomb envelope)" for the log.
std::string describe_envelope(const Profile& dem_zone, const HybridScene& scene) {
  const EnvelopeRadius e = envelope_radius(
      dem_zone, scene.test.well_radius, scene.reference.cohesion, scene.reference.friction_angle);
  return (e.beyond_profile ? std::string("beyond ") : std::string()) +
         dem::format_number(e.radius) + " +- " + dem::format_number(e.uncertainty) +
         " m (Mohr-Coulomb envelope)";
}

/// "4.2 %", or what stands in for it when no point is elastic.
std::string percent_or_none(const ZoneErrors& e, double v) {
  return e.points > 0 ? dem::format_number(100.0 * v) + " %" : "none (no point is elastic)";
}

/// Relative error of the effective sigma_theta against Risnes's (total minus pore pressure) at the
/// profile's points where Risnes is elastic.
ZoneErrors elastic_errors(const Profile& p, const RisnesSolution& risnes) {
  ZoneErrors e;
  std::size_t n = 0;
  for (std::size_t k = 0; k < p.r.size(); ++k) {
    const RisnesPoint a = risnes.at(p.r[k]);
    if (a.plastic)
      continue;
    const double exact = a.sigma_theta - a.pressure;
    const double err = std::abs(p.sigma_theta[k] - exact) / std::abs(exact);
    e.mean += err;
    e.max = std::max(e.max, err);
    ++n;
  }
  if (n > 0)
    e.mean /= static_cast<double>(n);
  e.points = n;
  return e;
}

/// Equilibrium of half the cylinder through both models in total stress, a closed form for any
/// material: integral from R_w to R_far of (sigma'_theta + p) dr = R_far (sigma'_r + p)(R_far)
/// - R_w p_w (the hole's fluid pushes on its wall; no seepage term in total stress). Midpoint
/// sums over the DEM rings (R_w..R_b1) and the far field's points (R_b1..R_far); relative error.
/// A band that loses or makes force shows here. Dry (effective stress alone): p = 0 in the
/// profiles and loads.
double hoop_force_balance_error(const Profile& dem_zone, const Profile& far_zone, double r_w,
                                double r_b1, double r_far, double total_sigma_far,
                                double well_pressure = 0.0) {
  const auto integral = [](const Profile& p, double a, double b) {
    double sum = 0.0;
    for (std::size_t k = 0; k < p.r.size(); ++k)
      sum += p.sigma_theta[k] + p.pressure[k];
    return sum * (b - a) / static_cast<double>(p.r.size());
  };
  const double exact = r_far * total_sigma_far - r_w * well_pressure;
  const double measured = integral(dem_zone, r_w, r_b1) + integral(far_zone, r_b1, r_far);
  return std::abs(measured - exact) / exact;
}

nlohmann::json to_json(const coupling::WindowReport& r) {
  nlohmann::json j = {{"iterations", r.iterations}, {"converged", r.converged}, {"omega", r.omega}};
  for (const auto& f : r.residuals)
    j["residual"][f.field] = f.residual;
  return j;
}

/// Effective stresses and pore pressure through both models against Risnes's, as
/// `<name>.csv` (with `<name>_dem.csv` and `<name>_fem.csv` per model) and a plot.
void write_profiles(RunContext& context, const std::string& name, const std::string& title,
                    const Profile& dem_zone, const Profile& far_zone, const RisnesSolution& risnes,
                    double r_b1, double r_b2) {
  CsvTable table;
  table.columns = {"r [m]",
                   "sigma_r [Pa]",
                   "sigma_theta [Pa]",
                   "pressure [Pa]",
                   "model [DEM 0 FEM 1]",
                   "sigma_r Risnes [Pa]",
                   "sigma_theta Risnes [Pa]",
                   "pressure Risnes [Pa]"};
  const auto add = [&](const Profile& p, double model) {
    for (std::size_t k = 0; k < p.r.size(); ++k) {
      const RisnesPoint a = risnes.at(p.r[k]);
      table.rows.push_back({p.r[k], p.sigma_r[k], p.sigma_theta[k], p.pressure[k], model,
                            a.sigma_r - a.pressure, a.sigma_theta - a.pressure, a.pressure});
    }
  };
  add(dem_zone, 0.0);
  add(far_zone, 1.0);
  context.write_csv(name + ".csv", table);
  CsvTable dem_table, fem_table;
  dem_table.columns = fem_table.columns = table.columns;
  for (const auto& row : table.rows)
    (row[4] == 0.0 ? dem_table : fem_table).rows.push_back(row);
  context.write_csv(name + "_dem.csv", dem_table);
  context.write_csv(name + "_fem.csv", fem_table);
  PlotSpec plot;
  plot.title = title;
  plot.xlabel = "r [mm]";
  plot.ylabel = "effective stress [MPa]";
  plot.x_scale = 1e3;
  plot.y_scale = 1e-6;
  plot.series = {{name + "_dem.csv", "r [m]", "sigma_theta [Pa]", "sigma_theta DEM", "s"},
                 {name + "_dem.csv", "r [m]", "sigma_r [Pa]", "sigma_r DEM", "o"},
                 {name + "_fem.csv", "r [m]", "sigma_theta [Pa]", "sigma_theta FEM", "x"},
                 {name + "_fem.csv", "r [m]", "sigma_r [Pa]", "sigma_r FEM", "+"},
                 {name + ".csv", "r [m]", "sigma_theta Risnes [Pa]", "sigma_theta Risnes", "--"},
                 {name + ".csv", "r [m]", "sigma_r Risnes [Pa]", "sigma_r Risnes", "-"}};
  plot.vertical_lines = {r_b1, r_b2, risnes.plastic_radius()};
  context.plot(name, plot);
}

/// In-plane bulk modulus K = lambda + G of the DEM sample, measured in plane strain (platens
/// held) by its servo wall: the wall's stress goes from sigma_0 to sigma_0 (1 + step) and back. A
/// solid disc whose rim R moves by u carries sigma_r = 2 K u / R everywhere, so
/// K = delta sigma R / (2 |delta R|), with the wall stresses as measured, not as targeted.
struct StiffnessProbe {
  double in_plane_bulk = 0.0;  ///< Pa
  double stress_change = 0.0;  ///< Pa, measured
  double radius_change = 0.0;  ///< m
  bool converged = false;
};

StiffnessProbe probe_in_plane_bulk(dem::Simulation& sim, const dem::VesselWalls& walls,
                                   const SandingTest& t, double step, double force_tolerance,
                                   RunContext& context) {
  SandingTest probe = t;
  probe.stress_tolerance = std::min(t.stress_tolerance, 0.02 * step);
  probe.force_tolerance = force_tolerance;
  dem::SandProduction idle{dem::ProductionParameters{}};  // no well yet: nothing is produced
  StiffnessProbe result;
  result.converged = true;
  const auto settle = [&](double target, const std::string& label) {
    set_lateral_targets(sim, walls, target, target);
    auto progress = context.progress(label, "steps", probe.max_equilibrium_steps);
    const EquilibriumResult e = equilibrate(sim, idle, probe, progress);
    progress.finish();
    result.converged = result.converged && e.converged;
  };
  settle(t.sigma_H, "stiffness probe at the in-situ stress");
  const double stress0 = lateral_stress_H(sim, walls), radius0 = sim.walls()[walls.outer].radius;
  settle(t.sigma_H * (1.0 + step), "stiffness probe, loaded");
  result.stress_change = lateral_stress_H(sim, walls) - stress0;
  result.radius_change = sim.walls()[walls.outer].radius - radius0;
  result.in_plane_bulk =
      result.stress_change * radius0 / (2.0 * std::max(std::abs(result.radius_change), 1e-300));
  settle(t.sigma_H, "stiffness probe, unloaded");
  return result;
}

/// Isotropic load increment delta sigma (compression positive) at R_far on a disc 0..a of
/// in-plane bulk modulus K1 bonded to an annulus a..b (K2 = lambda2 + G2, G2), plane strain:
/// u = A1 r inside, u = A2 r + B2 / r outside, sigma_r = 2 K A - 2 G B / r^2 (tension positive).
/// Returns the radial displacement at a (m, negative inward) and the radial stress there (Pa,
/// compression positive).
std::pair<double, double> two_material_disc(double k1, double k2, double g2, double a, double b,
                                            double delta_sigma) {
  // Unknowns A1, A2, B2: u continuous at a, sigma_r continuous at a, sigma_r(b) = -delta_sigma.
  // u: A1 a = A2 a + B2 / a  ->  B2 = a^2 (A1 - A2)
  // sigma at a: 2 K1 A1 = 2 K2 A2 - 2 G2 (A1 - A2)  ->  A2 = A1 (K1 + G2) / (K2 + G2)
  // sigma at b: 2 K2 A2 - 2 G2 a^2 (A1 - A2) / b^2 = -delta_sigma
  const double c = (k1 + g2) / (k2 + g2);
  const double a1 = -delta_sigma / (2.0 * k2 * c - 2.0 * g2 * a * a * (1.0 - c) / (b * b));
  return {a1 * a, -2.0 * k1 * a1};
}

/// Radial components of the band force summed in equal angular sectors (N/m).
std::vector<double> sector_radial_forces(const std::vector<double>& force,
                                         const std::vector<std::array<double, 3>>& points,
                                         const SampleFrame& f, int n_sectors) {
  std::vector<double> sums(static_cast<std::size_t>(n_sectors), 0.0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double dx = points[i][0] - f.axis_x, dy = points[i][1] - f.axis_y;
    const double r = std::hypot(dx, dy);
    double th = std::atan2(dy, dx);
    if (th < 0.0)
      th += 2.0 * kPi;
    const auto k = std::min(static_cast<std::size_t>(th / (2.0 * kPi) * n_sectors),
                            static_cast<std::size_t>(n_sectors - 1));
    sums[k] += (force[3 * i] * dx + force[3 * i + 1] * dy) / r;
  }
  return sums;
}

/// Mean radial displacement of the far field on the circle r (m), over 16 directions.
double mean_radial_displacement(const fem::BiotSolver<2>& solver, const SampleFrame& f, double r) {
  std::vector<std::array<double, 3>> points;
  for (int k = 0; k < 16; ++k) {
    const double th = 2.0 * kPi * (k + 0.5) / 16.0;
    points.push_back({f.axis_x + r * std::cos(th), f.axis_y + r * std::sin(th), 0.0});
  }
  double sum = 0.0;
  const auto samples = solver.evaluate(points);
  for (int k = 0; k < 16; ++k) {
    const double th = 2.0 * kPi * (k + 0.5) / 16.0;
    sum += samples[k].displacement[0] * std::cos(th) + samples[k].displacement[1] * std::sin(th);
  }
  return sum / 16.0;
}

void set_outer_stress(coupling::FemParticipant& far, double total_stress) {
  fem::BoundaryConditions bc = far.solver().parameters().boundary;
  for (auto& c : bc.mechanical)
    if (c.boundary == fem::BoundaryId::outer) {
      c.type = fem::MechanicalType::normal_stress;
      c.value = total_stress;
    }
  far.solver().set_boundary_conditions(bc);
}

/// The near field's flow model, alive as long as the simulation steps (the cycle's seepage
/// coupling is registered with it).
struct NearFlowModel {
  NearFlowModel(dem::Simulation& sim, const spf::GridParameters& grid, const NearFlow& p)
      : flow(grid, p.flow), cycle(sim, flow, p.permeability, cycle_parameters(p)) {}
  static spf::CycleParameters cycle_parameters(const NearFlow& p) {
    spf::CycleParameters c;
    c.steady_flow = true;
    c.tolerance = p.block_tolerance;
    c.max_iterations = static_cast<int>(p.iterations);
    return c;
  }
  spf::DarcyFlow flow;
  spf::SpfCycle cycle;
};

/// Steady radial flow through a uniform permeability from P_0 at R_far to P_w at R_w: the
/// closed form both models solve while every block still has k_0.
struct RadialFlow {
  double r_w, r_far, p_w, p_0, mobility, height;
  double pressure(double r) const {
    return p_w + (p_0 - p_w) * std::log(r / r_w) / std::log(r_far / r_w);
  }
  /// Volume rate into the well (m^3/s).
  double well_inflow() const {
    return 2.0 * kPi * height * mobility * (p_0 - p_w) / std::log(r_far / r_w);
  }
};

/// How well the coupled flow of the first SPF iteration meets the closed form (every block at
/// k_0): the largest pressure error through both models as a fraction of P_0 - P_w, and the
/// flux each model passes (into the well, across the interface) against the closed form.
nlohmann::json flow_check(const RadialFlow& exact, const spf::DarcyFlow& flow,
                          const coupling::FemParticipant& far, const Profile& far_zone) {
  const double dp = std::abs(exact.p_0 - exact.p_w);
  double near_error = 0.0, far_error = 0.0;
  const spf::CylindricalGrid& grid = flow.grid();
  const spf::GridParameters& g = grid.parameters();
  for (std::size_t n = 0; n < grid.n_nodes(); ++n) {
    const dem::Vec3 x = grid.node_position(n);
    const double r = std::hypot(x.x - g.centre_x, x.y - g.centre_y);
    near_error = std::max(near_error, std::abs(flow.pressure()[n] - exact.pressure(r)) / dp);
  }
  for (std::size_t k = 0; k < far_zone.r.size(); ++k)
    far_error =
        std::max(far_error, std::abs(far_zone.pressure[k] - exact.pressure(far_zone.r[k])) / dp);
  const double q_exact = exact.well_inflow();
  const double q_well = flow.boundary_fluxes().well;
  const double q_interface = far.solver().boundary_flux(fem::BoundaryId::interface) * exact.height;
  return {{"pressure_max_error_near_field", near_error},
          {"pressure_max_error_far_field", far_error},
          {"well_inflow_m3_per_s", q_well},
          {"interface_flux_m3_per_s", q_interface},
          {"closed_form_inflow_m3_per_s", q_exact},
          {"well_inflow_relative_error", std::abs(q_well - q_exact) / q_exact},
          {"interface_flux_relative_error", std::abs(q_interface - q_exact) / q_exact},
          {"flux_continuity_relative_error", std::abs(q_well - q_interface) / q_exact}};
}

/// The flow coupling of one SPF iteration: far field and flow grid to a common interface
/// pressure and flux.
coupling::CouplingScheme make_flow_scheme(coupling::FarFieldFlow& far_flow,
                                          coupling::NearFieldFlow& near_flow, const NearFlow& p,
                                          const RadialFlow& exact, double r_b1) {
  const double q_scale = exact.well_inflow() / (2.0 * kPi * r_b1 * exact.height);
  const double p_scale = std::max({std::abs(exact.p_0), std::abs(exact.p_w), 1.0});
  coupling::SchemeParameters scheme;
  scheme.relaxation = coupling::Relaxation::aitken;
  // The unrelaxed iteration multiplies a flux error by the conductance ratio of the near to the
  // far field, ln(R_far/R_b1) / ln(R_b1/R_w); omega = ln(R_b1/R_w) / ln(R_far/R_w) removes it
  // for a uniform permeability, Aitken's factor for the blocks as they are.
  scheme.initial_omega = std::log(r_b1 / exact.r_w) / std::log(exact.r_far / exact.r_w);
  scheme.max_iterations = 50;
  return coupling::CouplingScheme(
      far_flow, near_flow,
      {{coupling::kInterfacePressure, coupling::Direction::first_to_second, false,
        p.pressure_tolerance, p_scale},
       {coupling::kInterfaceFlux, coupling::Direction::second_to_first, true, p.flux_tolerance,
        q_scale}},
      scheme);
}

/// The produced sand over the SPF iterations of every drawdown step: sand_curve.csv and a plot.
void write_sand_curve(RunContext& context, const CsvTable& curve) {
  context.write_csv("sand_curve.csv", curve);
  PlotSpec plot;
  plot.title = "Produced sand over the SPF iterations (drawdown steps)";
  plot.xlabel = "SPF iteration";
  plot.ylabel = "produced sand [g]";
  plot.y_scale = 1e3;
  plot.series = {{"sand_curve.csv", "iteration [1]", "produced sand [kg]", "produced sand", "o-"}};
  context.plot("sand_curve", plot);
}

/// 5. SPF iterations after the dry drilled state: the flow through both models (every block at
/// k_0 in the first, checked against the closed form), the load step its pressures make (the
/// seepage forces on the grains, the near field's fluid pushing on the far field), the update
/// of the blocks' porosity and permeability; until the blocks stop changing. Then the profiles
/// against Risnes with flow.
nlohmann::json run_flow_iterations(
    const HybridScene& scene, dem::Simulation& sim, const SampleFrame& frame, NearFlowModel& model,
    coupling::FemParticipant& far,
    const std::function<coupling::WindowReport(const std::string&)>& mechanical_window,
    const dem::SandProduction& production, double r_b1, double r_b2, RunContext& context) {
  const SandingTest& t = scene.test;
  const spf::FlowParameters& fp = scene.near_flow.flow;
  const RadialFlow exact{
      t.well_radius,     scene.far.outer_radius,         fp.well_pressure,
      fp.outer_pressure, fp.permeability / fp.viscosity, model.flow.grid().parameters().height};
  context.set_phase("SPF initialisation (measurement spheres of the flow grid)");
  model.cycle.initialise();
  coupling::FarFieldFlow far_flow(far, coupling::interface_points(model.flow.grid()));
  coupling::NearFieldFlow near_flow(model.flow);
  coupling::CouplingScheme flow_scheme =
      make_flow_scheme(far_flow, near_flow, scene.near_flow, exact, r_b1);
  flow_scheme.initialize();

  std::vector<double> well_pressures = {fp.well_pressure};
  well_pressures.insert(well_pressures.end(), scene.near_flow.drawdown.begin(),
                        scene.near_flow.drawdown.end());
  nlohmann::json steps = nlohmann::json::array(), check;
  CsvTable curve;
  curve.columns = {"iteration [1]", "well pressure [Pa]", "produced sand [kg]",
                   "well inflow [m^3/s]", "largest block change [1]"};
  bool converged = false;
  unsigned int total_iterations = 0;
  for (std::size_t step = 0; step < well_pressures.size(); ++step) {
    model.flow.set_well_pressure(well_pressures[step]);
    nlohmann::json iterations = nlohmann::json::array();
    converged = false;
    for (unsigned int it = 1; it <= scene.near_flow.iterations && !converged; ++it) {
      const std::string label =
          (well_pressures.size() > 1 ? "drawdown step " + std::to_string(step + 1) + ", "
                                     : std::string()) +
          "flow iteration " + std::to_string(it);
      context.set_phase(label + ": flow");
      const coupling::WindowReport fr = flow_scheme.advance_window(1.0);
      if (++total_iterations == 1)
        check = flow_check(exact, model.flow, far,
                           far_field_profile(far.solver(), frame, r_b1, scene.far.outer_radius,
                                             scene.far.profile_points));
      const std::vector<double> p_interface = far_flow.field(coupling::kInterfacePressure);
      far.solver().set_boundary_normal_stress_at_points(fem::BoundaryId::interface,
                                                        far_flow.points(), p_interface);
      const coupling::WindowReport mr = mechanical_window(label);
      const spf::UpdateChange change = model.cycle.update_blocks(0.0);
      converged = change.max() < scene.near_flow.block_tolerance;
      context.log(label + ": flow coupling " + std::to_string(fr.iterations) + " iterations (" +
                  (fr.converged ? "converged" : "NOT converged") + "), well inflow " +
                  dem::format_number(model.flow.boundary_fluxes().well) +
                  " m^3/s; largest block change " + dem::format_number(change.max()) + " (" +
                  spf::UpdateChange::name(change.largest) + ", block " +
                  std::to_string(change.block) + "); produced sand " +
                  dem::format_number(production.cumulative_mass()) + " kg");
      iterations.push_back(
          {{"flow", to_json(fr)},
           {"mechanics", to_json(mr)},
           {"well_inflow_m3_per_s", model.flow.boundary_fluxes().well},
           {"largest_block_change", change.max()},
           {"largest_block_change_quantity", spf::UpdateChange::name(change.largest)},
           {"produced_sand_kg", production.cumulative_mass()}});
      curve.rows.push_back({static_cast<double>(total_iterations), well_pressures[step],
                            production.cumulative_mass(), model.flow.boundary_fluxes().well,
                            change.max()});
    }
    steps.push_back({{"well_pressure_Pa", well_pressures[step]},
                     {"iterations", iterations},
                     {"converged", converged},
                     {"produced_sand_kg", production.cumulative_mass()}});
  }
  write_sand_curve(context, curve);

  context.set_phase("reports with flow");
  const Profile dem_zone = measure_profile(sim, frame, r_b1, t, &model.flow);
  const Profile far_zone = far_field_profile(far.solver(), frame, r_b1, scene.far.outer_radius,
                                             scene.far.profile_points);
  RisnesInput in = scene.reference;
  in.outer_pressure = fp.outer_pressure;
  in.inner_pressure = well_pressures.back();
  const RisnesSolution risnes(in);
  write_profiles(context, "profile_hybrid_flow",
                 "Hybrid with flow: effective stresses against Risnes", dem_zone, far_zone, risnes,
                 r_b1, r_b2);
  const ZoneErrors dem_err = elastic_errors(dem_zone, risnes);
  const ZoneErrors far_err = elastic_errors(far_zone, risnes);
  context.log(
      "with flow: sigma'_theta against Risnes where it is elastic: DEM zone mean " +
      percent_or_none(dem_err, dem_err.mean) + ", far field mean " +
      percent_or_none(far_err, far_err.mean) + "; plastic radius DEM " +
      dem::format_number(peak_radius(dem_zone)) + " m (sigma'_theta peak), " +
      describe_envelope(dem_zone, scene) + ", Risnes " +
      dem::format_number(risnes.plastic_radius()) +
      " m; first iteration's flow against "
      "the closed form: pressure within " +
      dem::format_number(100.0 * std::max(check["pressure_max_error_near_field"].get<double>(),
                                          check["pressure_max_error_far_field"].get<double>())) +
      " % of P_0 - P_w, well inflow " +
      dem::format_number(100.0 * check["well_inflow_relative_error"].get<double>()) +
      " %, interface flux " +
      dem::format_number(100.0 * check["interface_flux_relative_error"].get<double>()) + " %");
  return {{"outer_pressure_Pa", fp.outer_pressure},
          {"well_pressure_Pa", well_pressures.back()},
          {"iterations", steps.back()["iterations"]},
          {"drawdown_steps", steps},
          {"converged", converged},
          {"first_iteration_against_closed_form", check},
          {"plastic_radius_dem_m", peak_radius(dem_zone)},
          {"plastic_radius_envelope", envelope_json(dem_zone, scene)},
          {"plastic_radius_risnes_m", risnes.plastic_radius()},
          {"elastic_sigma_theta_error", to_json(dem_err, far_err)},
          {"hoop_force_balance_relative_error",
           hoop_force_balance_error(dem_zone, far_zone, t.well_radius, r_b1, scene.far.outer_radius,
                                    t.sigma_H + fp.outer_pressure, fp.well_pressure)}};
}

void run_hybrid(const dealii::ParameterHandler& prm, RunContext& context) {
  const HybridScene scene = read_hybrid(prm);
  const SandingTest& t = scene.test;
  const auto t_start = std::chrono::steady_clock::now();
  auto& res = context.results();

  // 1. The DEM sample under the far-field stress.
  dem::Simulation sim;
  scene.material.apply_to(sim);
  sim.set_threads(t.threads);
  const LoadedSample sample = prepare_loaded_sample(scene.material, t, sim, context);
  const SampleFrame frame = frame_of(scene.material.packing.vessel);
  const dem::VesselWalls& walls = sample.walls;
  const double r_b2 = sim.walls()[walls.outer].radius;
  const double r_b1 = r_b2 - scene.far.band_width;
  const double height = sim.walls()[walls.top].point.z - sim.walls()[walls.bottom].point.z;

  // The DEM material's stiffness as it is, against the far field's (plane strain, platens held).
  hold_platens(sim, walls);
  context.set_phase("stiffness probe");
  const StiffnessProbe probe =
      probe_in_plane_bulk(sim, walls, t, scene.far.probe_step, scene.dem.force_tolerance, context);
  // lambda + G = E / (2 (1 + nu) (1 - 2 nu)) in plane strain.
  const double nu = scene.far.poisson_ratio;
  HybridScene matched = scene;
  if (scene.far.young_modulus == 0.0)
    matched.far.young_modulus = 2.0 * probe.in_plane_bulk * (1.0 + nu) * (1.0 - 2.0 * nu);
  const double g_far = matched.far.young_modulus / (2.0 * (1.0 + nu));
  const double k_far = g_far / (1.0 - 2.0 * nu);
  const double mismatch = k_far / probe.in_plane_bulk - 1.0;
  context.log("stiffness: DEM in-plane bulk modulus (lambda + G) " +
              dem::format_number(probe.in_plane_bulk) + " Pa, far field's " +
              dem::format_number(k_far) + " Pa (" + dem::format_number(100.0 * mismatch) + " %)");
  if (scene.far.young_modulus == 0.0)
    context.log("far field's Young modulus from the probe: " +
                dem::format_number(matched.far.young_modulus) +
                " Pa at nu = " + dem::format_number(nu));
  if (std::abs(mismatch) > 0.1)
    context.log(
        "warning: the far field's stiffness differs from the DEM material's by more than "
        "10 %; a far field with Young modulus " +
        dem::format_number(scene.far.young_modulus / (1.0 + mismatch)) +
        " Pa (at its Poisson ratio) would match (Far field/Young modulus)");

  // 2. The band takes over from the servo wall, which is moved out of reach.
  context.set_phase("overlap band");
  dem::Wall& outer_wall = sim.walls()[walls.outer];
  outer_wall.servo = false;
  outer_wall.radial_velocity = 0.0;
  outer_wall.radius = 10.0 * r_b2;
  const Band band = select_band(sim, frame, r_b1);
  context.log("overlap band " + dem::format_number(r_b1) + " to " + dem::format_number(r_b2) +
              " m: " + std::to_string(band.ids.size()) + " grains; far field to " +
              dem::format_number(scene.far.outer_radius) + " m");
  coupling::DemParticipantSettings dem_settings = scene.dem;
  dem_settings.slab_height = height;
  dem::SandProduction production(scene.production);
  coupling::DemParticipant near(sim, band.ids, dem_settings);
  coupling::FemParticipant far(far_field_parameters(matched, r_b1), band.points);
  // Floors of the residuals (coupling_scheme.h): the mean band force per grain at the in-situ
  // stress, and the displacement the far field would make at R_b1 if the band pushed nothing
  // (a hole in an infinite plate, u = sigma_0 R / 2G).
  const double point_force_scale =
      t.sigma_H * 2.0 * kPi * r_b1 / static_cast<double>(band.ids.size());
  const double displacement_scale = t.sigma_H * r_b1 / (2.0 * g_far);
  coupling::CouplingScheme scheme(
      far, near,
      {{coupling::kBandDisplacement, coupling::Direction::first_to_second, false,
        scene.displacement_tolerance, displacement_scale},
       {coupling::kBandForce, coupling::Direction::second_to_first, true, scene.force_tolerance,
        point_force_scale}},
      scene.scheme);
  scheme.initialize();

  nlohmann::json windows = nlohmann::json::array();
  const auto run_window = [&](const std::string& label) {
    context.set_phase(label);
    const coupling::WindowReport r = scheme.advance_window(1.0);
    const coupling::DemIterationReport& d = near.last_iteration();
    context.log(label + ": " + std::to_string(r.iterations) + " iterations, " +
                (r.converged ? "converged" : "NOT converged") + "; displacement residual " +
                dem::format_number(r.residual(coupling::kBandDisplacement)) + ", force residual " +
                dem::format_number(r.residual(coupling::kBandForce)) + ", omega " +
                dem::format_number(r.omega) + "; last DEM iteration " + std::to_string(d.steps) +
                " steps, unbalanced force ratio " + dem::format_number(d.unbalanced_force_ratio));
    nlohmann::json j = to_json(r);
    j["label"] = label;
    windows.push_back(j);
    return r;
  };
  run_window("reference state");

  // Patch test: an isotropic load increment at R_far on the undrilled composite, against the
  // closed form of a DEM disc (its probed K) bonded to the far field; and how evenly the band
  // hands the increment over (the spread of its force around the circle).
  const std::vector<double> force_reference = near.field(coupling::kBandForce);
  const double u_reference = mean_radial_displacement(far.solver(), frame, r_b1);
  const double delta_sigma = scene.far.probe_step * t.sigma_H;
  const double p0 = outer_pore_pressure(scene);
  set_outer_stress(far, t.sigma_H + delta_sigma + p0);
  run_window("patch test");
  const double u_patch = mean_radial_displacement(far.solver(), frame, r_b1) - u_reference;
  const auto [u_exact, sigma_interface] = two_material_disc(probe.in_plane_bulk, k_far, g_far, r_b1,
                                                            scene.far.outer_radius, delta_sigma);
  const int n_sectors = 12;
  const std::vector<double> f_patch =
      sector_radial_forces(near.field(coupling::kBandForce), band.points, frame, n_sectors);
  const std::vector<double> f_ref =
      sector_radial_forces(force_reference, band.points, frame, n_sectors);
  const double f_exact = sigma_interface * r_b1 * 2.0 * kPi / n_sectors;
  double ghost = 0.0, mean_increment = 0.0;
  for (int k = 0; k < n_sectors; ++k) {
    const double d = f_patch[k] - f_ref[k];
    mean_increment += d / n_sectors;
    ghost += (d - f_exact) * (d - f_exact) / n_sectors;
  }
  ghost = std::sqrt(ghost) / std::abs(f_exact);
  context.log("patch test: radial displacement increment at R_b1 " + dem::format_number(u_patch) +
              " m, closed form " + dem::format_number(u_exact) + " m; band force increment " +
              dem::format_number(mean_increment) + " N/m per sector, closed form " +
              dem::format_number(f_exact) + ", scatter " + dem::format_number(100.0 * ghost) +
              " %");
  set_outer_stress(far, t.sigma_H + p0);
  run_window("patch test unloaded");

  // 3. Drilling and the load step it makes.
  const dem::DrillResult drilled = drill_well(frame, t, sim, context);
  near.set_stepper([&](dem::Simulation& s, long n) { production.step(s, n); });
  const coupling::WindowReport drilled_step = run_window("drilled");

  // 4. Profiles through both models against Risnes for the whole cylinder.
  context.set_phase("reports");
  Profile dem_zone = measure_profile(sim, frame, r_b1, t, nullptr);
  std::fill(dem_zone.pressure.begin(), dem_zone.pressure.end(), p0);  // uniform before flow
  const Profile far_zone = far_field_profile(far.solver(), frame, r_b1, scene.far.outer_radius,
                                             scene.far.profile_points);
  const RisnesSolution risnes(scene.reference);
  write_profiles(context, "profile_hybrid", "Hybrid: DEM near field, FEM far field, against Risnes",
                 dem_zone, far_zone, risnes, r_b1, r_b2);
  const ZoneErrors dem_err = elastic_errors(dem_zone, risnes);
  const ZoneErrors far_err = elastic_errors(far_zone, risnes);

  res["grains"] = sample.n_grains;
  res["bonds"] = sample.n_bonds;
  res["drilled_grains"] = drilled.n_removed;
  res["band"] = {{"inner_radius_m", r_b1},
                 {"outer_radius_m", r_b2},
                 {"grains", band.ids.size()},
                 {"slab_height_m", height}};
  res["far_field"] = {{"outer_radius_m", scene.far.outer_radius},
                      {"young_modulus_Pa", matched.far.young_modulus},
                      {"poisson_ratio", nu},
                      {"cells", far.solver().n_cells()},
                      {"dofs", far.solver().n_dofs()}};
  res["coupling"] = {{"windows", windows},
                     {"converged", drilled_step.converged},
                     {"dem_steps", near.total_steps()}};
  res["plastic_radius_dem_m"] = peak_radius(dem_zone);
  res["plastic_radius_envelope"] = envelope_json(dem_zone, scene);
  res["plastic_radius_risnes_m"] = risnes.plastic_radius();
  res["elastic_sigma_theta_error"] = to_json(dem_err, far_err);
  res["stiffness"] = {{"dem_in_plane_bulk_modulus_Pa", probe.in_plane_bulk},
                      {"far_field_in_plane_bulk_modulus_Pa", k_far},
                      {"relative_difference", mismatch},
                      {"probe_converged", probe.converged}};
  res["patch_test"] = {
      {"stress_increment_Pa", delta_sigma},
      {"radial_displacement_increment_m", u_patch},
      {"radial_displacement_increment_closed_form_m", u_exact},
      {"displacement_relative_error", std::abs(u_patch - u_exact) / std::abs(u_exact)},
      {"band_force_increment_relative_error",
       std::abs(mean_increment - f_exact) / std::abs(f_exact)},
      {"band_force_sector_scatter", ghost}};
  res["hoop_force_balance_relative_error"] = hoop_force_balance_error(
      dem_zone, far_zone, t.well_radius, r_b1, scene.far.outer_radius, t.sigma_H + p0, p0);
  context.log("sigma_theta against Risnes where it is elastic: DEM zone mean " +
              percent_or_none(dem_err, dem_err.mean) + ", far field mean " +
              percent_or_none(far_err, far_err.mean) + "; plastic radius DEM " +
              dem::format_number(peak_radius(dem_zone)) + " m (sigma_theta peak), " +
              describe_envelope(dem_zone, scene) + ", Risnes " +
              dem::format_number(risnes.plastic_radius()) + " m");

  // 5. With flow: SPF iterations through both models.
  std::unique_ptr<NearFlowModel> near_flow_model;
  if (t.flow) {
    spf::GridParameters grid = scene.near_flow.grid;
    grid.inner_radius = t.well_radius;
    grid.outer_radius = r_b1;
    grid.bottom = sim.walls()[walls.bottom].point.z;
    grid.height = height;
    context.log("near-field flow grid: " + dem::format_number(grid.inner_radius) + " to " +
                dem::format_number(grid.outer_radius) + " m, " + dem::format_number(grid.height) +
                " m high (the loaded sample and its band)");
    near_flow_model = std::make_unique<NearFlowModel>(sim, grid, scene.near_flow);
    res["with_flow"] = run_flow_iterations(scene, sim, frame, *near_flow_model, far, run_window,
                                           production, r_b1, r_b2, context);
  }
  write_sand_production(context, production, sim.time());
  Section section;
  section.axis_x = frame.axis_x;
  section.axis_y = frame.axis_y;
  section.well_radius = t.well_radius;
  const BreakCounts breaks = write_breakout_map(
      context, "breakout", "Bond breaks (red tension, blue shear)", sim.bonds(), section);
  res["bond_breaks_tension"] = breaks.tension;
  res["bond_breaks_shear"] = breaks.shear;
  res["wall_seconds"] = seconds_since(t_start);

  context.write_text("far_field.vtu", far.solver().vtu());
  dem::SnapshotSeries snapshots(context.output_dir() / "particles", "particles");
  snapshots.write_particles(sim.particles(), sim.time());
  const std::filesystem::path plots = context.output_dir() / "plots";
  context.log("produced sand " + dem::format_number(1e3 * production.cumulative_mass()) + " g (" +
              std::to_string(production.cumulative_grains()) + " grains); curves: " +
              (plots / (t.flow ? "sand_curve.png" : "sand_production.png")).string());
  context.log("breakout map: " + (plots / "breakout.png").string() +
              "; stress profiles against "
              "Risnes: " +
              (plots / (t.flow ? "profile_hybrid_flow.png" : "profile_hybrid.png")).string());
  context.log("ParaView: far field " + (context.output_dir() / "far_field.vtu").string() +
              ", grains " + snapshots.xdmf_path().string());
}

}  // namespace

std::vector<Scene> hybrid_scenes() {
  return {{"hybrid-twc",
           "thick-walled cylinder or wellbore: bonded DEM near the well, plane-strain Biot FEM "
           "far field, joined in an overlap band; dry, or with the steady flow from P_0 through "
           "both models and a drawdown schedule",
           declare_hybrid, run_hybrid, check_hybrid}};
}

}  // namespace sandbridge::bridge
