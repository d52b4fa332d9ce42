// Pure-FEM scenes: the Biot far field alone, on the wellbore every scene shares.

#include <deal.II/base/parameter_handler.h>

#include <chrono>
#include <cmath>
#include <string>

#include "bridge/analytic/risnes.h"
#include "bridge/input/input_checks.h"
#include "bridge/run/run_context.h"
#include "bridge/scenes/scene.h"
#include "bridge/scenes/wellbore_parameters.h"
#include "fem/analytic/closed_forms.h"
#include "fem/biot_solver.h"

namespace sandbridge::bridge {

namespace {

constexpr double kPi = 3.14159265358979323846;

void declare_fem_wellbore(dealii::ParameterHandler& prm) {
  using dealii::Patterns::Bool;
  using dealii::Patterns::Double;
  using dealii::Patterns::Integer;
  using dealii::Patterns::Selection;
  WellboreParameters::declare_parameters(prm);
  prm.enter_subsection("FEM wellbore");
  prm.declare_entry("Geometry", "quarter annulus", Selection("quarter annulus|annulus"),
                    "Quarter annulus with symmetry planes (sigma_H along x), or the full annulus.");
  prm.declare_entry("Radial cells", "16", Integer(1, 4096),
                    "Cells across the annulus, graded geometrically towards the well. Units: 1.");
  prm.declare_entry("Circumferential cells", "8", Integer(1, 4096),
                    "Cells along each quarter circle. Units: 1.");
  prm.declare_entry("Global refinements", "1", Integer(0, 8),
                    "Uniform refinements of the initial mesh. Units: 1.");
  prm.declare_entry("Element", "Taylor-Hood", Selection("Taylor-Hood|Q1/Q1"),
                    "Finite element pair for displacement and pressure.");
  prm.declare_entry("Profile points", "100", Integer(2, 100000),
                    "Points of each radial profile, graded geometrically towards the well. "
                    "Units: 1.");
  prm.declare_entry("Write VTU", "true", Bool(),
                    "Write the displacement, pressure and stress fields as fem_wellbore.vtu. "
                    "Units: 1.");
  prm.declare_entry("Mohr-Coulomb plasticity", "false", Bool(),
                    "Solve with a perfectly plastic Mohr-Coulomb skeleton (Rock cohesion and "
                    "friction angle), else elastic. Units: 1.");
  prm.declare_entry("Dilation angle", "0", Double(0., 90.),
                    "Dilation angle of the plastic flow, at most the friction angle. Units: "
                    "degrees.");
  prm.declare_entry(
      "Load steps", "8", Integer(1, 10000),
      "Plasticity: drilling and drawdown applied in this many equal steps (cut when one fails: "
      "FEM plasticity/Minimum load step fraction). Units: 1.");
  prm.declare_entry("Profile angle", "0", Double(0., 90.),
                    "Angle from the sigma_H direction (x) of the first radial profile; the second "
                    "is 90 degrees from it, so a quarter annulus allows 0 only. Units: degrees.");
  prm.declare_entry("Linear solver", "direct", Selection("direct|iterative"),
                    "direct: sparse LU (MUMPS). iterative: flexible GMRES preconditioned by one "
                    "algebraic multigrid cycle on the displacement block and one on the "
                    "fixed-stress pressure Schur complement, to a relative residual of 1e-10; "
                    "for meshes too large to factorise. The two agree within that tolerance.");
  prm.declare_entry("Mode", "steady", Selection("steady|undrained|transient"),
                    "steady: drained steady state (Darcy flow without storage, the skeleton in "
                    "equilibrium with it), compared with the drained closed forms. undrained: "
                    "the instantaneous response to drilling and drawdown, without flow (the wall "
                    "nodes take the well pressure). transient: that undrained response, then "
                    "'Number of time steps' implicit Euler steps of 'Time step' with the final "
                    "loading; it tends to the steady state after a few times R_0^2 / c, with c "
                    "the consolidation coefficient (R_0^2 / c is about 3 ms for Table 3.1).");
  prm.declare_entry("Time step", "1e-5", Double(0.),
                    "Transient mode: implicit Euler time step, positive. Units: s.");
  prm.declare_entry("Number of time steps", "20", Integer(1, 1000000),
                    "Transient mode: number of implicit Euler steps after the undrained step. "
                    "Units: 1.");
  prm.leave_subsection();
  // The nonlinear solve of FEM wellbore/Mohr-Coulomb plasticity (the entries of FEM solver).
  prm.enter_subsection("FEM plasticity");
  fem::SolverParameters::declare_plasticity_entries(prm);
  prm.leave_subsection();
}

enum class FemWellboreMode { steady, undrained, transient };

const char* mode_name(FemWellboreMode m) {
  return m == FemWellboreMode::steady
             ? "steady"
             : (m == FemWellboreMode::undrained ? "undrained" : "transient");
}

struct FemWellboreScene {
  WellboreParameters wellbore;
  fem::BiotParameters biot;
  long n_points = 0;
  bool write_vtu = true;
  double profile_angle = 0.0;  ///< rad
  unsigned int load_steps = 1;
  FemWellboreMode mode = FemWellboreMode::steady;
};

FemWellboreScene read_fem_wellbore(const dealii::ParameterHandler& const_prm) {
  FemWellboreScene scene;
  scene.wellbore.parse_parameters(const_prm);
  auto& prm = const_cast<dealii::ParameterHandler&>(const_prm);  // getters are non-const
  prm.enter_subsection("FEM wellbore");
  const bool full = prm.get("Geometry") == "annulus";
  const auto n_r = static_cast<unsigned int>(prm.get_integer("Radial cells"));
  const auto n_c = static_cast<unsigned int>(prm.get_integer("Circumferential cells"));
  const auto n_ref = static_cast<unsigned int>(prm.get_integer("Global refinements"));
  const bool equal_order = prm.get("Element") == "Q1/Q1";
  scene.n_points = prm.get_integer("Profile points");
  scene.write_vtu = prm.get_bool("Write VTU");
  scene.profile_angle = prm.get_double("Profile angle") * kPi / 180.0;
  const bool plastic = prm.get_bool("Mohr-Coulomb plasticity");
  const double dilation = prm.get_double("Dilation angle");
  scene.load_steps = plastic ? static_cast<unsigned int>(prm.get_integer("Load steps")) : 1;
  const bool iterative = prm.get("Linear solver") == "iterative";
  const std::string mode = prm.get("Mode");
  scene.mode = mode == "undrained"
                   ? FemWellboreMode::undrained
                   : (mode == "transient" ? FemWellboreMode::transient : FemWellboreMode::steady);
  const double time_step = prm.get_double("Time step");
  const auto n_time_steps = static_cast<unsigned int>(prm.get_integer("Number of time steps"));
  prm.leave_subsection();
  prm.enter_subsection("FEM plasticity");
  scene.biot.solver.parse_plasticity_entries(prm);
  prm.leave_subsection();
  scene.biot.solver.check_plasticity("FEM plasticity");
  require_input(time_step > 0.0, "FEM wellbore/Time step", time_step, "a positive time step (s)");
  require_input(full || scene.profile_angle == 0.0, "FEM wellbore/Profile angle",
                scene.profile_angle * 180.0 / kPi,
                "0 on a quarter annulus (the second profile, 90 degrees on, would leave the "
                "mesh); other angles need Geometry = annulus");

  const auto& w = scene.wellbore;
  auto& b = scene.biot;
  b.mesh.geometry = full ? fem::Geometry::annulus : fem::Geometry::quarter_annulus;
  b.mesh.inner_radius = w.geometry.inner_radius;
  b.mesh.outer_radius = w.geometry.outer_radius;
  b.mesh.height = w.geometry.height;
  b.mesh.n_radial_cells = n_r;
  b.mesh.n_circumferential_cells = n_c;
  b.mesh.global_refinements = n_ref;
  b.material.youngs_modulus = w.rock.young_modulus;
  b.material.poisson_ratio = w.rock.poisson_ratio;
  b.material.biot_coefficient = w.rock.beta;
  b.material.biot_modulus = 0.0;  // from K_f and porosity
  b.material.fluid_bulk_modulus = w.fluid.bulk_modulus();
  b.material.porosity = w.rock.porosity;
  b.material.permeability = w.rock.permeability_elastic;
  b.material.viscosity = w.fluid.viscosity;
  b.material.plasticity = plastic;
  b.material.cohesion = w.rock.cohesion;
  b.material.friction_angle = w.rock.friction_angle;
  b.material.dilation_angle = dilation;
  require_input(w.rock.beta >= w.rock.porosity, "Rock/Beta", w.rock.beta,
                "a Biot coefficient not below the porosity (the FEM storage needs it)");
  b.solver.element = equal_order ? fem::Element::equal_order : fem::Element::taylor_hood;
  b.solver.linear_solver = iterative ? fem::LinearSolver::iterative : fem::LinearSolver::direct;
  b.solver.mode =
      scene.mode == FemWellboreMode::transient ? fem::Mode::transient : fem::Mode::steady;
  b.solver.undrained_initial_step = true;
  b.solver.time_step = time_step;
  b.solver.n_time_steps = n_time_steps;
  // The loading gives effective stresses at R_0; the in-situ total stress adds the pore pressure.
  const double p0 = w.loading.outer_pressure;
  b.initial.sigma_H = w.loading.sigma_H + p0;
  b.initial.sigma_h = w.loading.sigma_h + p0;
  b.initial.sigma_v = 0.5 * (w.loading.sigma_H + w.loading.sigma_h) + p0;
  b.initial.pore_pressure = p0;
  using fem::BoundaryId;
  using fem::HydraulicType;
  using fem::MechanicalType;
  auto mech = [](BoundaryId id, MechanicalType t, double v) {
    fem::MechanicalCondition c;
    c.boundary = id;
    c.type = t;
    c.value = v;
    return c;
  };
  auto hyd = [](BoundaryId id, double v) {
    fem::HydraulicCondition c;
    c.boundary = id;
    c.type = HydraulicType::pressure;
    c.value = v;
    return c;
  };
  b.boundary.mechanical = {
      mech(BoundaryId::well, MechanicalType::normal_stress, w.loading.well_pressure),
      mech(BoundaryId::outer, MechanicalType::in_situ, 0.0)};
  if (!full) {
    b.boundary.mechanical.push_back(mech(BoundaryId::symmetry_x, MechanicalType::roller, 0.0));
    b.boundary.mechanical.push_back(mech(BoundaryId::symmetry_y, MechanicalType::roller, 0.0));
  }
  b.boundary.hydraulic = {hyd(BoundaryId::well, w.loading.well_pressure),
                          hyd(BoundaryId::outer, p0)};
  b.check(2);
  return scene;
}

void check_fem_wellbore(const dealii::ParameterHandler& prm) {
  read_fem_wellbore(prm);
}

/// Mohr-Coulomb yield function on in-plane effective stresses (compression positive):
/// f = s1 - q s3 - C0, q = (1 + sin phi)/(1 - sin phi), C0 = 2 c cos phi/(1 - sin phi).
double mohr_coulomb(double s_a, double s_b, double cohesion, double phi) {
  const double s1 = std::max(s_a, s_b), s3 = std::min(s_a, s_b);
  const double q = (1.0 + std::sin(phi)) / (1.0 - std::sin(phi));
  const double c0 = 2.0 * cohesion * std::cos(phi) / (1.0 - std::sin(phi));
  return s1 - q * s3 - c0;
}

void run_fem_wellbore(const dealii::ParameterHandler& prm, RunContext& context) {
  const FemWellboreScene scene = read_fem_wellbore(prm);
  const auto& w = scene.wellbore;
  const double ri = w.geometry.inner_radius, ro = w.geometry.outer_radius;
  const double pw = w.loading.well_pressure, p0 = w.loading.outer_pressure;
  const double phi = w.rock.friction_angle * kPi / 180.0;
  const bool isotropic = w.loading.sigma_H == w.loading.sigma_h;

  auto tic = std::chrono::steady_clock::now();
  auto lap = [&](const std::string& phase) {
    const auto now = std::chrono::steady_clock::now();
    context.timer().add(phase, std::chrono::duration<double>(now - tic).count());
    tic = now;
  };
  const bool plastic = scene.biot.material.plasticity;
  const bool newton = scene.biot.solver.nonlinear_solver == fem::NonlinearSolver::newton;
  // Drilling and drawdown in load steps: the wall stress goes from the in-situ value to P_i and
  // the pressure at the wall from P_0 to P_i (one step when elastic).
  auto loading_at = [&](double s) {
    fem::BoundaryConditions bc = scene.biot.boundary;
    const double sigma_wall = w.loading.sigma_h + p0;
    for (auto& c : bc.mechanical) {
      if (c.boundary == fem::BoundaryId::well) {
        c.value = sigma_wall + s * (pw - sigma_wall);
      }
    }
    for (auto& c : bc.hydraulic) {
      if (c.boundary == fem::BoundaryId::well) {
        c.value = p0 + s * (pw - p0);
      }
    }
    return bc;
  };
  fem::BiotParameters first = scene.biot;
  first.boundary = loading_at(1.0 / scene.load_steps);
  fem::BiotSolver<2> solver(first);
  lap("FEM setup");
  // steady: each load step solved drained; undrained and transient: each load step undrained,
  // then (transient) the time steps with the final loading. A load step whose plastic solve
  // fails is cut (BiotSolver::solve_load_path).
  const fem::LoadPathStatistics path =
      solver.solve_load_path(loading_at, scene.load_steps, scene.mode != FemWellboreMode::steady);
  unsigned int iterations = path.nonlinear_iterations, linear_iterations = path.linear_iterations;
  auto count = [&] {
    iterations += solver.last_nonlinear_iterations();
    linear_iterations += solver.last_statistics().linear_iterations;
  };
  if (scene.mode == FemWellboreMode::transient) {
    for (unsigned int n = 0; n < scene.biot.solver.n_time_steps; ++n) {
      solver.advance(scene.biot.solver.time_step);
      count();
    }
  }
  lap("FEM assemble and solve");
  const bool iterative = scene.biot.solver.linear_solver == fem::LinearSolver::iterative;
  const std::string state =
      scene.mode == FemWellboreMode::steady
          ? "drained steady state"
          : (scene.mode == FemWellboreMode::undrained
                 ? "undrained response"
                 : "transient to t = " + std::to_string(solver.time()) + " s");
  context.log("FEM wellbore: " + std::to_string(solver.n_cells()) + " cells, " +
              std::to_string(solver.n_dofs()) + " dofs, " + state + ", " +
              (plastic ? "Mohr-Coulomb (" + std::to_string(scene.load_steps) + " load steps, " +
                             std::to_string(path.increments) + " increments after " +
                             std::to_string(path.cuts) + " cuts, " + std::to_string(iterations) +
                             (newton ? " Newton" : " fixed-point") + " iterations)"
                       : std::string("elastic")) +
              (iterative ? ", " + std::to_string(linear_iterations) + " FGMRES iterations"
                         : std::string(", direct solver")));

  std::vector<std::array<double, 3>> points;
  std::vector<double> radii;
  const double angles[2] = {scene.profile_angle, scene.profile_angle + 0.5 * kPi};
  // Between its vertices the Q2-mapped outer circle lies inside r = R_0, by up to
  // R_0 dtheta^4 / 512 (dtheta the cells' angle): the last profile point stays twice that inside,
  // so that a profile angle between vertices finds it in the mesh.
  const double dtheta =
      0.5 * kPi /
      (scene.biot.mesh.n_circumferential_cells * std::pow(2.0, scene.biot.mesh.global_refinements));
  const double outer_gap = std::max(1e-9, std::pow(dtheta, 4) / 256.0);
  for (const double theta : angles) {
    for (long i = 0; i < scene.n_points; ++i) {
      double r = ri * std::pow(ro / ri, static_cast<double>(i) / (scene.n_points - 1));
      r = std::min(std::max(r, ri * (1.0 + 1e-9)), ro * (1.0 - outer_gap));
      radii.push_back(r);
      points.push_back({{r * std::cos(theta), r * std::sin(theta), 0.0}});
    }
  }
  const auto samples = solver.evaluate(points);
  const RisnesSolution risnes(w.risnes_input());

  CsvTable profile;
  profile.columns = {"theta [rad]",
                     "r [m]",
                     "sigma_r [Pa]",
                     "sigma_theta [Pa]",
                     "sigma_r_eff [Pa]",
                     "sigma_theta_eff [Pa]",
                     "pressure [Pa]",
                     "u_r [m]",
                     "yield function [Pa]",
                     "elastic sigma_r [Pa]",
                     "elastic sigma_theta [Pa]",
                     "risnes sigma_r [Pa]",
                     "risnes sigma_theta [Pa]"};
  CsvTable profiles[2];
  for (auto& t : profiles) {
    t.columns = profile.columns;
  }
  double max_elastic_error = 0.0, elastic_scale = 0.0, yield_radius = ri;
  const fem::MaterialParameters& mat = solver.parameters().material;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const double theta = angles[k / scene.n_points];
    const double r = radii[k];
    const auto& s = samples[k];
    const double c = std::cos(theta), n = std::sin(theta);
    const double rr =
        s.total_stress[0] * c * c + s.total_stress[1] * n * n + 2.0 * s.total_stress[3] * c * n;
    const double tt =
        s.total_stress[0] * n * n + s.total_stress[1] * c * c - 2.0 * s.total_stress[3] * c * n;
    const double ur = s.displacement[0] * c + s.displacement[1] * n;
    const double a = mat.biot_coefficient;
    const double f = mohr_coulomb(rr - s.pressure, tt - s.pressure, w.rock.cohesion, phi);
    if (f > 1e-3 * w.rock.cohesion) {
      yield_radius = std::max(yield_radius, r);
    }
    // Elastic closed form: Risnes' elastic zone with R_c = R_i (isotropic, with flow), else
    // Kirsch (no flow; an infinite medium, so O((R_i/R_0)^2) off near the outer boundary).
    double e_rr = NAN, e_tt = NAN;
    if (isotropic) {
      const auto e = fem::analytic::risnes_elastic_stress(r, ri, ro, pw, w.loading.sigma_h + p0, pw,
                                                          p0, mat.poisson_ratio, a);
      e_rr = e.rr;
      e_tt = e.tt;
    } else if (p0 == pw) {
      const auto e = fem::analytic::kirsch_stress(r, theta, ri, w.loading.sigma_H + p0,
                                                  w.loading.sigma_h + p0, pw);
      e_rr = e.rr;
      e_tt = e.tt;
    }
    // The closed forms are drained: compared in steady mode only.
    if (std::isfinite(e_rr) && !plastic && scene.mode == FemWellboreMode::steady) {
      // A NaN difference must not vanish into the maximum (std::max drops it): it is the result.
      for (const double d : {std::abs(rr - e_rr), std::abs(tt - e_tt)})
        if (!std::isnan(max_elastic_error) && !(d <= max_elastic_error))
          max_elastic_error = d;
      elastic_scale = std::max({elastic_scale, std::abs(e_rr), std::abs(e_tt)});
    }
    const RisnesPoint rp = risnes.at(r);
    profiles[k / scene.n_points].rows.push_back({theta, r, rr, tt, rr - a * s.pressure,
                                                 tt - a * s.pressure, s.pressure, ur, f, e_rr, e_tt,
                                                 rp.sigma_r, rp.sigma_theta});
  }
  lap("profiles");
  context.write_csv("profile_sigma_H.csv", profiles[0]);
  context.write_csv("profile_sigma_h.csv", profiles[1]);
  if (scene.write_vtu) {
    context.write_text("fem_wellbore.vtu", solver.vtu());
    lap("VTU output");
  }

