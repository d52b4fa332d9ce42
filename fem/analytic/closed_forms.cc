#include "fem/analytic/closed_forms.h"

#include <cmath>

namespace sandbridge::fem::analytic {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

double terzaghi_initial_pressure(double load, double alpha, double inverse_m, double oedometric) {
  // alpha M q/(L + alpha^2 M) = alpha q/(L/M + alpha^2).
  return alpha * load / (oedometric * inverse_m + alpha * alpha);
}

double terzaghi_pressure(double z, double t, double height, double p0, double c) {
  double sum = 0.0;
  const double tau = c * t / (height * height);
  for (int k = 0; k < 2000; ++k) {
    const double m = (2.0 * k + 1.0) * kPi / 2.0;
    const double e = std::exp(-m * m * tau);
    const double term = (k % 2 == 0 ? 1.0 : -1.0) / (2.0 * k + 1.0) * std::cos(m * z / height) * e;
    sum += term;
    if (e < 1e-17) {
      break;
    }
  }
  return 4.0 * p0 / kPi * sum;
}

double terzaghi_degree_of_consolidation(double t, double height, double c) {
  double sum = 0.0;
  const double tau = c * t / (height * height);
  for (int k = 0; k < 20000; ++k) {
    const double m = (2.0 * k + 1.0) * kPi / 2.0;
    const double e = std::exp(-m * m * tau);
    sum += e / ((2.0 * k + 1.0) * (2.0 * k + 1.0));
    if (e < 1e-17) {
      break;
    }
  }
  return 1.0 - 8.0 / (kPi * kPi) * sum;
}

std::vector<double> mandel_roots(double nu, double nu_u, unsigned int n) {
  const double k = (1.0 - nu) / (nu_u - nu);
  std::vector<double> roots;
  for (unsigned int i = 0; i < n; ++i) {
    // g(a) = sin a - k a cos a changes sign on (i pi, i pi + pi/2).
    double lo = i * kPi + 1e-12, hi = i * kPi + kPi / 2.0 - 1e-12;
    auto g = [k](double a) { return std::sin(a) - k * a * std::cos(a); };
    double g_lo = g(lo);
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi);
      const double g_mid = g(mid);
      if ((g_mid < 0.0) == (g_lo < 0.0)) {
        lo = mid;
        g_lo = g_mid;
      } else {
        hi = mid;
      }
    }
    roots.push_back(0.5 * (lo + hi));
  }
  return roots;
}

double mandel_initial_pressure(double a, double force, double skempton_b, double nu_u) {
  return skempton_b * (1.0 + nu_u) * force / (3.0 * a);
}

double mandel_pressure(double x, double t, double a, double force, double skempton_b, double nu,
                       double nu_u, double c) {
  const double p0 = mandel_initial_pressure(a, force, skempton_b, nu_u);
  double sum = 0.0;
  for (const double an : mandel_roots(nu, nu_u, 400)) {
    const double s = std::sin(an), co = std::cos(an);
    const double e = std::exp(-an * an * c * t / (a * a));
    sum += s / (an - s * co) * (std::cos(an * x / a) - co) * e;
    if (e < 1e-17) {
      break;
    }
  }
  return 2.0 * p0 * sum;
}

double mandel_platen_displacement(double b, double t, double a, double force, double shear,
                                  double nu, double nu_u, double c) {
  double sum = 0.0;
  for (const double an : mandel_roots(nu, nu_u, 400)) {
    const double s = std::sin(an), co = std::cos(an);
    const double e = std::exp(-an * an * c * t / (a * a));
    sum += s * co / (an - s * co) * e;
    if (e < 1e-17) {
      break;
    }
  }
  return (-force * (1.0 - nu) / (2.0 * shear * a) + force * (1.0 - nu_u) / (shear * a) * sum) * b;
}

PolarStress lame_stress(double r, double r_i, double r_o, double p_i, double p_o) {
  const double d = r_o * r_o - r_i * r_i;
  const double a = (p_o * r_o * r_o - p_i * r_i * r_i) / d;
  const double b = (p_o - p_i) * r_i * r_i * r_o * r_o / d;
  return {a - b / (r * r), a + b / (r * r), 0.0};
}

