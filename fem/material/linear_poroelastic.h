#pragma once
// Linear isotropic poroelastic law, evaluated in batch at the quadrature points of a cell. The
// coefficients are returned per point so that a heterogeneous or damaged rock needs no change in
// the assembly loop.

#include <cstddef>
#include <vector>

#include "fem/parameters.h"

namespace sandbridge::fem {

/// Coefficients of the u-p equations at n points (structure of arrays).
struct PoroelasticCoefficients {
  std::vector<double> lame_lambda;           ///< Pa
  std::vector<double> shear_modulus;         ///< Pa
  std::vector<double> biot_coefficient;      ///< 1
  std::vector<double> inverse_biot_modulus;  ///< 1/Pa
  std::vector<double> mobility;              ///< k/mu, m^2/(Pa s)
  void resize(std::size_t n);
};

/// Fills out (resized to n_points) from the drained elastic constants, storage and mobility of m.
void evaluate_linear_poroelastic(const MaterialParameters& m, std::size_t n_points,
                                 PoroelasticCoefficients& out);

}  // namespace sandbridge::fem
