#pragma once
// Mohr-Coulomb perfect plasticity with a non-associated flow rule (dilation angle psi), return
// mapping in principal stresses (de Souza Neto, Peric & Owen 2008, ch. 8): return to the main
// plane, to one of the two edges, or to the apex, each a small linear system because there is no
// hardening. Stresses here are tension positive, as in the solver's internals.

#include <array>

namespace sandbridge::fem {

struct MohrCoulombProperties {
  double bulk_modulus = 0.0;    ///< K, Pa
  double shear_modulus = 0.0;   ///< G, Pa
  double cohesion = 0.0;        ///< c, Pa
  double friction_angle = 0.0;  ///< phi, rad
  double dilation_angle = 0.0;  ///< psi, rad
};

/// Symmetric 3x3 stress in Voigt order xx yy zz xy xz yz.
using Voigt = std::array<double, 6>;

/// f = (s1 - s3) + (s1 + s3) sin phi - 2 c cos phi on the principal stresses s1 >= s2 >= s3
/// (tension positive). f <= 0 is admissible.
double mohr_coulomb_yield(const Voigt& stress, const MohrCoulombProperties& m);

/// Returns the admissible stress for an elastic trial stress; plastic is set when it yielded.
Voigt mohr_coulomb_return(const Voigt& trial, const MohrCoulombProperties& m, bool& plastic);

}  // namespace sandbridge::fem
