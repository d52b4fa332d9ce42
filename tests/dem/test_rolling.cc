// Rolling resistance, elastic-plastic spring-dashpot (Ai et al. 2011, type C): the kernel's
// elastic moment is k_r times the relative rolling rotation, its plastic moment exactly
// mu_r R_r F_n, its dashpot -C_r w_r; and a sphere rolling on a plane decelerates at the closed
// form -(5/7) mu_r g (angular deceleration from the limiting moment with the rolling constraint)
// with the energy balance closed by the rolling work.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "dem/contact/rolling_resistance.h"
#include "dem/core/simulation.h"
#include "test_helpers.h"

namespace sandbridge::dem {
namespace {

using testing::relative_error;

TEST(RollingKernel, StiffnessLimitAndInertiaFromTheirDefinitions) {
  const double kn = 2.0e5, mu_r = 0.2, ri = 1.0e-3, rj = 2.0e-3;
  const double r_r = rolling_radius(ri, rj);
  EXPECT_DOUBLE_EQ(r_r, ri * rj / (ri + rj));
  EXPECT_DOUBLE_EQ(rolling_radius(ri, 0.0), ri);  // a wall
  EXPECT_DOUBLE_EQ(rolling_stiffness(kn, mu_r, r_r), 2.25 * kn * mu_r * mu_r * r_r * r_r);
  EXPECT_DOUBLE_EQ(rolling_limit(mu_r, r_r, 3.0), mu_r * r_r * 3.0);
  EXPECT_EQ(rolling_limit(mu_r, r_r, -1.0), 0.0);  // no moment in tension
  const double a = 1.0 + 2.0 * ri * ri, b = 3.0 + 4.0 * rj * rj;
  EXPECT_DOUBLE_EQ(rolling_inertia(1.0, 2.0, ri, 3.0, 4.0, rj), a * b / (a + b));
  EXPECT_DOUBLE_EQ(rolling_damping(0.5, 2.0, 8.0), 2.0 * 0.5 * std::sqrt(16.0));
}

TEST(RollingKernel, ElasticMomentIsStiffnessTimesRotationThenExactlyTheLimit) {
  RollingCoefficients c;
  c.stiffness = 3.0e-3;  // N m / rad
  c.limit = 2.0e-8;      // N m
  const Vec3 n{0.0, 0.0, 1.0};
  // Rolling about y plus a twist about n that the rolling spring must ignore.
  const Vec3 w_rel{0.0, 0.4, 7.0};
  const double dt = 1.0e-6;
  Vec3 spring;
  const long elastic_steps = static_cast<long>(c.limit / (c.stiffness * 0.4 * dt));  // 16
  ASSERT_GT(elastic_steps, 10);
  for (long k = 1; k <= elastic_steps; ++k) {
    const Vec3 m = rolling_resistance_moment(c, n, w_rel, dt, spring);
    const double theta = 0.4 * dt * static_cast<double>(k);  // rolling rotation so far
    EXPECT_LT(relative_error(m.y, -c.stiffness * theta), 1e-12) << "step " << k;
    EXPECT_EQ(m.x, 0.0);
    EXPECT_EQ(m.z, 0.0);  // the twist adds nothing
  }
  for (long k = 0; k < 20; ++k) {
    const Vec3 m = rolling_resistance_moment(c, n, w_rel, dt, spring);
    EXPECT_LT(relative_error(norm(m), c.limit), 1e-15) << "plastic step " << k;
    EXPECT_LT(m.y, 0.0);  // against the rolling
  }
  // Reversing the rotation unloads the spring elastically from the limit.
  const Vec3 m = rolling_resistance_moment(c, n, -1.0 * w_rel, dt, spring);
  EXPECT_LT(relative_error(m.y, -c.limit + c.stiffness * 0.4 * dt), 1e-12);
}

TEST(RollingKernel, DashpotActsOnlyWhileElasticAndEnergyIsBooked) {
  RollingCoefficients c;
  c.stiffness = 1.0;
  c.limit = 1.0;
  c.damping = 0.25;
  const Vec3 n{1.0, 0.0, 0.0};
  const Vec3 w{0.0, 0.0, 2.0};
  const double dt = 0.1;
  Vec3 spring;
  ContactEnergy e;
  const Vec3 m = rolling_resistance_moment<true>(c, n, w, dt, spring, &e);
  EXPECT_DOUBLE_EQ(m.z, -0.2 - 0.25 * 2.0);  // spring -k w dt plus dashpot -C w
  EXPECT_DOUBLE_EQ(e.strain, 0.5 * 0.2 * 0.2);
  EXPECT_DOUBLE_EQ(e.damping, 0.25 * 4.0 * dt);
  // A large rotation: capped at the limit, no dashpot; the excess rotation times the limit is
  // dissipated.
  ContactEnergy p;
  const Vec3 big{0.0, 0.0, 100.0};
  const Vec3 mp = rolling_resistance_moment<true>(c, n, big, dt, spring, &p);
  EXPECT_DOUBLE_EQ(mp.z, -1.0);
  EXPECT_DOUBLE_EQ(p.friction, (0.2 + 10.0 - 1.0) * 1.0);
  EXPECT_DOUBLE_EQ(p.damping, 0.0);
}

TEST(RollingResistance, OffByDefaultAndRejectedWithoutCoefficient) {
  ContactParameters c;
  EXPECT_FALSE(c.rolling_resistance);
  c.rolling_resistance = true;
  try {
    c.check();
    ADD_FAILURE() << "rolling resistance without a coefficient was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), "Contact/rolling friction");
  }
}

// Two equal spheres in contact with a large rolling coefficient: the rolling spring
// k_r = 2.25 kn mu_r^2 R_r^2 on the sphere's inertia I = 0.4 m R^2 is the stiffest mode, so the
// critical time step is sqrt(I / k_r); without rolling it is sqrt(m / k), the particle's own
// spring k bounding the contact's kn = k / 2 from below.
TEST(RollingResistance, CriticalTimeStepIncludesTheRollingSpring) {
  const double R = 1.0e-3, rho = 2650.0, k = 1.0e5, mu_r = 2.0;
  const auto critical_step = [&](bool rolling) {
    Simulation sim;
    testing::make_undamped(sim);
    sim.contact().contact_modulus = k / (4.0 * R);  // particle k = 4 R E_c (Eq. 4.31)
    sim.contact().rolling_resistance = rolling;
    sim.contact().rolling_friction = mu_r;
    sim.add_particle({0.0, 0.0, 0.0}, R, rho);
    sim.add_particle({2.0 * R - 1.0e-6, 0.0, 0.0}, R, rho);
    sim.setup();
    return sim.critical_time_step();
  };
  const double m = rho * 4.0 / 3.0 * M_PI * R * R * R;
  const double kn = 0.5 * k;  // two equal particle springs in series (Eq. 4.9)
  const double k_r = 2.25 * kn * mu_r * mu_r * (0.5 * R) * (0.5 * R);
  EXPECT_LT(relative_error(critical_step(false), std::sqrt(m / k)), 1e-12);
  EXPECT_LT(relative_error(critical_step(true), std::sqrt(0.4 * m * R * R / k_r)), 1e-12);
}

// A sphere rolling without slip on a plane under gravity with the limiting moment M = mu_r R m g
// against its spin: m dv/dt = F_t, I dw/dt = -R F_t - M, v = R w give
// dv/dt = -M R / (I + m R^2) = -(5/7) mu_r g, and the angular deceleration dw/dt = -(5/7) mu_r g /
// R.
TEST(RollingResistance, SphereRollingOnAPlaneDeceleratesAtTheClosedFormRate) {
  const double R = 1.0e-3, rho = 2650.0, g = 9.81, mu_r = 0.1, k = 1.0e5;
  Simulation sim;
  testing::make_undamped(sim);
  sim.integration().gravity = {0.0, 0.0, -g};
  sim.contact().contact_modulus = k / (4.0 * R);  // k = 4 R E_c (Eq. 4.31)
  sim.contact().restitution = 0.5;                // dashpots settle the normal and tangential modes
  sim.contact().rolling_resistance = true;
  sim.contact().rolling_friction = mu_r;
  Wall floor = Wall::plane({0, 0, 0}, {0, 0, 1}, 1.0);
  floor.stiffness = 0.0;  // rigid: the contact stiffness is the particle's k
  floor.friction = 0.5;   // enough to roll without slip
  sim.walls().push_back(floor);
  const double m = rho * 4.0 / 3.0 * M_PI * R * R * R;
  const double v0 = 0.05;
  sim.add_particle({0.0, 0.0, R - m * g / k}, R, rho);  // at its static overlap
  sim.particles().set_velocity(0, {v0, 0.0, 0.0});
  sim.particles().set_spin(0, {0.0, v0 / R, 0.0});
  const double dt = 0.1 * std::sqrt(m / k);
  sim.integration().time_step = dt;
  sim.enable_energy(true);  // the rolling spring, its plastic work and dashpot are booked
  sim.setup();

  const double expected = -5.0 / 7.0 * mu_r * g;
  // Least-squares slopes of v(t) and w(t) over 0.03 s after a 2 ms start.
  sim.step(static_cast<long>(0.002 / dt));
  double st = 0, sv = 0, sw = 0, stt = 0, stv = 0, stw = 0, n = 0;
  const long steps = static_cast<long>(0.03 / dt);
  for (long s = 0; s < steps; ++s) {
    sim.step(1);
    const double t = sim.time(), v = sim.particles().vx[0], w = sim.particles().wy[0];
    st += t;
    sv += v;
    sw += w;
    stt += t * t;
    stv += t * v;
    stw += t * w;
    n += 1.0;
  }
  const double slope_v = (n * stv - st * sv) / (n * stt - st * st);
  const double slope_w = (n * stw - st * sw) / (n * stt - st * st);
  std::printf(
      "deceleration %.6g m/s^2 (closed form %.6g, error %.2e); angular %.6g rad/s^2 "
      "(error %.2e)\n",
      slope_v, expected, relative_error(slope_v, expected), slope_w,
      relative_error(slope_w, expected / R));
  EXPECT_LT(relative_error(slope_v, expected), 0.01) << slope_v << " vs " << expected;
  EXPECT_LT(relative_error(slope_w, expected / R), 0.01) << slope_w << " vs " << expected / R;
  EXPECT_GT(sim.particles().vx[0], 0.0);  // still rolling at the end of the window
  // The kinetic energy lost went into rolling (plastic) work: the balance closes.
  const EnergyBudget& e = sim.energy();
  std::printf("energy: kinetic %.6g J, rolling and sliding work %.6g J, balance error %.2e\n",
              e.kinetic, e.friction, e.balance_error());
  EXPECT_GT(e.friction, 0.5 * e.initial);
  EXPECT_LT(std::abs(e.balance_error()), 0.01);
}

}  // namespace
}  // namespace sandbridge::dem
