// Unit tests of the contact kernels and the contact law table.
#include <gtest/gtest.h>

#include "dem/contact/contact_law.h"
#include "dem/contact/kernels.h"
#include "dem/core/simulation.h"
#include "test_helpers.h"

namespace sandbridge::dem {
namespace {

TEST(ContactKernels, SeriesStiffnessAndModulus) {
  EXPECT_DOUBLE_EQ(series_stiffness(2.0, 2.0), 1.0);  // Eq. 4.9, equal particles: K/2
  EXPECT_DOUBLE_EQ(series_stiffness(3.0, 0.0), 3.0);  // rigid partner
  EXPECT_DOUBLE_EQ(particle_stiffness_from_modulus(0.5e-3, 1.0e9), 2.0e6);  // Eq. 4.31
}

TEST(ContactKernels, DampingRatioReproducesRestitution) {
  for (double e : {0.1, 0.5, 0.9, 0.99}) {
    const double z = damping_ratio_from_restitution(e);
    EXPECT_NEAR(std::exp(-M_PI * z / std::sqrt(1.0 - z * z)), e, 1e-14);
  }
  EXPECT_EQ(damping_ratio_from_restitution(1.0), 0.0);
}

TEST(ContactKernels, LinearForceIsSymmetricUnderSwap) {
  const ContactCoefficients c = linear_coefficients(1.0e6, 0.5, 0.2, 1.0e-3, 0.4);
  const Vec3 n{0.6, 0.8, 0.0};
  const Vec3 v{0.3, -0.1, 0.2};
  Vec3 h_ij{1e-7, -2e-7, 0.5e-7}, h_ji = -h_ij;
  const Vec3 f_ij = spring_dashpot_force<false>(c, 1.0e6 * 1e-6, n, v, 1e-6, h_ij, nullptr);
  const Vec3 f_ji = spring_dashpot_force<false>(c, 1.0e6 * 1e-6, -n, -v, 1e-6, h_ji, nullptr);
  EXPECT_NEAR(norm(f_ij + f_ji), 0.0, 1e-12 * norm(f_ij));
  EXPECT_NEAR(norm(h_ij + h_ji), 0.0, 1e-20);
}

TEST(ContactKernels, CoulombLimitAndHistoryRotation) {
  const ContactCoefficients c = linear_coefficients(1.0e6, 1.0, 0.0, 1.0, 0.3);
  Vec3 h{0, 0, 0};
  const Vec3 n{0, 0, 1};
  // Large tangential motion: the spring is cut back to mu Fn.
  const Vec3 f = spring_dashpot_force<false>(c, 10.0, n, {1.0, 0.0, 0.0}, 1.0e-3, h, nullptr);
  EXPECT_NEAR(f.x, -3.0, 1e-12);
  EXPECT_NEAR(f.z, -10.0, 1e-12);
  EXPECT_NEAR(h.x, 3.0e-6, 1e-18);
  // A history in a tilted plane is turned into the new plane with its length kept.
  Vec3 g{1.0, 0.0, 1.0};
  rotate_shear_history(n, g);
  EXPECT_NEAR(g.x, std::sqrt(2.0), 1e-15);
  EXPECT_EQ(g.z, 0.0);
}

TEST(ContactKernels, PoreWaterForcePushesButDoesNotRaiseTheFrictionLimit) {
  // Effective stress at a contact: 10 N carried by the grains, 6 N by the pore water. The
  // normal force is 16 N; the tangential force is cut back to mu times the grains' 10 N.
  const ContactCoefficients c = linear_coefficients(1.0e6, 1.0, 0.0, 1.0, 0.3);
  Vec3 h{0, 0, 0};
  const Vec3 n{0, 0, 1};
  const Vec3 f = spring_dashpot_force<false>(c, 10.0, n, {1.0, 0.0, 0.0}, 1.0e-3, h, nullptr, 6.0);
  EXPECT_NEAR(f.z, -16.0, 1e-12);
  EXPECT_NEAR(f.x, -3.0, 1e-12);
}

TEST(ContactKernels, HertzForceAndEnergy) {
  const double e_star = hertz_effective_modulus(7e10, 0.25, 7e10, 0.25);
  EXPECT_NEAR(e_star, 7e10 / (2.0 * (1.0 - 0.0625)), 1e-3);
  const double d = 1e-6, r = 5e-4;
  EXPECT_NEAR(hertz_normal_force(e_star, r, d), 4.0 / 3.0 * e_star * std::sqrt(r) * 1e-9, 1e-9);
  EXPECT_NEAR(hertz_strain_energy(e_star, r, d),
              8.0 / 15.0 * e_star * std::sqrt(r) * std::pow(d, 2.5), 1e-18);
}

TEST(ContactLawTable, EveryEntryBuildsAndRuns) {
  for (const auto& entry : contact_law_table()) {
    EXPECT_EQ(&contact_law_by_name(entry.name), &entry);
    Simulation sim;
    sim.contact().law = entry.law;
    testing::make_undamped(sim);
    sim.add_particle({0, 0, 0}, 1e-3, 2650);
    sim.add_particle({1.9e-3, 0, 0}, 1e-3, 2650);
    sim.step(1);
    // Overlapping pair: equal and opposite repulsion along x.
    EXPECT_LT(sim.particles().fx[0], 0.0) << entry.name;
    EXPECT_NEAR(sim.particles().fx[0] + sim.particles().fx[1], 0.0,
                1e-12 * std::abs(sim.particles().fx[0]))
        << entry.name;
  }
  EXPECT_THROW(contact_law_by_name("no such law"), InputError);
}

TEST(ContactLawTable, NoForceWithoutOverlap) {
  Simulation sim;
  testing::make_undamped(sim);
  sim.add_particle({0, 0, 0}, 1e-3, 2650);
  sim.add_particle({2.0001e-3, 0, 0}, 1e-3, 2650);
  sim.step(1);
  EXPECT_EQ(sim.particles().fx[0], 0.0);
  EXPECT_EQ(sim.statistics().n_contacts, 0u);
}

TEST(Parameters, DefaultsParseAndBadValuesAreRefused) {
  ParameterSchema schema;
  Simulation::declare_parameters(schema);
  BondParameters::declare_parameters(schema);
  for (const auto& e : schema.entries()) {
    EXPECT_FALSE(e.documentation.empty()) << e.name;
    if (e.kind == ParameterKind::real) {
      EXPECT_FALSE(e.units.empty()) << e.name;
    }
  }
  ParameterValues values = default_values(schema);
  Simulation sim;
  try {
    sim.parse_parameters(values);  // the defaults are a valid model
  } catch (const InputError& e) {
    ADD_FAILURE() << e.what();
  }
  values.set("Domain/upper x", "-1");
  EXPECT_THROW(sim.parse_parameters(values), InputError);
  values = default_values(schema);
  BondParameters bonds;
  bonds.parse_parameters(values);
  values.set("Contact/restitution", "0");
  EXPECT_THROW(sim.parse_parameters(values), InputError);
  values = default_values(schema);
  values.set("Parallel bond/radius multiplier max", "0.5");
  EXPECT_THROW(bonds.parse_parameters(values), InputError);
}

TEST(TimeStep, UserStepAboveCriticalIsRefusedWithTheLimit) {
  Simulation sim;
  sim.add_particle({0, 0, 0}, 1e-3, 2650);
  const double dt_crit = sim.critical_time_step();
  const double m = 2650 * 4.0 / 3.0 * M_PI * 1e-9;
  EXPECT_NEAR(dt_crit, std::sqrt(m / (4.0 * 1e-3 * 1e8)), 1e-15);  // Eq. 3.21 with Eq. 4.31
  sim.integration().time_step = 2.0 * dt_crit;
  try {
    sim.setup();
    ADD_FAILURE() << "time step above the critical one was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("critical time step"), std::string::npos);
    EXPECT_EQ(e.parameter(), "Integration/time step");
  }
}

}  // namespace
}  // namespace sandbridge::dem
