#pragma once
// What a laboratory reads off compression tests, as functions of the measured curves: the peak,
// Young's modulus as the secant at 50 % of the peak (Schanz et al. 1999, as the thesis's
// calibration), the elastic slope by least squares below half the peak, Poisson's ratio at the
// same point, and the Mohr-Coulomb envelope fitted to the peaks of tests at several
// confinements.

#include <vector>

namespace sandbridge::bridge {

/// A compression test's record, compression positive. Strains are measured from the start of
/// axial loading; stresses are absolute.
struct CompressionCurve {
  double confining_stress = 0.0;       ///< sigma_3 (Pa), held by the lateral wall (0: unconfined)
  std::vector<double> axial_strain;    ///< (1)
  std::vector<double> axial_stress;    ///< sigma_1 (Pa)
  std::vector<double> lateral_strain;  ///< (1), compression positive (expansion is negative)
};

struct CurveProperties {
  bool valid = false;              ///< false when the curve has no peak above its start
  double peak_axial_stress = 0.0;  ///< sigma_1 at the peak (Pa)
  double peak_strain = 0.0;
  double peak_deviator = 0.0;  ///< increase of sigma_1 from the start to the peak (Pa)
  /// Secant modulus at half the peak: (half the deviator rise) / (axial strain there) (Pa).
  double secant_modulus = 0.0;
  double half_peak_strain = 0.0;
  /// Least-squares slope of sigma_1 over the points between 10 % and 50 % of the deviator rise.
  double elastic_modulus = 0.0;
  /// -(lateral strain) / (axial strain) at half the peak, the secant as for the modulus.
  double poisson_ratio = 0.0;
};

/// Reads the properties off a curve; the half-peak point is interpolated linearly between the
/// records around it.
CurveProperties analyse_curve(const CompressionCurve& curve);

/// sigma_1 = sigma_c + k sigma_3 fitted by least squares to the peaks, with
/// k = (1 + sin phi) / (1 - sin phi), c = sigma_c / (2 sqrt(k)).
struct MohrCoulombFit {
  bool valid = false;      ///< false with fewer than two distinct confinements or k <= 1
  double intercept = 0.0;  ///< sigma_c (Pa), the unconfined strength of the envelope
  double slope = 0.0;      ///< k (1)
  double cohesion = 0.0;   ///< c (Pa)
  double friction_angle_degrees = 0.0;
  std::vector<double> residuals;  ///< peak minus envelope at each test (Pa)
  double sigma_1(double sigma_3) const { return intercept + slope * sigma_3; }
};

MohrCoulombFit fit_mohr_coulomb(const std::vector<double>& sigma_3,
                                const std::vector<double>& peak_sigma_1);

}  // namespace sandbridge::bridge
