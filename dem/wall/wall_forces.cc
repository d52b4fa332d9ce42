// The forces between the particles and the walls (planes and cylinders), each wall's resultant,
// its servo's measured stress and its tangential histories: Simulation's wall force loop.

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "dem/contact/kernels.h"
#include "dem/contact/rolling_resistance.h"
#include "dem/core/simulation.h"

namespace sandbridge::dem {

template <bool kEnergy>
void Simulation::compute_wall_forces() {
  if (walls_.empty())
    return;
  ParticleSystem& p = particles_;
  const std::size_t n = p.size();
  const double dt = dt_;
  const double zeta = zeta_;
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    Wall& wall = walls_[w];
    Vec3* shear = wall_shear_[w].data();
    Vec3* rolling =
        contact_.rolling_resistance && w < wall_rolling_.size() ? wall_rolling_[w].data() : nullptr;
    const double e_star = hertz_effective_modulus(contact_.young_modulus, contact_.poisson_ratio,
                                                  wall.young_modulus, wall.poisson_ratio);
    const double g_star = hertz_effective_shear_modulus(
        contact_.young_modulus, contact_.poisson_ratio, wall.young_modulus, wall.poisson_ratio);
    const int nt = n_threads_;
    std::vector<Vec3> force(static_cast<std::size_t>(nt));
    std::vector<double> fn_sum(static_cast<std::size_t>(nt), 0.0),
        k_sum(static_cast<std::size_t>(nt), 0.0);
    std::vector<long> count(static_cast<std::size_t>(nt), 0);
#pragma omp parallel num_threads(n_threads_)
    {
      const std::size_t t = static_cast<std::size_t>(omp_get_thread_num());
      double strain = 0.0, damping = 0.0, friction = 0.0;
#pragma omp for schedule(static)
      for (std::size_t i = 0; i < n; ++i) {
        if (p.is_removed(i))
          continue;
        const WallContactGeometry g = wall.contact(p.position(i), p.radius[i]);
        if (!(g.overlap > 0.0)) {
          shear[i] = Vec3{};
          if (rolling)
            rolling[i] = Vec3{};
          continue;
        }
        const double a = p.radius[i] - 0.5 * g.overlap;
        const Vec3 v_rel = p.velocity(i) + cross(a * p.spin(i), g.normal) - g.wall_velocity;
        ContactEnergy e;
        Vec3 f;
        double kn, fn_elastic;
        const double fn_extra =
            contact_extension_ ? contact_extension_->wall_force(w, i, g.overlap) : 0.0;
        if (contact_.law == ContactLaw::linear) {
          kn = series_stiffness(p.stiffness[i], wall.stiffness);  // Eq. 4.9
          const ContactCoefficients c =
              linear_coefficients(kn, wall.shear_normal_ratio, zeta, p.mass[i], wall.friction);
          fn_elastic = linear_normal_force(kn, g.overlap);
          f = spring_dashpot_force<kEnergy>(c, fn_elastic, g.normal, v_rel, dt, shear[i], &e,
                                            fn_extra);
          if constexpr (kEnergy)
            e.strain += 0.5 * kn * g.overlap * g.overlap;
        } else {
          const double r_star = p.radius[i];
          const ContactCoefficients c = hertz_mindlin_coefficients(
              e_star, g_star, r_star, g.overlap, zeta, p.mass[i], wall.friction);
          kn = 1.5 * c.kn;  // tangent stiffness 2 E* a
          fn_elastic = hertz_normal_force(e_star, r_star, g.overlap);
          f = spring_dashpot_force<kEnergy>(c, fn_elastic, g.normal, v_rel, dt, shear[i], &e,
                                            fn_extra);
          if constexpr (kEnergy)
            e.strain += hertz_strain_energy(e_star, r_star, g.overlap);
        }
        if constexpr (kEnergy)
          if (contact_extension_)
            e.strain += contact_extension_->wall_energy(w, i, g.overlap);
        Vec3 tq = a * cross(g.normal, f);
        if (rolling) {
          // A wall does not turn: the rolling radius and inertia are the sphere's own.
          const double r_r = p.radius[i];
          RollingCoefficients rc;
          rc.stiffness = rolling_stiffness(kn, contact_.rolling_friction, r_r);
          rc.limit = rolling_limit(contact_.rolling_friction, r_r, fn_elastic);
          rc.damping = rolling_damping(
              contact_.rolling_damping,
              rolling_inertia(1.0 / p.inv_inertia[i], p.mass[i], r_r, 0.0, 0.0, 0.0), rc.stiffness);
          tq += rolling_resistance_moment<kEnergy>(rc, g.normal, p.spin(i), dt, rolling[i], &e);
        }
        p.fx[i] += f.x;
        p.fy[i] += f.y;
        p.fz[i] += f.z;
        p.tx[i] += tq.x;
        p.ty[i] += tq.y;
        p.tz[i] += tq.z;
        force[t] -= f;
        fn_sum[t] -= dot(f, g.normal);
        // The servo gain follows the whole normal stiffness, the extension's included.
        k_sum[t] += kn + (contact_extension_ ? contact_extension_->wall_stiffness(w, i) : 0.0);
        ++count[t];
        if constexpr (kEnergy) {
          strain += e.strain;
          damping += e.damping;
          friction += e.friction;
        }
      }
      sums_[t].strain += strain;
      sums_[t].damping += damping;
      sums_[t].friction += friction;
    }
    wall.force = Vec3{};
    wall.normal_force = 0.0;
    wall.stiffness_sum = 0.0;
    wall.n_contacts = 0;
    for (std::size_t t = 0; t < static_cast<std::size_t>(nt); ++t) {
      wall.force += force[t];
      wall.normal_force += fn_sum[t];
      wall.stiffness_sum += k_sum[t];
      wall.n_contacts += count[t];
    }
  }
}

template void Simulation::compute_wall_forces<false>();
template void Simulation::compute_wall_forces<true>();

}  // namespace sandbridge::dem