double lame_radial_displacement(double r, double r_i, double r_o, double p_i, double p_o,
                                double shear, double nu) {
  // Tension positive: sigma_r = A - B/r^2, sigma_t = A + B/r^2; u = r/(2G)((1-2nu)A + B/r^2).
  const double d = r_o * r_o - r_i * r_i;
  const double a_t = -(p_o * r_o * r_o - p_i * r_i * r_i) / d;
  const double b_t = -(p_o - p_i) * r_i * r_i * r_o * r_o / d;
  return r / (2.0 * shear) * ((1.0 - 2.0 * nu) * a_t + b_t / (r * r));
}

PolarStress kirsch_stress(double r, double theta, double a, double sigma_H, double sigma_h,
                          double p_w) {
  const double mean = 0.5 * (sigma_H + sigma_h);
  const double dev = 0.5 * (sigma_H - sigma_h);
  const double a2 = a * a / (r * r);
  const double a4 = a2 * a2;
  const double c2 = std::cos(2.0 * theta), s2 = std::sin(2.0 * theta);
  PolarStress s;
  s.rr = mean * (1.0 - a2) + dev * (1.0 - 4.0 * a2 + 3.0 * a4) * c2 + p_w * a2;
  s.tt = mean * (1.0 + a2) - dev * (1.0 + 3.0 * a4) * c2 - p_w * a2;
  s.rt = -dev * (1.0 + 2.0 * a2 - 3.0 * a4) * s2;
  return s;
}

void kirsch_displacement(double r, double theta, double a, double sigma_H, double sigma_h,
                         double p_w, double shear, double nu, double& u_r, double& u_theta) {
  const double mean = 0.5 * (sigma_H + sigma_h);
  const double dev = 0.5 * (sigma_H - sigma_h);
  const double a2 = a * a / r;
  const double c2 = std::cos(2.0 * theta), s2 = std::sin(2.0 * theta);
  // Outward positive; drilling unloads the wall, which moves inward under compression.
  u_r = -a2 / (2.0 * shear) * ((mean - p_w) + dev * (4.0 * (1.0 - nu) - a * a / (r * r)) * c2);
  u_theta = a2 / (2.0 * shear) * dev * (2.0 * (1.0 - 2.0 * nu) + a * a / (r * r)) * s2;
}

double radial_darcy_pressure(double r, double r_i, double r_o, double p_i, double p_o) {
  return p_i + (p_o - p_i) * std::log(r / r_i) / std::log(r_o / r_i);
}

double radial_darcy_rate(double k, double h, double mu, double r_i, double r_o, double p_i,
                         double p_o) {
  return 2.0 * kPi * k * h * (p_o - p_i) / (mu * std::log(r_o / r_i));
}

PolarStress risnes_elastic_stress(double r, double r_c, double r_o, double sigma_rc,
                                  double sigma_ro, double p_c, double p_o, double nu, double beta) {
  const double f = r_c * r_c / (r_o * r_o - r_c * r_c);
  const double q = (r_o / r) * (r_o / r);
  const double eta = (1.0 - 2.0 * nu) / (2.0 * (1.0 - nu)) * beta;
  const double l = std::log(r_o / r_c);
  PolarStress s;
  s.rr = sigma_ro + (sigma_ro - sigma_rc) * f * (1.0 - q) -
         (p_o - p_c) * eta * (f * (1.0 - q) + std::log(r_o / r) / l);
  s.tt = sigma_ro + (sigma_ro - sigma_rc) * f * (1.0 + q) -
         (p_o - p_c) * eta * (f * (1.0 + q) + (std::log(r_o / r) - 1.0) / l);
  return s;
}

double duncan_fama_plastic_radius(double r_w, double sigma, double p_w, double cohesion,
                                  double friction_angle_rad) {
  const double sp = std::sin(friction_angle_rad);
  const double q = (1.0 + sp) / (1.0 - sp);
  const double c0 = 2.0 * cohesion * std::cos(friction_angle_rad) / (1.0 - sp);
  // Critical support pressure below which the wall yields.
  const double p_cr = (2.0 * sigma - c0) / (1.0 + q);
  if (p_w >= p_cr) {
    return r_w;
  }
  return r_w * std::pow(2.0 * (sigma * (q - 1.0) + c0) / ((1.0 + q) * ((q - 1.0) * p_w + c0)),
                        1.0 / (q - 1.0));
}

}  // namespace sandbridge::fem::analytic
