#pragma once
// Mohr-Coulomb perfect plasticity with a non-associated flow rule (dilation angle psi), return
// mapping in principal stresses (de Souza Neto, Peric & Owen 2008, ch. 8): return to the main
// plane, to one of the two edges, or to the apex, each a small linear system because there is no
// hardening. Stresses here are tension positive, as in the solver's internals.
//
// The return also gives its derivative with respect to the trial stress, from which the solver's
// Newton iteration builds the consistent (algorithmic) tangent D = d sigma / d eps = T : C
// (mohr_coulomb_algorithmic_tangent).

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
/// Derivative of one Voigt array by another: [k][l] = d a_k / d b_l. Varying a shear entry
/// l >= 3 of b varies both symmetric tensor components (b_xy = b_yx) together.
using VoigtMatrix = std::array<std::array<double, 6>, 6>;

/// Which return the trial stress took.
enum class MohrCoulombReturnType {
  elastic,     ///< f(trial) <= 0, no return
  plane,       ///< onto the main plane (s1 - s3) + (s1 + s3) sin phi = 2 c cos phi
  edge_s1_s2,  ///< onto the edge s1 = s2 (main plane and the plane of s2, s3)
  edge_s2_s3,  ///< onto the edge s2 = s3 (main plane and the plane of s1, s2)
  apex,        ///< onto the apex, hydrostatic tension c cot phi
};

struct MohrCoulombResult {
  Voigt stress{{0.0, 0.0, 0.0, 0.0, 0.0, 0.0}};  ///< admissible stress, Pa
  MohrCoulombReturnType type = MohrCoulombReturnType::elastic;
  /// d stress / d trial (1), exact derivative of the return map where it is differentiable
  /// (away from the boundaries between the return types).
  VoigtMatrix dstress_dtrial{};
};

/// f = (s1 - s3) + (s1 + s3) sin phi - 2 c cos phi on the principal stresses s1 >= s2 >= s3
/// (tension positive). f <= 0 is admissible.
double mohr_coulomb_yield(const Voigt& stress, const MohrCoulombProperties& m);

/// Returns the admissible stress for an elastic trial stress; plastic is set when it yielded.
Voigt mohr_coulomb_return(const Voigt& trial, const MohrCoulombProperties& m, bool& plastic);

/// The return with its type and its derivative with respect to the trial stress.
MohrCoulombResult mohr_coulomb_return_with_tangent(const Voigt& trial,
                                                   const MohrCoulombProperties& m);

/// Consistent tangent D = d sigma / d eps = (d sigma / d trial) C for a trial stress
/// sigma_trial = sigma_n + C eps with isotropic elasticity C (Lame lambda, shear modulus G), in the
/// Voigt convention of VoigtMatrix (eps with tensor shear components, varied in pairs).
VoigtMatrix mohr_coulomb_algorithmic_tangent(const VoigtMatrix& dstress_dtrial, double lambda,
                                             double shear);

}  // namespace sandbridge::fem
