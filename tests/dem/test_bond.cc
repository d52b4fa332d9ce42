// Parallel bond (Potyondy & Cundall 2004) in pure tension, shear, bending and twisting: the
// bond force and moment at every step against the closed form, and the failure step and mode
// against the strength, within 1e-6 relative.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <string>

#include "dem/contact/parallel_bond.h"
#include "dem/contact/parallel_bond_batch.h"
#include "dem/core/simulation.h"
#include "test_helpers.h"

namespace sandbridge::dem {
namespace {

constexpr double kR = 1.0e-3;
constexpr double kKn = 2.0e13, kKs = 1.0e13;  // Pa/m
constexpr double kDt = 1.0e-8;

BondParameters bond_parameters(double sigma_c, double tau_c, double lambda) {
  BondParameters b;
  b.normal_stiffness = kKn;
  b.shear_stiffness = kKs;
  b.normal_strength = sigma_c;
  b.shear_strength = tau_c;
  b.radius_multiplier_min = b.radius_multiplier_max = lambda;
  return b;
}

// The contact loop of the bonded-pair tests: the scalar loop, or the eight-lane one with the
// bonds updated in the same lanes (Contact/pair loop; where the build has no eight-lane loop, both
// runs take the scalar one).
bool use_vector_loop = false;

class BondedPair : public ::testing::TestWithParam<bool> {
 protected:
  void SetUp() override { use_vector_loop = GetParam(); }
};

// Two touching spheres on x, both fixed (kinematics prescribed), bonded.
void two_bonded_spheres(Simulation& sim, const BondParameters& b) {
  testing::make_undamped(sim);
  sim.set_batched_contacts(use_vector_loop);
  sim.add_particle({0, 0, 0}, kR, 2650);
  sim.add_particle({2 * kR, 0, 0}, kR, 2650);
  sim.particles().flags[0] |= flag_fixed;
  sim.particles().flags[1] |= flag_fixed;
  sim.integration().time_step = kDt;
  sim.setup();
  ASSERT_EQ(sim.bond_contacts(b, 1), 1u);
}

double rel(double a, double b) {
  return std::abs(a - b) / std::abs(b);
}

// The bond is updated in the contact loop while its pair is in the neighbour list and in a loop
// of its own once the grains have moved apart by more than the list's cutoff: the force follows
// the closed form on both sides of that hand-over.
TEST_P(BondedPair, TensionBeyondTheNeighbourCutoff) {
  const double lambda = 0.5, rb = lambda * kR, area = M_PI * rb * rb;
  Simulation sim;
  two_bonded_spheres(sim, bond_parameters(1e300, 1e300, lambda));
  const double skin = sim.neighbors().skin();
  const int n_steps = 400;
  const double v = 2.0 * skin / (2.0 * n_steps * kDt);  // the gap reaches twice the skin
  sim.particles().set_velocity(0, {-v, 0, 0});
  sim.particles().set_velocity(1, {v, 0, 0});
  bool left_the_list = false;
  for (int k = 1; k <= n_steps; ++k) {
    sim.step(1);
    const double opening = 2.0 * v * k * kDt;
    EXPECT_LT(rel(-sim.bonds().state[0].fn, kKn * area * opening), 1e-6) << "step " << k;
    EXPECT_LT(rel(sim.particles().fx[0], kKn * area * opening), 1e-6) << "step " << k;
    EXPECT_LT(rel(sim.particles().fx[1], -kKn * area * opening), 1e-6) << "step " << k;
    left_the_list = left_the_list || sim.neighbors().find(0, 1) == nullptr;
  }
  EXPECT_TRUE(left_the_list) << "the pair never left the neighbour list";
  EXPECT_EQ(sim.bonds().broken[0], 0);
}

TEST_P(BondedPair, PureTension) {
  const double lambda = 0.8, v = 0.01;  // each sphere moves apart at v
  const double rb = lambda * kR, area = M_PI * rb * rb;
  // Strength reached half-way through step 100.5 of the separation 2 v dt per step.
  const double sigma_c = kKn * 2.0 * v * kDt * 100.5;
  Simulation sim;
  two_bonded_spheres(sim, bond_parameters(sigma_c, 1e300, lambda));
  sim.particles().set_velocity(0, {-v, 0, 0});
  sim.particles().set_velocity(1, {v, 0, 0});
  for (int k = 1; k <= 100; ++k) {
    sim.step(1);
    // The increments use the relative velocity: after k steps the bond has opened 2 v k dt
    // (Potyondy & Cundall 2004, Eq. 7); the force on sphere 0 points to sphere 1 (+x).
    const double opening = 2.0 * v * k * kDt;
    const BondState& s = sim.bonds().state[0];
    EXPECT_LT(rel(-s.fn, kKn * area * opening), 1e-6) << "step " << k;
    EXPECT_LT(rel(sim.particles().fx[0], kKn * area * opening), 1e-6) << "step " << k;
    EXPECT_LT(rel(parallel_bond_stress(sim.bonds().properties[0], s).sigma_max, kKn * opening),
              1e-6);
    ASSERT_EQ(sim.bonds().broken[0], 0) << "broke early at step " << k;
  }
  // Step 101 takes the tensile stress to 101/100.5 sigma_c: the bond breaks there.
  sim.step(1);
  ASSERT_EQ(sim.bonds().broken[0], 1);
  ASSERT_EQ(sim.bonds().breaks.size(), 1u);
  EXPECT_EQ(sim.bonds().breaks[0].mode, BondFailure::tension);
  EXPECT_NEAR(sim.bonds().breaks[0].position.x, kR, 1e-9);
  EXPECT_EQ(sim.particles().fx[0], 0.0);  // no bond and no contact left
}

TEST_P(BondedPair, PureShear) {
  const double lambda = 1.0, v = 0.01;
  const double rb = lambda * kR, area = M_PI * rb * rb;
  const double tau_c = kKs * 2.0 * v * kDt * 50.5;
  Simulation sim;
  two_bonded_spheres(sim, bond_parameters(1e300, tau_c, lambda));
  sim.particles().set_velocity(0, {0, -v, 0});
  sim.particles().set_velocity(1, {0, v, 0});
  for (int k = 1; k <= 50; ++k) {
    sim.step(1);
    const BondState& s = sim.bonds().state[0];
    // First-order update: the shear displacement accumulates 2 v dt per step on the rotating
    // plane; the rotation of the plane is second order (1e-10 here), inside the tolerance.
    EXPECT_LT(std::abs(norm(s.fs) - kKs * area * 2.0 * v * k * kDt),
              1e-6 * kKs * area * 2.0 * v * k * kDt)
        << "step " << k;
    ASSERT_EQ(sim.bonds().broken[0], 0) << "step " << k;
  }
  sim.step(1);
  ASSERT_EQ(sim.bonds().broken[0], 1);
  EXPECT_EQ(sim.bonds().breaks[0].mode, BondFailure::shear);
}

TEST_P(BondedPair, PureBending) {
  const double lambda = 0.5, w = 2.0;  // rad/s, opposite spins about y
  const double rb = lambda * kR, inertia = M_PI * std::pow(rb, 4) / 4.0;
  const double sigma_c = kKn * rb * 2.0 * w * kDt * 80.5;  // sigma_max = kn_bar R_bar theta
  Simulation sim;
  two_bonded_spheres(sim, bond_parameters(sigma_c, 1e300, lambda));
  sim.particles().set_spin(0, {0, -w, 0});
  sim.particles().set_spin(1, {0, w, 0});
  for (int k = 1; k <= 80; ++k) {
    sim.step(1);
    const BondState& s = sim.bonds().state[0];
    const double theta = 2.0 * w * k * kDt;
    EXPECT_LT(rel(s.ms.y, kKn * inertia * theta), 1e-6) << "step " << k;  // M_s = kn_bar I theta
    EXPECT_LT(norm(s.fs) + std::abs(s.fn), 1e-20);
    EXPECT_LT(rel(parallel_bond_stress(sim.bonds().properties[0], s).sigma_max, kKn * rb * theta),
              1e-6);
    EXPECT_LT(rel(sim.particles().ty[0], kKn * inertia * theta), 1e-6);
    ASSERT_EQ(sim.bonds().broken[0], 0) << "step " << k;
  }
  sim.step(1);
  ASSERT_EQ(sim.bonds().broken[0], 1);
  EXPECT_EQ(sim.bonds().breaks[0].mode, BondFailure::tension);
}

TEST_P(BondedPair, PureTwisting) {
  const double lambda = 1.0, w = 2.0;  // opposite spins about the bond axis x
  const double rb = lambda * kR, polar = M_PI * std::pow(rb, 4) / 2.0;
  const double tau_c = kKs * rb * 2.0 * w * kDt * 60.5;  // tau_max = ks_bar R_bar theta
  Simulation sim;
  two_bonded_spheres(sim, bond_parameters(1e300, tau_c, lambda));
  sim.particles().set_spin(0, {w, 0, 0});
  sim.particles().set_spin(1, {-w, 0, 0});
  for (int k = 1; k <= 60; ++k) {
    sim.step(1);
    const BondState& s = sim.bonds().state[0];
    const double theta = 2.0 * w * k * kDt;
    EXPECT_LT(rel(-s.mn, kKs * polar * theta), 1e-6) << "step " << k;
    EXPECT_LT(rel(parallel_bond_stress(sim.bonds().properties[0], s).tau_max, kKs * rb * theta),
              1e-6);
    ASSERT_EQ(sim.bonds().broken[0], 0) << "step " << k;
  }
  sim.step(1);
  ASSERT_EQ(sim.bonds().broken[0], 1);
  EXPECT_EQ(sim.bonds().breaks[0].mode, BondFailure::shear);
}

// A bonded pair in contact: the bond and the contact spring act together, and each sphere gets
// the sum of their forces and the torque of that sum about its centre, a (n x F) with a its
// distance from the contact plane.
TEST_P(BondedPair, BondAndContactInShearAddTheirForcesAndTorques) {
  const double lambda = 0.5, v = 0.01, overlap = 1.0e-6;
  const double rb = lambda * kR, area = M_PI * rb * rb;
  Simulation sim;
  testing::make_undamped(sim);
  sim.set_batched_contacts(use_vector_loop);
  sim.contact().contact_modulus = 1.0e8;  // k = 4 R E_c per sphere (Eq. 4.31), in series
  sim.contact().shear_normal_ratio = 0.5;
  sim.contact().friction = 1.0e6;  // no slip
  sim.add_particle({0, 0, 0}, kR, 2650);
  sim.add_particle({2 * kR - overlap, 0, 0}, kR, 2650);
  sim.particles().flags[0] |= flag_fixed;
  sim.particles().flags[1] |= flag_fixed;
  sim.integration().time_step = kDt;
  sim.setup();
  ASSERT_EQ(sim.bond_contacts(bond_parameters(1e300, 1e300, lambda), 1), 1u);
  sim.particles().set_velocity(0, {0, -v, 0});
  sim.particles().set_velocity(1, {0, v, 0});
  const double kn = 0.5 * 4.0 * kR * 1.0e8, ks = 0.5 * kn;
  double opening = 0.0;  // of the bond, from the normal part of the relative velocity
  for (int k = 1; k <= 50; ++k) {
    sim.step(1);
    // The forces of step k are those of the positions after k - 1 steps: the spheres have moved
    // apart by dy in y, so the normal has tilted by dy / 2R (5e-6 rad at the end); the normal
    // force then has a y component of 1e-5 of the shear force, and the bond opens by
    // 2 v dt n_y per step, a tension of a few 1e-7 N.
    const double dy = 2.0 * v * (k - 1) * kDt, dx = 2 * kR - overlap;
    const double dist = std::hypot(dx, dy);
    const Vec3 n{dx / dist, dy / dist, 0.0}, t{-n.y, n.x, 0.0};  // t: the shear direction on 0
    const double fs = (ks + kKs * area) * 2.0 * v * k * kDt;     // contact spring plus bond
    const double fn = kn * (2 * kR - dist);                      // pushes sphere 0 back
    opening += 2.0 * v * kDt * n.y;
    const Vec3 f0 = fs * t - (fn - kKn * area * opening) * n;
    const double a = kR - 0.5 * (2 * kR - dist);  // the centres' distance from the contact plane
    const ParticleSystem& p = sim.particles();
    EXPECT_LT(rel(p.fy[0], f0.y), 1e-6) << "step " << k;
    EXPECT_LT(rel(p.fy[1], -f0.y), 1e-6) << "step " << k;
    EXPECT_LT(rel(p.fx[0], f0.x), 1e-6) << "step " << k;
    EXPECT_LT(rel(p.fx[1], -f0.x), 1e-6) << "step " << k;
    // n x F = fs (n x t) = fs z on both spheres: the same sign on each.
    EXPECT_LT(rel(p.tz[0], a * fs), 1e-6) << "step " << k;
    EXPECT_LT(rel(p.tz[1], a * fs), 1e-6) << "step " << k;
  }
}

std::string loop_name(const ::testing::TestParamInfo<bool>& loop) {
  return loop.param ? "vector" : "scalar";
}

INSTANTIATE_TEST_SUITE_P(ScalarAndVectorLoop, BondedPair, ::testing::Bool(), loop_name);

TEST(ParallelBond, CompressionReducesTension) {
  BondProperties b;
  b.normal_stiffness = kKn;
  b.shear_stiffness = kKs;
  b.radius = kR;
  b.normal_strength = b.shear_strength = 1e300;
  BondState s;
  s.fn = 10.0;  // compression
  s.ms = {0, 1e-3, 0};
  const BondStress st = parallel_bond_stress(b, s);
  EXPECT_NEAR(st.sigma_max, -10.0 / b.area() + 1e-3 * kR / b.inertia(), 1e-6);
}

TEST(ParallelBond, DegreeOfBondingAndRandomRadius) {
  // A line of 201 touching spheres: 200 contacts, about 30 % bonded, multipliers in [0.2, 1].
  Simulation sim;
  for (int i = 0; i < 201; ++i)
    sim.add_particle({2.0 * kR * i, 0, 0}, kR, 2650);
  sim.setup();
  BondParameters b = bond_parameters(1e7, 1e7, 1.0);
  b.radius_multiplier_min = 0.2;
  b.degree_of_bonding = 0.3;
  b.gap_tolerance = 1e-9;
  const std::size_t n = sim.bond_contacts(b, 42);
  EXPECT_GT(n, 40u);
  EXPECT_LT(n, 80u);
  for (const auto& p : sim.bonds().properties) {
    EXPECT_GE(p.radius, 0.2 * kR);
    EXPECT_LE(p.radius, kR);
  }
  Simulation again;
  for (int i = 0; i < 201; ++i)
    again.add_particle({2.0 * kR * i, 0, 0}, kR, 2650);
  again.setup();
  EXPECT_EQ(again.bond_contacts(b, 42), n);  // seeded: reproducible
}

// The eight-lane bond update against the scalar one, lane by lane: random states, properties and
// motions, with lanes chosen to break in tension and in shear and one lane left out.
TEST(ParallelBondBatch, EightLanesFollowTheScalarUpdateAndItsBreaks) {
#if defined(SANDBRIDGE_LINEAR_PAIR_BATCH)
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const auto random_vec = [&](double scale) {
    return Vec3{scale * u(rng), scale * u(rng), scale * u(rng)};
  };
  const int n_bonds = 11;
  std::vector<BondProperties> props(n_bonds);
  std::vector<BondState> states(n_bonds);
  for (int b = 0; b < n_bonds; ++b) {
    props[b] = {kKn * (1.0 + 0.5 * u(rng)), kKs * (1.0 + 0.5 * u(rng)), kR * (0.6 + 0.3 * u(rng)),
                1.0e7 * (1.0 + 0.5 * u(rng)), 1.2e7 * (1.0 + 0.5 * u(rng))};
    states[b] = {3.0 * u(rng), random_vec(2.0), 1e-4 * u(rng), random_vec(1e-4)};
  }
  // Lanes 0-7 take bonds 3, 9, 0, 5, 10, 1, 7, 2; lane 4 is not bonded.
  const std::uint32_t bond_of_lane[8] = {3, 9, 0, 5, 10, 1, 7, 2};
  const __mmask8 bonded = 0xef;
  LinearPairLoads loads;
  std::vector<Vec3> n(8), v_rel(8), w_rel(8);
  for (int l = 0; l < 8; ++l) {
    const Vec3 d = random_vec(1.0);
    n[l] = (1.0 / std::sqrt(norm2(d))) * d;
    v_rel[l] = random_vec(0.05);
    w_rel[l] = random_vec(50.0);
  }
  v_rel[1] = -2000.0 * n[1];                    // pulled apart: tension
  v_rel[3] = Vec3{n[3].y, -n[3].x, 0.0} * 3e5;  // slid across: shear (tension is not reached)
  for (int l = 0; l < 8; ++l) {
    loads.nx[l] = n[l].x, loads.ny[l] = n[l].y, loads.nz[l] = n[l].z;
    loads.vx[l] = v_rel[l].x, loads.vy[l] = v_rel[l].y, loads.vz[l] = v_rel[l].z;
    loads.wx[l] = w_rel[l].x, loads.wy[l] = w_rel[l].y, loads.wz[l] = w_rel[l].z;
    loads.ai[l] = 0.9 * kR, loads.aj[l] = 0.8 * kR;
    // Contact loads already in the lanes, which the bond adds to.
    loads.fx[l] = loads.fy[l] = loads.fz[l] = 0.5 * l;
    loads.tix[l] = loads.tiy[l] = loads.tiz[l] = 1e-4 * l;
    loads.tjx[l] = loads.tjy[l] = loads.tjz[l] = -1e-4 * l;
  }
  const LinearPairLoads before = loads;
  std::vector<BondState> expected = states;
  const BondLaneFailures failed =
      parallel_bond_batch(props.data(), states.data(), bond_of_lane, bonded, kDt, loads);

  const auto near = [](double a, double b, double scale) {
    return std::abs(a - b) <= 1e-12 * scale;
  };
  int breaks = 0;
  for (int l = 0; l < 8; ++l) {
    const std::uint32_t b = bond_of_lane[l];
    SCOPED_TRACE("lane " + std::to_string(l));
    if (!(bonded & (1u << l))) {
      EXPECT_EQ(states[b].fn, expected[b].fn);  // untouched
      EXPECT_EQ(loads.fx[l], before.fx[l]);
      EXPECT_EQ(loads.tjz[l], before.tjz[l]);
      continue;
    }
    const BondFailure mode =
        parallel_bond_update(props[b], n[l], v_rel[l], w_rel[l], kDt, expected[b]);
    const bool tension = (failed.tension >> l) & 1u, shear = (failed.shear >> l) & 1u;
    EXPECT_EQ(tension, mode == BondFailure::tension);
    EXPECT_EQ(shear, mode == BondFailure::shear);
    breaks += tension || shear;
    const BondState& e = expected[b];
    const double f_scale = std::abs(e.fn) + norm(e.fs), m_scale = std::abs(e.mn) + norm(e.ms);
    EXPECT_TRUE(near(states[b].fn, e.fn, f_scale)) << states[b].fn << " vs " << e.fn;
    EXPECT_TRUE(near(norm(states[b].fs - e.fs), 0.0, f_scale));
    EXPECT_TRUE(near(states[b].mn, e.mn, m_scale));
    EXPECT_TRUE(near(norm(states[b].ms - e.ms), 0.0, m_scale));
    const BondLoad load =
        mode == BondFailure::none ? parallel_bond_load(e, n[l], 0.9 * kR, 0.8 * kR) : BondLoad{};
    const Vec3 f{loads.fx[l] - before.fx[l], loads.fy[l] - before.fy[l],
                 loads.fz[l] - before.fz[l]};
    const Vec3 ti{loads.tix[l] - before.tix[l], loads.tiy[l] - before.tiy[l],
                  loads.tiz[l] - before.tiz[l]};
    const Vec3 tj{loads.tjx[l] - before.tjx[l], loads.tjy[l] - before.tjy[l],
                  loads.tjz[l] - before.tjz[l]};
    EXPECT_TRUE(near(norm(f - load.force_i), 0.0, f_scale));
    EXPECT_TRUE(near(norm(ti - load.torque_i), 0.0, m_scale + kR * f_scale));
    EXPECT_TRUE(near(norm(tj - load.torque_j), 0.0, m_scale + kR * f_scale));
  }
  EXPECT_EQ((failed.tension | failed.shear) & ~bonded, 0);
  EXPECT_TRUE((failed.tension >> 1) & 1u);  // the lane pulled apart
  EXPECT_TRUE((failed.shear >> 3) & 1u);    // the lane slid across
  EXPECT_LT(breaks, 7);                     // most hold
#else
  GTEST_SKIP() << "built without AVX-512: no eight-lane loop";
#endif
}

}  // namespace
}  // namespace sandbridge::dem
