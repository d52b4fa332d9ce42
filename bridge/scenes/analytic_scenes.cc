// Closed-form scenes: the reference solutions, run like any other scene so that their profiles
// and plots sit beside the numerical ones.

#include <deal.II/base/parameter_handler.h>

#include <chrono>
#include <cmath>

#include "bridge/analytic/risnes.h"
#include "bridge/input/input_checks.h"
#include "bridge/run/run_context.h"
#include "bridge/scenes/scene.h"
#include "bridge/scenes/wellbore_parameters.h"

namespace sandbridge::bridge {

namespace {

void declare_risnes(dealii::ParameterHandler& prm) {
  WellboreParameters::declare_parameters(prm);
  prm.enter_subsection("Risnes profile");
  prm.declare_entry("Number of points", "200", dealii::Patterns::Integer(2, 100000),
                    "Points of the radial profile between the inner and the outer radius, graded "
                    "geometrically towards the well. Units: 1.");
  prm.leave_subsection();
}

struct RisnesScene {
  WellboreParameters wellbore;
  long n_points = 0;
};

RisnesScene read_risnes(const dealii::ParameterHandler& const_prm) {
  RisnesScene scene;
  scene.wellbore.parse_parameters(const_prm);
  auto& prm = const_cast<dealii::ParameterHandler&>(const_prm);  // getters are non-const
  prm.enter_subsection("Risnes profile");
  scene.n_points = prm.get_integer("Number of points");
  prm.leave_subsection();
  const auto& loading = scene.wellbore.loading;
  require_input(loading.sigma_H == loading.sigma_h, "Loading/Sigma H", loading.sigma_H,
                "equal to Sigma h: the Risnes solution is axisymmetric");
  return scene;
}

void check_risnes(const dealii::ParameterHandler& prm) {
  read_risnes(prm);
}

void run_risnes(const dealii::ParameterHandler& prm, RunContext& context) {
  const RisnesScene scene = read_risnes(prm);
  const WellboreParameters& wellbore = scene.wellbore;
  const long n_points = scene.n_points;

  const auto start = std::chrono::steady_clock::now();
  const RisnesSolution solution(wellbore.risnes_input());
  const double Ri = wellbore.geometry.inner_radius, R0 = wellbore.geometry.outer_radius;
  const double Rc = solution.plastic_radius();

  CsvTable profile;
  profile.columns = {"r [m]",         "sigma_r [Pa]",     "sigma_theta [Pa]",
                     "pressure [Pa]", "sigma_r_eff [Pa]", "sigma_theta_eff [Pa]",
                     "plastic [1]"};
  for (long i = 0; i < n_points; ++i) {
    const double r = Ri * std::pow(R0 / Ri, static_cast<double>(i) / (n_points - 1));
    const RisnesPoint p = solution.at(r);
    profile.rows.push_back({r, p.sigma_r, p.sigma_theta, p.pressure, p.sigma_r - p.pressure,
                            p.sigma_theta - p.pressure, p.plastic ? 1.0 : 0.0});
  }
  context.timer().add(
      "closed form",
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  context.write_csv("risnes_profile.csv", profile);

  context.results()["plastic_radius_m"] = Rc;
  context.results()["plastic_thickness_m"] = Rc - Ri;
  context.results()["fully_plastic"] = solution.fully_plastic();
  context.results()["flow_rate_m3_per_s"] = solution.flow_rate();
  context.results()["peak_sigma_theta_Pa"] = solution.at(Rc).sigma_theta;
  context.log("Risnes et al. (1982), thesis Eq. 3.24-3.28: plastic radius " +
              std::to_string(Rc * 1e3) + " mm, plastic thickness " +
              std::to_string((Rc - Ri) * 1e3) + " mm, flow rate " +
              std::to_string(solution.flow_rate() * 1e6) + " cm^3/s");
  if (solution.fully_plastic())
    context.log("warning: the whole cylinder yields");

  PlotSpec plot;
  plot.title = "Risnes et al. (1982): stresses around the well";
  plot.xlabel = "r [mm]";
  plot.ylabel = "stress, pressure [MPa]";
  plot.x_scale = 1e3;
  plot.y_scale = 1e-6;
  plot.series = {
      {"risnes_profile.csv", "r [m]", "sigma_r_eff [Pa]", "effective sigma_r", "-"},
      {"risnes_profile.csv", "r [m]", "sigma_theta_eff [Pa]", "effective sigma_theta", "-"},
      {"risnes_profile.csv", "r [m]", "pressure [Pa]", "pore pressure", "--"}};
  plot.vertical_lines = {Rc};
  context.plot("risnes_profile", plot);
}

}  // namespace

std::vector<Scene> analytic_scenes() {
  return {{"risnes-analytic",
           "Risnes et al. (1982) elastic-plastic stress and pressure profiles around a well",
           declare_risnes, run_risnes, check_risnes}};
}

}  // namespace sandbridge::bridge
