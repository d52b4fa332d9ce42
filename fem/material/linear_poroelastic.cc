#include "fem/material/linear_poroelastic.h"

namespace sandbridge::fem {

void PoroelasticCoefficients::resize(std::size_t n) {
  lame_lambda.resize(n);
  shear_modulus.resize(n);
  biot_coefficient.resize(n);
  inverse_biot_modulus.resize(n);
  mobility.resize(n);
}

void evaluate_linear_poroelastic(const MaterialParameters& m, std::size_t n_points,
                                 PoroelasticCoefficients& out) {
  out.resize(n_points);
  const double lambda = m.lame_lambda();
  const double shear = m.shear_modulus();
  const double alpha = m.biot_coefficient;
  const double inv_m = m.inverse_biot_modulus();
  const double mobility = m.mobility();
  for (std::size_t q = 0; q < n_points; ++q) {
    out.lame_lambda[q] = lambda;
    out.shear_modulus[q] = shear;
    out.biot_coefficient[q] = alpha;
    out.inverse_biot_modulus[q] = inv_m;
    out.mobility[q] = mobility;
  }
}

}  // namespace sandbridge::fem
