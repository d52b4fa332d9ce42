// The critical time step of Simulation (thesis Eq. 3.21) from the stiffnesses acting on each
// grain, and its bound before a sample exists.

#include <algorithm>
#include <cmath>
#include <vector>

#include "dem/contact/kernels.h"
#include "dem/contact/rolling_resistance.h"
#include "dem/core/simulation.h"

namespace sandbridge::dem {

namespace {

/// Normal and tangential stiffness (N/m) of a contact for the time step.
struct ContactStiffness {
  double normal = 0.0, tangential = 0.0;
};

/// Hertz-Mindlin stiffnesses at overlap d, from the law's own coefficients
/// (hertz_mindlin_coefficients): the normal tangent stiffness dF/dd = 2 E* sqrt(R* d) (the
/// derivative of F = 4/3 E* sqrt(R*) d^(3/2), which is what a small oscillation about the current
/// overlap sees) and the Mindlin tangential stiffness 8 G* sqrt(R* d). Zero when not in overlap.
ContactStiffness hertz_mindlin_stiffness(double e_star, double g_star, double r_star,
                                         double overlap) {
  if (!(overlap > 0.0))
    return {};
  const ContactCoefficients c =
      hertz_mindlin_coefficients(e_star, g_star, r_star, overlap, 0.0, 0.0, 0.0);
  return {1.5 * c.kn, c.ks};
}

/// Rayleigh time step of a Hertz-Mindlin sphere, pi R sqrt(rho / G) / (0.1631 nu + 0.8766): the
/// time a Rayleigh wave takes to cross it.
double rayleigh_time_step(double radius, double mass, double shear_modulus, double nu) {
  const double rho = mass / (4.0 / 3.0 * M_PI * radius * radius * radius);
  return M_PI * radius * std::sqrt(rho / shear_modulus) / (0.1631 * nu + 0.8766);
}

}  // namespace

double single_grain_time_step(const ContactParameters& contact, double radius, double density) {
  const double mass = density * 4.0 / 3.0 * M_PI * radius * radius * radius;
  if (contact.law == ContactLaw::linear)
    return std::sqrt(mass / particle_stiffness_from_modulus(radius, contact.contact_modulus));
  const double nu = contact.poisson_ratio;
  return rayleigh_time_step(radius, mass, contact.young_modulus / (2.0 * (1.0 + nu)), nu);
}

void check_time_step_for_grains(const IntegrationParameters& integration,
                                const ContactParameters& contact, double smallest_radius,
                                double density) {
  if (!(integration.time_step > 0.0))
    return;
  const double bound = single_grain_time_step(contact, smallest_radius, density);
  if (integration.time_step > bound)
    throw InputError("Integration/time step", dem::format_number(integration.time_step),
                     "at most the critical time step, which for the smallest grain (radius " +
                         dem::format_number(smallest_radius) + " m) alone is already " +
                         dem::format_number(bound) +
                         " s (sqrt(m/k), thesis Eq. 3.21); 0 takes the safety factor of it");
}

double Simulation::critical_time_step() const {
  // Sum of the stiffnesses acting on each particle (contacts in overlap or just touching, walls,
  // bonds; the larger of kn and ks per contact), or, under the linear law, its own stiffness
  // when it touches nothing. Touching pairs count: a lattice of touching spheres loads them at
  // its first step, and the time step is only revised when the neighbour list is rebuilt.
  // dt = min sqrt(m / k_sum) (thesis Eq. 3.21, as PFC). The tangential mode of a sphere has
  // omega^2 <= 3.5 ks/m, stable for dt < 1.07 sqrt(m / ks), so it adds no tighter bound; bond
  // bending adds sqrt(I / (kn_bar I_bond)) and rolling resistance sqrt(I / k_r) with the
  // rolling stiffnesses k_r of the particle's contacts summed as the bending ones.
  //
  // Why every law sums its contacts, walls included: the central-difference update of a mass
  // on springs, x_{n+1} - 2 x_n + x_{n-1} = -(k_sum / m) dt^2 x_n, is stable only for
  // omega dt <= 2 with omega^2 = k_sum / m, and a wall presses on a grain as one more spring in
  // that sum (linear: k_w in series with the grain's, Eq. 4.9; Hertz-Mindlin: a Hertz contact
  // with R* = R and the wall's E). Under Hertz-Mindlin the stiffness is the tangent one at the
  // current overlap, k_n = dF/dd = 2 E* sqrt(R* d) (with F = 4/3 E* sqrt(R*) d^(3/2)), and
  // k_s = 8 G* sqrt(R* d). The Rayleigh time step pi R sqrt(rho / G) / (0.1631 nu + 0.8766)
  // bounds stiff grains at small overlaps only: k_n grows with sqrt(d), and soft grains under
  // confinement overlap so far that sqrt(m / k_sum) is the smaller one (E = 1e8 Pa,
  // R = 0.45 mm at 0.2 MPa: d ~ 6 % of R, k_n ~ 8.5e3 N/m, sqrt(m / k_sum) ~ 4.5 us against a
  // Rayleigh step of 12.5 us). Both bounds are taken, the smaller wins.
  const ParticleSystem& p = particles_;
  const std::size_t n = p.size();
  std::vector<double> k_sum(n, 0.0), k_rotation(n, 0.0);
  const bool linear = contact_.law == ContactLaw::linear;
  const bool rolling = contact_.rolling_resistance;
  const double mu_r = contact_.rolling_friction;
  const double e_young = contact_.young_modulus, nu = contact_.poisson_ratio;
  const double e_star = linear ? 0.0 : hertz_effective_modulus(e_young, nu, e_young, nu);
  const double g_star = linear ? 0.0 : hertz_effective_shear_modulus(e_young, nu, e_young, nu);
  if (neighbors_.built_for(n)) {
    neighbors_.for_each_pair([&](std::uint32_t i, std::uint32_t j, std::uint8_t s, const Vec3&) {
      const Vec3 d = p.position(j) + domain_.shift_vector(s) - p.position(i);
      const double reach = p.radius[i] + p.radius[j];
      const double distance2 = norm2(d);
      if (distance2 > reach * reach)
        return;
      ContactStiffness c;
      if (linear) {
        c.normal = series_stiffness(p.stiffness[i], p.stiffness[j]);
        c.tangential = contact_.shear_normal_ratio * c.normal;
      } else {
        c = hertz_mindlin_stiffness(e_star, g_star, p.radius[i] * p.radius[j] / reach,
                                    reach - std::sqrt(distance2));
      }
      // The extension stiffens the normal spring only (water elements, Eq. 5.4).
      const double k_extra = contact_extension_ ? contact_extension_->pair_stiffness(i, j) : 0.0;
      const double k = std::max(c.tangential, c.normal + k_extra);
      k_sum[i] += k;
      k_sum[j] += k;
      if (rolling) {
        const double k_r =
            rolling_stiffness(c.normal, mu_r, rolling_radius(p.radius[i], p.radius[j]));
        k_rotation[i] += k_r;
        k_rotation[j] += k_r;
      }
    });
  }
  for (std::size_t b = 0; b < bonds_.size(); ++b) {
    if (bonds_.broken[b])
      continue;
    const auto& pr = bonds_.properties[b];
    for (std::uint32_t m : {bonds_.i[b], bonds_.j[b]}) {
      k_sum[m] += std::max(pr.normal_stiffness, pr.shear_stiffness) * pr.area();
      k_rotation[m] += pr.normal_stiffness * pr.inertia();
    }
  }
  // Hertz-Mindlin moduli of each wall's contacts, as compute_wall_forces takes them.
  std::vector<double> wall_e_star(walls_.size(), 0.0), wall_g_star(walls_.size(), 0.0);
  if (!linear)
    for (std::size_t wi = 0; wi < walls_.size(); ++wi) {
      const Wall& w = walls_[wi];
      wall_e_star[wi] = hertz_effective_modulus(e_young, nu, w.young_modulus, w.poisson_ratio);
      wall_g_star[wi] =
          hertz_effective_shear_modulus(e_young, nu, w.young_modulus, w.poisson_ratio);
    }
  double dt = 1.0e300;
  const double g = e_young / (2.0 * (1.0 + nu));
  for (std::size_t i = 0; i < n; ++i) {
    if (p.is_removed(i))
      continue;
    double k = k_sum[i];
    for (std::size_t wi = 0; wi < walls_.size(); ++wi) {
      const Wall& w = walls_[wi];
      const WallContactGeometry geo = w.contact(p.position(i), p.radius[i]);
      if (!(geo.overlap >= 0.0))
        continue;
      ContactStiffness c;
      if (linear) {
        c.normal = series_stiffness(p.stiffness[i], w.stiffness);
        c.tangential = w.shear_normal_ratio * c.normal;
      } else {
        c = hertz_mindlin_stiffness(wall_e_star[wi], wall_g_star[wi], p.radius[i], geo.overlap);
      }
      const double k_extra = contact_extension_ ? contact_extension_->wall_stiffness(wi, i) : 0.0;
      k += std::max(c.tangential, c.normal + k_extra);
      if (rolling)
        k_rotation[i] += rolling_stiffness(c.normal, mu_r, rolling_radius(p.radius[i], 0.0));
    }
    if (linear)
      k = std::max(k, p.stiffness[i]);
    if (k > 0.0)
      dt = std::min(dt, std::sqrt(p.mass[i] / k));
    if (k_rotation[i] > 0.0)
      dt = std::min(dt, std::sqrt(1.0 / (p.inv_inertia[i] * k_rotation[i])));
    if (!linear)
      dt = std::min(dt, rayleigh_time_step(p.radius[i], p.mass[i], g, nu));
  }
  return dt;
}

}  // namespace sandbridge::dem
