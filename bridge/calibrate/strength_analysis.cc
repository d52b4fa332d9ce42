#include "bridge/calibrate/strength_analysis.h"

#include <algorithm>
#include <cmath>

namespace sandbridge::bridge {

namespace {

/// First point where `y` reaches `level` on the way up, interpolated: returns the fraction
/// between index k - 1 and k through `k`, or false.
bool first_crossing(const std::vector<double>& y, double level, std::size_t end, std::size_t& k,
                    double& t) {
  for (k = 1; k <= end && k < y.size(); ++k)
    if (y[k] >= level && y[k - 1] < level) {
      t = (level - y[k - 1]) / (y[k] - y[k - 1]);
      return true;
    }
  return false;
}

}  // namespace

CurveProperties analyse_curve(const CompressionCurve& c) {
  CurveProperties out;
  const std::vector<double>& s = c.axial_stress;
  const std::vector<double>& e = c.axial_strain;
  if (s.size() < 3 || e.size() != s.size())
    return out;
  const std::size_t peak =
      static_cast<std::size_t>(std::max_element(s.begin(), s.end()) - s.begin());
  const double rise = s[peak] - s.front();
  if (!(rise > 0.0) || peak == 0)
    return out;
  out.peak_axial_stress = s[peak];
  out.peak_strain = e[peak];
  out.peak_deviator = rise;
  std::size_t k = 0;
  double t = 0.0;
  if (!first_crossing(s, s.front() + 0.5 * rise, peak, k, t))
    return out;
  const double e50 = e[k - 1] + t * (e[k] - e[k - 1]);
  if (!(e50 > 0.0))
    return out;
  out.half_peak_strain = e50;
  out.secant_modulus = 0.5 * rise / e50;
  if (c.lateral_strain.size() == s.size()) {
    const double lat50 =
        c.lateral_strain[k - 1] + t * (c.lateral_strain[k] - c.lateral_strain[k - 1]);
    out.poisson_ratio = -(lat50 - c.lateral_strain.front()) / e50;
  }
  // Elastic slope: least squares over the rise from 10 % to 50 %, before the peak.
  double se = 0.0, ss = 0.0, see = 0.0, ses = 0.0;
  int n = 0;
  for (std::size_t i = 0; i <= peak; ++i) {
    const double f = (s[i] - s.front()) / rise;
    if (f < 0.1 || f > 0.5)
      continue;
    if (i > k)
      break;
    se += e[i];
    ss += s[i];
    see += e[i] * e[i];
    ses += e[i] * s[i];
    ++n;
  }
  if (n >= 2) {
    const double den = n * see - se * se;
    if (den > 0.0)
      out.elastic_modulus = (n * ses - se * ss) / den;
  }
  out.valid = true;
  return out;
}

MohrCoulombFit fit_mohr_coulomb(const std::vector<double>& x, const std::vector<double>& y) {
  MohrCoulombFit f;
  const std::size_t n = x.size();
  if (n < 2 || y.size() != n)
    return f;
  double sx = 0.0, sy = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    sx += x[i];
    sy += y[i];
  }
  const double mx = sx / static_cast<double>(n), my = sy / static_cast<double>(n);
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  if (!(sxx > 0.0))
    return f;
  f.slope = sxy / sxx;
  f.intercept = my - f.slope * mx;
  for (std::size_t i = 0; i < n; ++i)
    f.residuals.push_back(y[i] - f.sigma_1(x[i]));
  if (!(f.slope > 1.0))
    return f;
  // k = tan^2(45 + phi/2) = (1 + sin phi) / (1 - sin phi).
  const double sin_phi = (f.slope - 1.0) / (f.slope + 1.0);
  f.friction_angle_degrees = std::asin(sin_phi) * 180.0 / M_PI;
  f.cohesion = f.intercept / (2.0 * std::sqrt(f.slope));
  f.valid = f.intercept > 0.0;
  return f;
}

}  // namespace sandbridge::bridge
