#pragma once
// Rolling resistance of the elastic-plastic spring-dashpot type (Ai, Chen, Rotter & Ooi 2011,
// Powder Technology 206, "model type C"; after Iwashita & Oda 1998): a rolling spring moment
// that grows with the relative rotation of the two spheres, capped at the fully mobilised
// moment mu_r R_r F_n, plus an optional viscous moment while the spring is elastic. It stands in
// for the resistance of angular grains that spheres lack. Conventions as contact/kernels.h: n
// from i to j, moments returned act on i (j receives the negative).

#include <cmath>

#include "dem/contact/kernels.h"
#include "dem/core/vec3.h"

namespace sandbridge::dem {

struct RollingCoefficients {
  double stiffness = 0.0;  ///< k_r (N m / rad)
  double limit = 0.0;      ///< fully mobilised moment M_m = mu_r R_r F_n (N m)
  double damping = 0.0;    ///< C_r (N m s / rad), acting in the elastic regime only
};

/// Rolling radius R_r = R_i R_j / (R_i + R_j); a wall (R_j = 0) gives R_i.
inline double rolling_radius(double ri, double rj) {
  return rj > 0.0 ? ri * rj / (ri + rj) : ri;
}

/// Rolling stiffness k_r = 2.25 k_n mu_r^2 R_r^2 (Ai et al. 2011, their choice for 3D, after
/// Iwashita & Oda): the spring reaches the limit after a rolling rotation of M_m / k_r =
/// F_n / (2.25 k_n mu_r R_r), i.e. after rolling through a fraction of the overlap.
inline double rolling_stiffness(double kn, double mu_r, double r_r) {
  return 2.25 * kn * mu_r * mu_r * r_r * r_r;
}

/// Fully mobilised rolling moment M_m = mu_r R_r F_n (N m), zero in tension.
inline double rolling_limit(double mu_r, double r_r, double fn) {
  return fn > 0.0 ? mu_r * r_r * fn : 0.0;
}

/// Equivalent rotational inertia of the rolling mode of the pair,
/// I_r = [1/(I_i + m_i R_i^2) + 1/(I_j + m_j R_j^2)]^-1; a wall (m_j = 0) gives I_i + m_i R_i^2.
inline double rolling_inertia(double ii, double mi, double ri, double ij, double mj, double rj) {
  const double a = ii + mi * ri * ri;
  if (mj <= 0.0)
    return a;
  const double b = ij + mj * rj * rj;
  return a * b / (a + b);
}

/// Viscous rolling coefficient C_r = eta_r 2 sqrt(I_r k_r): eta_r = 1 is critical damping of
/// the rolling spring.
inline double rolling_damping(double eta_r, double i_r, double k_r) {
  return eta_r > 0.0 ? 2.0 * eta_r * std::sqrt(i_r * k_r) : 0.0;
}

/// One step of the rolling spring: w_rel = w_i - w_j (rad/s), its part in the contact plane is
/// the rolling rotation rate (twisting about n is left to the bond or ignored). The spring
/// moment `spring` (the history, N m) is turned into the current contact plane, incremented by
/// -k_r dtheta_r and capped at the limit (plastic, no damping); below it the dashpot adds
/// -C_r w_r. Returns the moment on i. With kEnergy, adds the spring energy |M|^2 / (2 k_r), the
/// plastic work and the dashpot work of the step to `energy`.
template <bool kEnergy = false>
inline Vec3 rolling_resistance_moment(const RollingCoefficients& c, const Vec3& n,
                                      const Vec3& w_rel, double dt, Vec3& spring,
                                      ContactEnergy* energy = nullptr) {
  const Vec3 w_roll = w_rel - dot(w_rel, n) * n;
  // Into the current contact plane, keeping the length (the spring turns with the contact).
  const double q = dot(spring, n);
  if (q != 0.0) {
    const double before = norm2(spring);
    spring -= q * n;
    const double after = norm2(spring);
    if (after > 0.0)
      spring = std::sqrt(before / after) * spring;
  }
  spring -= (c.stiffness * dt) * w_roll;
  const double m2 = norm2(spring);
  Vec3 moment;
  if (m2 > c.limit * c.limit) {
    // Fully mobilised: the limit, no dashpot.
    const double trial = std::sqrt(m2);
    spring = (c.limit / trial) * spring;
    moment = spring;
    if constexpr (kEnergy)
      energy->friction += (trial - c.limit) / c.stiffness * c.limit;
  } else {
    moment = spring - c.damping * w_roll;
    if constexpr (kEnergy)
      energy->damping += c.damping * norm2(w_roll) * dt;
  }
  if constexpr (kEnergy)
    energy->strain += c.stiffness > 0.0 ? 0.5 * norm2(spring) / c.stiffness : 0.0;
  return moment;
}

}  // namespace sandbridge::dem
