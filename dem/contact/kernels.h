#pragma once
// Contact force kernels: pure functions of the contact geometry, the relative motion and the
// tangential history, inlined into the contact loop. Convention: the unit normal n points from
// particle i to particle j (or from the particle to the wall); the overlap is positive in
// contact; v_rel is the velocity of i's contact point relative to j's; the force returned acts on
// i (j receives its negative). The tangential history `shear` is the elastic tangential
// displacement (m), carried from step to step and rotated with the contact plane.

#include <cmath>

#include "dem/core/vec3.h"

namespace sandbridge::dem {

/// Per-particle normal stiffness of the linear law from its radius and the contact modulus,
/// k = 4 R E_c (thesis Eq. 4.31).
inline double particle_stiffness_from_modulus(double radius, double contact_modulus) {
  return 4.0 * radius * contact_modulus;
}

/// Two springs in series, K = k1 k2 / (k1 + k2) (thesis Eq. 4.9); an infinite (rigid) partner is
/// given as k2 = 0 and returns k1.
inline double series_stiffness(double k1, double k2) {
  if (k2 <= 0.0)
    return k1;
  if (k1 <= 0.0)
    return k2;
  return k1 * k2 / (k1 + k2);
}

/// Damping ratio zeta of a linear spring-dashpot whose coefficient of restitution is e,
/// from e = exp(-pi zeta / sqrt(1 - zeta^2)); e = 1 gives 0.
inline double damping_ratio_from_restitution(double e) {
  if (e >= 1.0)
    return 0.0;
  const double l = std::log(e);
  return -l / std::sqrt(M_PI * M_PI + l * l);
}

/// Dashpot coefficient 2 zeta sqrt(m k) (N s/m).
inline double dashpot_coefficient(double zeta, double effective_mass, double stiffness) {
  return 2.0 * zeta * std::sqrt(effective_mass * stiffness);
}

/// Reduced mass m1 m2 / (m1 + m2); a rigid or fixed partner is given as m2 = 0 and returns m1.
inline double effective_mass(double m1, double m2) {
  if (m2 <= 0.0)
    return m1;
  return m1 * m2 / (m1 + m2);
}

/// Energy terms of one contact over one step (J), filled only when asked for.
struct ContactEnergy {
  double strain = 0.0;    ///< stored elastic energy at the end of the step
  double damping = 0.0;   ///< dissipated by the dashpots during the step
  double friction = 0.0;  ///< dissipated by Coulomb slip during the step
};

/// Normal and tangential coefficients of a contact, evaluated by the law for this overlap.
struct ContactCoefficients {
  double kn = 0.0;  ///< normal stiffness, N/m (linear) or tangent-free Hertz prefactor (see below)
  double ks = 0.0;  ///< tangential stiffness, N/m
  double cn = 0.0;  ///< normal dashpot, N s/m
  double cs = 0.0;  ///< tangential dashpot, N s/m
  double friction = 0.0;
};

/// Rotates the tangential history into the current contact plane, keeping its length
/// (the spring turns with the contact instead of shrinking).
inline void rotate_shear_history(const Vec3& n, Vec3& shear) {
  const double q = dot(shear, n);
  if (q == 0.0)
    return;
  const double before = norm2(shear);
  shear -= q * n;
  // Length kept: scale sqrt(b / a) = 1 / sqrt(1 - eps), eps = q^2 / b. The contact plane turns
  // by a tiny angle per step (eps ~ 1e-12 is typical); below 1e-4 the series
  // 1 + eps/2 + 3 eps^2/8 is accurate to 1e-12 and eps is needed to single precision only.
  const float eps = static_cast<float>(q * q) / static_cast<float>(before);
  if (eps < 1.0e-4f) {
    const double e = static_cast<double>(eps);
    shear = (1.0 + e * (0.5 + 0.375 * e)) * shear;
  } else {
    const double after = norm2(shear);
    if (after > 0.0)
      shear = std::sqrt(before / after) * shear;
  }
}

/// Elastic normal force magnitude of the linear law, F = k U (thesis Eq. 3.2).
inline double linear_normal_force(double kn, double overlap) {
  return kn * overlap;
}

/// Elastic normal force of Hertz, F = 4/3 E* sqrt(R*) d^(3/2).
inline double hertz_normal_force(double e_star, double r_star, double overlap) {
  return 4.0 / 3.0 * e_star * std::sqrt(r_star) * overlap * std::sqrt(overlap);
}

/// Common core of the linear and Hertz-Mindlin laws once the coefficients are known for this
/// overlap: elastic normal force fn_elastic (N, >0 repulsive), a normal dashpot, an incremental
/// tangential spring with Coulomb slip (thesis Eq. 3.1-3.3). Returns the force on i.
/// fn_pore is a normal force the pore water carries at the contact (the water elements of
/// Eq. 5.4): it pushes the grains apart but, by the effective stress principle, does not add to
/// the friction limit, which is mu times the grains' own normal force.
template <bool kEnergy>
inline Vec3 spring_dashpot_force(const ContactCoefficients& c, double fn_elastic, const Vec3& n,
                                 const Vec3& v_rel, double dt, Vec3& shear, ContactEnergy* energy,
                                 double fn_pore = 0.0) {
  const double vn = dot(v_rel, n);  // > 0 approaching
  const Vec3 vt = v_rel - vn * n;
  const double fn = fn_elastic + c.cn * vn;  // carried by the grains: the effective part
  rotate_shear_history(n, shear);
  shear += dt * vt;
  Vec3 fs = -c.ks * shear;  // elastic tangential force on i (Eq. 3.3)
  const double fs_max = c.friction * (fn > 0.0 ? fn : 0.0);
  const double fs2 = norm2(fs);
  double slip_work = 0.0;
  Vec3 f_damp_t{0.0, 0.0, 0.0};
  if (fs2 > fs_max * fs_max) {
    // Coulomb slip: the spring is cut back to the friction limit; the dashpot is idle.
    const double scale = fs_max / std::sqrt(fs2);
    if constexpr (kEnergy)
      slip_work = std::sqrt(fs2) * (1.0 - scale) / c.ks * fs_max;
    fs = scale * fs;
    shear = scale * shear;
  } else {
    f_damp_t = -c.cs * vt;
  }
  if constexpr (kEnergy) {
    // Tangential spring energy only; the caller adds the normal elastic energy of its law.
    energy->strain = c.ks > 0.0 ? 0.5 * norm2(fs) / c.ks : 0.0;
    energy->damping = (c.cn * vn * vn - dot(f_damp_t, vt)) * dt;
    energy->friction = slip_work;
  }
  return fs + f_damp_t - (fn + fn_pore) * n;
}

/// Linear law coefficients (PFC style): normal stiffness kn (series of the two particles,
/// Eq. 4.9), ks = ratio kn, dashpots for a coefficient of restitution through zeta.
inline ContactCoefficients linear_coefficients(double kn, double ks_over_kn, double zeta,
                                               double m_eff, double friction) {
  ContactCoefficients c;
  c.kn = kn;
  c.ks = ks_over_kn * kn;
  c.cn = zeta > 0.0 ? dashpot_coefficient(zeta, m_eff, c.kn) : 0.0;
  c.cs = zeta > 0.0 ? dashpot_coefficient(zeta, m_eff, c.ks) : 0.0;
  c.friction = friction;
  return c;
}

/// Linear law coefficients of a particle pair from the per-particle stiffnesses and masses, with
/// one division and one square root: kn = k_i k_j / (k_i + k_j) (Eq. 4.9),
/// m* = m_i m_j / (m_i + m_j), dashpots 2 zeta sqrt(m* k). sqrt_ratio = sqrt(ks/kn).
inline ContactCoefficients linear_pair_coefficients(double ki, double kj, double mi, double mj,
                                                    double ks_over_kn, double sqrt_ratio,
                                                    double zeta, double friction) {
  const double ksum = ki + kj, msum = mi + mj;
  const double inv = 1.0 / (ksum * msum);
  ContactCoefficients c;
  c.kn = ki * kj * msum * inv;
  c.ks = ks_over_kn * c.kn;
  const double m_eff = mi * mj * ksum * inv;
  // The dashpot coefficient in single precision (relative 6e-8): a shorter latency in the
  // contact loop for no visible change of the restitution.
  c.cn = zeta > 0.0 ? 2.0 * zeta * static_cast<double>(std::sqrt(static_cast<float>(m_eff * c.kn)))
                    : 0.0;
  c.cs = c.cn * sqrt_ratio;
  c.friction = friction;
  return c;
}

/// Hertz-Mindlin (no slip) coefficients at overlap d: normal tangent stiffness
/// 2 E* sqrt(R* d), tangential stiffness 8 G* sqrt(R* d); dashpots after Tsuji with the
/// restitution factor beta = ln e / sqrt(ln^2 e + pi^2). `kn` holds the secant stiffness
/// 4/3 E* sqrt(R* d) (for the time step estimate); the normal force is hertz_normal_force.
inline ContactCoefficients hertz_mindlin_coefficients(double e_star, double g_star, double r_star,
                                                      double overlap, double zeta, double m_eff,
                                                      double friction) {
  const double a = std::sqrt(r_star * overlap);  // contact radius
  ContactCoefficients c;
  c.kn = 4.0 / 3.0 * e_star * a;
  c.ks = 8.0 * g_star * a;
  if (zeta > 0.0) {
    const double sn = 2.0 * e_star * a;
    // 2 sqrt(5/6) beta sqrt(S m*) with beta = -zeta (the same damping ratio as the linear law).
    c.cn = 2.0 * std::sqrt(5.0 / 6.0) * zeta * std::sqrt(sn * m_eff);
    c.cs = 2.0 * std::sqrt(5.0 / 6.0) * zeta * std::sqrt(c.ks * m_eff);
  }
  c.friction = friction;
  return c;
}

/// Exact elastic energy of a Hertz contact, 8/15 E* sqrt(R*) d^(5/2) = 2/5 F d.
inline double hertz_strain_energy(double e_star, double r_star, double overlap) {
  return 0.4 * hertz_normal_force(e_star, r_star, overlap) * overlap;
}

/// Effective modulus E* = [(1-nu1^2)/E1 + (1-nu2^2)/E2]^-1; E2 = 0 means a rigid partner.
inline double hertz_effective_modulus(double e1, double nu1, double e2, double nu2) {
  double s = (1.0 - nu1 * nu1) / e1;
  if (e2 > 0.0)
    s += (1.0 - nu2 * nu2) / e2;
  return 1.0 / s;
}

/// Effective shear modulus G* = [(2-nu1)/G1 + (2-nu2)/G2]^-1, G = E / (2 (1 + nu));
/// E2 = 0 means a rigid partner.
inline double hertz_effective_shear_modulus(double e1, double nu1, double e2, double nu2) {
  double s = (2.0 - nu1) * 2.0 * (1.0 + nu1) / e1;
  if (e2 > 0.0)
    s += (2.0 - nu2) * 2.0 * (1.0 + nu2) / e2;
  return 1.0 / s;
}

}  // namespace sandbridge::dem