  if (plastic) {
    std::vector<std::array<double, 3>> qp;
    std::vector<double> eps_p;
    solver.plastic_points(qp, eps_p);
    double rc = ri;
    for (std::size_t i = 0; i < qp.size(); ++i) {
      if (eps_p[i] > 1e-7) {
        rc = std::max(rc, std::hypot(qp[i][0], qp[i][1]));
      }
    }
    context.results()["fem_plastic_radius_m"] = rc;
    context.results()["nonlinear_solver"] = newton ? "Newton" : "fixed point";
    context.results()["nonlinear_iterations"] = iterations;
    context.results()["load_increments"] = path.increments;
    context.results()["load_step_cuts"] = path.cuts;
    context.log("FEM Mohr-Coulomb plastic radius " + std::to_string(rc * 1e3) + " mm (Risnes " +
                std::to_string(risnes.plastic_radius() * 1e3) + " mm)");
  }
  const double quarter = scene.biot.mesh.geometry == fem::Geometry::quarter_annulus ? 4.0 : 1.0;
  // The undrained response has no flow (the flux of its pressure field would be a residual of
  // the jump at the wall nodes, not a rate).
  const bool flow = scene.mode != FemWellboreMode::undrained;
  const double rate =
      flow ? quarter * w.geometry.height * solver.boundary_flux(fem::BoundaryId::well) : 0.0;
  context.results()["n_dofs"] = solver.n_dofs();
  context.results()["n_cells"] = solver.n_cells();
  if (flow) {
    context.results()["flow_rate_m3_per_s"] = rate;
  }
  context.results()["risnes_flow_rate_m3_per_s"] = risnes.flow_rate();
  context.results()["elastic_yield_radius_m"] = yield_radius;
  context.results()["risnes_plastic_radius_m"] = risnes.plastic_radius();
  context.results()["wall_sigma_theta_Pa"] = profiles[0].rows.front()[3];
  context.results()["mid_radius_pressure_Pa"] =
      solver.pressure_at({{std::sqrt(ri * ro) * std::cos(scene.profile_angle),
                           std::sqrt(ri * ro) * std::sin(scene.profile_angle), 0.0}})[0];
  context.results()["mode"] = mode_name(scene.mode);
  context.results()["linear_solver"] = iterative ? "iterative" : "direct";
  context.results()["time_s"] = solver.time();
  if (iterative) {
    context.results()["linear_iterations"] = linear_iterations;
  }
  if (elastic_scale > 0.0) {
    context.results()["max_error_vs_elastic_closed_form_rel"] = max_elastic_error / elastic_scale;
  }
  context.log((flow ? "flow rate into the well " + std::to_string(rate * 1e6) + " cm^3/s"
                    : std::string("no flow in the undrained response")) +
              " (Risnes, drained: " + std::to_string(risnes.flow_rate() * 1e6) +
              " cm^3/s); elastic stresses exceed " + "Mohr-Coulomb out to r = " +
              std::to_string(yield_radius * 1e3) + " mm (Risnes plastic radius " +
              std::to_string(risnes.plastic_radius() * 1e3) + " mm)");
  if (elastic_scale > 0.0) {
    context.log("largest stress difference to the elastic closed form: " +
                std::to_string(100.0 * max_elastic_error / elastic_scale) + " %");
  }

