#include "bridge/analytic/risnes.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace sandbridge::bridge {

namespace {
constexpr double pi = 3.14159265358979323846;

void require(bool ok, const std::string& what) {
  if (!ok)
    throw std::invalid_argument("Risnes solution: " + what);
}
}  // namespace

double RisnesSolution::passive_coefficient() const {
  const double alpha = pi / 4 + in_.friction_angle / 2;
  return std::tan(alpha) * std::tan(alpha);
}

RisnesSolution::RisnesSolution(const RisnesInput& input) : in_(input) {
  require(in_.inner_radius > 0 && in_.outer_radius > in_.inner_radius,
          "needs 0 < inner radius < outer radius");
  require(in_.height > 0, "needs a positive height");
  require(in_.cohesion >= 0, "needs a non-negative cohesion");
  require(in_.friction_angle > 0 && in_.friction_angle < pi / 2,
          "needs a friction angle in (0, 90) degrees");
  require(in_.poisson_ratio > -1 && in_.poisson_ratio < 0.5, "needs -1 < Poisson ratio < 0.5");
  require(in_.viscosity > 0, "needs a positive viscosity");
  const bool flow = in_.outer_pressure != in_.inner_pressure;
  require(!flow || (in_.permeability_elastic > 0 && in_.permeability_plastic > 0),
          "needs positive permeabilities when the pressures differ");

  // The elastic solution (R_c = R_i) tells whether the wall yields at all.
  if (yield_at_boundary(in_.inner_radius) <= 0) {
    set_state(in_.inner_radius);
    return;
  }
  // The yield excess at the elastic zone's inner edge falls as that edge moves out; bisect for
  // its zero. 200 halvings reach round-off on any radius ratio.
  double lo = in_.inner_radius;
  double hi = in_.outer_radius * (1 - 1e-12);
  if (yield_at_boundary(hi) > 0) {
    fully_plastic_ = true;
    set_state(hi);
    return;
  }
  for (int i = 0; i < 200 && hi - lo > 1e-15 * in_.outer_radius; ++i) {
    const double mid = 0.5 * (lo + hi);
    (yield_at_boundary(mid) > 0 ? lo : hi) = mid;
  }
  set_state(0.5 * (lo + hi));
}

void RisnesSolution::set_state(double plastic_radius) {
  const double Ri = in_.inner_radius, R0 = in_.outer_radius, Rc = plastic_radius;
  plastic_radius_ = Rc;
  const double dP = in_.outer_pressure - in_.inner_pressure;
  if (dP == 0) {
    flow_rate_ = 0;
    pressure_at_boundary_ = in_.inner_pressure;
  } else {
    // Darcy through the plastic and the elastic ring in series; Eq. 3.26 when k_c = k_e.
    const double resistance =
        std::log(Rc / Ri) / in_.permeability_plastic + std::log(R0 / Rc) / in_.permeability_elastic;
    flow_rate_ = 2 * pi * in_.height * dP / (in_.viscosity * resistance);
    pressure_at_boundary_ =
        in_.inner_pressure + in_.viscosity * flow_rate_ /
                                 (2 * pi * in_.height * in_.permeability_plastic) *
                                 std::log(Rc / Ri);
  }
  // The plastic zone ends at sigma_rc; without one the elastic zone starts at the well pressure.
  sigma_r_at_boundary_ = Rc > Ri ? plastic_at(Rc).sigma_r : in_.inner_pressure;
}

RisnesPoint RisnesSolution::at(double r) const {
  return (r <= plastic_radius_ && plastic_radius_ > in_.inner_radius) ? plastic_at(r)
                                                                      : elastic_at(r);
}

RisnesPoint RisnesSolution::plastic_at(double r) const {
  // Eq. 3.24-3.25; A is the pressure-gradient term mu q / (2 pi h k_c).
  const double Ri = in_.inner_radius, Pi = in_.inner_pressure;
  const double gamma = passive_coefficient() - 1;  // gamma = tan^2(alpha) - 1
  const double tan_alpha = std::sqrt(passive_coefficient());
  const double A = flow_rate_ == 0 ? 0.0
                                   : in_.viscosity * flow_rate_ /
                                         (2 * pi * in_.height * in_.permeability_plastic);
  const double x = std::pow(r / Ri, gamma);
  const double B = (2 * in_.cohesion * tan_alpha - A) / gamma;
  RisnesPoint point;
  point.pressure = Pi + A * std::log(r / Ri);
  point.sigma_r = Pi + A * std::log(r / Ri) + B * (x - 1);
  point.sigma_theta = Pi + A * (1 + std::log(r / Ri)) + B * ((gamma + 1) * x - 1);
  point.plastic = true;
  return point;
}

RisnesPoint RisnesSolution::elastic_at(double r) const {
  // Eq. 3.27-3.28, with the total radial stress sigma_r0 = sigma'_r0 + P_0 at R_0.
  const double R0 = in_.outer_radius, Rc = plastic_radius_;
  const double Pc = pressure_at_boundary_, P0 = in_.outer_pressure;
  const double sigma_r0 = in_.outer_effective_radial_stress + P0;
  const double sigma_rc = sigma_r_at_boundary_;
  const double ratio = Rc * Rc / (R0 * R0 - Rc * Rc);
  const double s = (R0 / r) * (R0 / r);
  const double nu = in_.poisson_ratio;
  const double poro = (P0 - Pc) * (1 - 2 * nu) / (2 * (1 - nu)) * in_.beta;
  const double log_ratio = std::log(R0 / Rc);
  RisnesPoint point;
  point.sigma_r = sigma_r0 + (sigma_r0 - sigma_rc) * ratio * (1 - s) -
                  poro * (ratio * (1 - s) + std::log(R0 / r) / log_ratio);
  point.sigma_theta = sigma_r0 + (sigma_r0 - sigma_rc) * ratio * (1 + s) -
                      poro * (ratio * (1 + s) + (std::log(R0 / r) - 1) / log_ratio);
  point.pressure = Pc + (P0 - Pc) * std::log(r / Rc) / log_ratio;
  return point;
}

double RisnesSolution::yield_at_boundary(double trial_radius) const {
  RisnesSolution trial = *this;
  trial.set_state(trial_radius);
  const RisnesPoint edge = trial.elastic_at(trial_radius);
  const double q = passive_coefficient();
  const double C0 = 2 * in_.cohesion * std::sqrt(q);  // 2 c tan(alpha)
  return (edge.sigma_theta - edge.pressure) - (C0 + q * (edge.sigma_r - edge.pressure));
}

double duncan_fama_plastic_radius(double well_radius, double far_field_stress, double well_pressure,
                                  double cohesion, double friction_angle) {
  const double s = std::sin(friction_angle);
  const double q = (1 + s) / (1 - s);
  const double C0 = 2 * cohesion * std::cos(friction_angle) / (1 - s);
  const double critical = (2 * far_field_stress - C0) / (1 + q);
  if (well_pressure >= critical)
    return well_radius;  // the wall stays elastic
  return well_radius * std::pow(2 * (far_field_stress * (q - 1) + C0) /
                                    ((1 + q) * ((q - 1) * well_pressure + C0)),
                                1 / (q - 1));
}

double lame_tangential_stress(double inner_radius, double outer_radius, double inner_pressure,
                              double outer_pressure, double r) {
  const double a2 = inner_radius * inner_radius, b2 = outer_radius * outer_radius;
  const double A = (outer_pressure * b2 - inner_pressure * a2) / (b2 - a2);
  const double B = (outer_pressure - inner_pressure) * a2 * b2 / (b2 - a2);
  return A + B / (r * r);
}

}  // namespace sandbridge::bridge
