#include "dem/sdp/terzaghi.h"

#include <cmath>
#include <string>

#include "dem/core/parameters.h"

namespace sandbridge::dem::sdp {

namespace {
constexpr int kTerms = 20000;

double series_m(int m) {
  return 0.5 * M_PI * (2 * m + 1);  // M of Eq. 4.63
}

void require_time_factor(double t) {
  if (!(t >= 0.0))
    throw InputError("time factor T_v", format_number(t), ">= 0");
}
}  // namespace

double consolidation_coefficient(double k, double m_v, double gamma_w) {
  if (!(k > 0.0))
    throw InputError("permeability", format_number(k), "> 0 m/s");
  if (!(m_v > 0.0))
    throw InputError("coefficient of volume compressibility", format_number(m_v), "> 0 1/Pa");
  if (!(gamma_w > 0.0))
    throw InputError("unit weight of water", format_number(gamma_w), "> 0 N/m^3");
  return k / (m_v * gamma_w);
}

double time_factor(double c_v, double t, double d) {
  return c_v * t / (d * d);
}

double terzaghi_pressure_ratio(double z, double t) {
  require_time_factor(t);
  double sum = 0.0;
  for (int m = 0; m < kTerms; ++m) {
    const double M = series_m(m);
    const double decay = std::exp(-M * M * t);
    if (decay < 1e-300)
      break;
    sum += 2.0 / M * std::sin(M * z) * decay;
  }
  return sum;
}

double terzaghi_layer_pressure_ratio(double z1, double z2, double t) {
  require_time_factor(t);
  if (!(z2 > z1))
    throw InputError("layer depths", format_number(z1) + " .. " + format_number(z2),
                     "top above bottom");
  double sum = 0.0;
  for (int m = 0; m < kTerms; ++m) {
    const double M = series_m(m);
    const double decay = std::exp(-M * M * t);
    if (decay < 1e-300)
      break;
    sum += 2.0 / (M * M) * (std::cos(M * z1) - std::cos(M * z2)) * decay;
  }
  return sum / (z2 - z1);
}

double terzaghi_average_consolidation(double t) {
  require_time_factor(t);
  double sum = 0.0;
  for (int m = 0; m < kTerms; ++m) {
    const double M = series_m(m);
    const double decay = std::exp(-M * M * t);
    if (decay < 1e-300)
      break;
    sum += 2.0 / (M * M) * decay;
  }
  return 1.0 - sum;  // Eq. 4.67
}

}  // namespace sandbridge::dem::sdp