  PlotSpec plot;
  plot.title = std::string("FEM wellbore (") + (plastic ? "Mohr-Coulomb" : "elastic") + ", " +
               (scene.mode == FemWellboreMode::steady ? std::string("drained") : state) +
               "): stresses along sigma_H";
  plot.xlabel = "r [mm]";
  plot.ylabel = "total stress [MPa]";
  plot.x_scale = 1e3;
  plot.y_scale = 1e-6;
  plot.series = {
      {"profile_sigma_H.csv", "r [m]", "sigma_r [Pa]", "FEM sigma_r", "-"},
      {"profile_sigma_H.csv", "r [m]", "sigma_theta [Pa]", "FEM sigma_theta", "-"},
      {"profile_sigma_H.csv", "r [m]", "elastic sigma_r [Pa]", "elastic closed form sigma_r", "--"},
      {"profile_sigma_H.csv", "r [m]", "elastic sigma_theta [Pa]",
       "elastic closed form sigma_theta", "--"},
      {"profile_sigma_H.csv", "r [m]", "risnes sigma_r [Pa]", "Risnes sigma_r (elastic-plastic)",
       ":"},
      {"profile_sigma_H.csv", "r [m]", "risnes sigma_theta [Pa]",
       "Risnes sigma_theta (elastic-plastic)", ":"}};
  plot.vertical_lines = {yield_radius};
  context.plot("fem_wellbore_stresses", plot);
}

}  // namespace

std::vector<Scene> fem_scenes() {
  return {{"fem-wellbore",
           "Pure-FEM Biot far field around the well (elastic or Mohr-Coulomb; drained, undrained "
           "or transient): sigma_r and sigma_theta against Risnes and Kirsch",
           declare_fem_wellbore, run_fem_wellbore, check_fem_wellbore}};
}

}  // namespace sandbridge::bridge
