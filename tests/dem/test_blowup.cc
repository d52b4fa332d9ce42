// Stability of the explicit integration: the critical time step counts every contact a grain
// has (walls included, Hertz-Mindlin at its current overlap), the blow-up watch stops a run
// whose motion no stable integration gives, and the automatic time step of a lattice of
// touching spheres does not depend on the thread count.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "dem/core/simulation.h"
#include "dem/packing/box_sample.h"
#include "test_helpers.h"

namespace sandbridge::dem {
namespace {

constexpr double kR = 0.5e-3;
constexpr double kDensity = 2650.0;

double sphere_mass(double r) {
  return kDensity * 4.0 / 3.0 * M_PI * r * r * r;
}

// n^3 spheres on a simple cubic lattice of spacing a in a periodic box, with random velocities
// of 1 cm/s (test_helpers.h; without the jitter when `jitter` is 0).
void lattice(Simulation& sim, int n, double a, double jitter, std::uint64_t seed) {
  testing::periodic_lattice(sim, n, kR, a, jitter, seed);
}

struct LatticeRun {
  double dt_at_setup = 0.0, dt_at_end = 0.0;
  std::vector<double> positions;
};

LatticeRun run_touching_lattice(int threads, int steps, double a = 2.0 * kR, double jitter = 0.0,
                                double speed_scale = 1.0) {
  Simulation sim;
  lattice(sim, 10, a, jitter, 7);  // every neighbour exactly in contact
  for (std::size_t i = 0; i < sim.particles().size(); ++i)
    sim.particles().set_velocity(i, speed_scale * sim.particles().velocity(i));
  sim.set_threads(threads);
  sim.integration().time_step = 0.0;  // automatic
  sim.setup();
  LatticeRun r;
  r.dt_at_setup = sim.time_step();
  sim.step(steps);
  r.dt_at_end = sim.time_step();
  const auto& p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i)
    for (double v : {p.x[i], p.y[i], p.z[i]})
      r.positions.push_back(v);
  std::printf("%d thread(s): dt %.17g s at setup, %.17g s after %d steps, %zu list builds\n",
              threads, r.dt_at_setup, r.dt_at_end, steps, sim.neighbors().n_builds());
  return r;
}

// (a) Critical time step of one contact: a sphere pressed into a rigid wall, alone, so that its
// critical time step is that of the contact's spring, sqrt(m / k).

/// A sphere of radius kR centred `overlap` closer than kR to a rigid plane wall z = 0.
Simulation sphere_on_wall(ContactLaw law, double overlap) {
  Simulation sim;
  sim.domain().set({-4 * kR, -4 * kR, -4 * kR}, {4 * kR, 4 * kR, 4 * kR}, {false, false, false});
  sim.contact().law = law;
  sim.contact().law_name = law == ContactLaw::linear ? "linear" : "hertz_mindlin";
  sim.contact().young_modulus = 1.0e8;  // soft grains: Hertz stiffer than the Rayleigh bound
  sim.contact().poisson_ratio = 0.25;
  sim.contact().contact_modulus = 5.0e8;  // linear: k = 4 R E_c = 1e6 N/m
  sim.add_particle({0, 0, kR - overlap}, kR, kDensity);
  Wall w = Wall::plane({0, 0, 0}, {0, 0, 1}, 1.0e-4);
  w.stiffness = 0.0;  // rigid
  w.young_modulus = 0.0;
  w.shear_normal_ratio = 1.0;
  sim.walls().push_back(w);
  sim.setup();
  return sim;
}

TEST(CriticalTimeStep, HertzMindlinSpherePressedOnAWallIsThatOfItsTangentStiffness) {
  const double overlap = 0.05 * kR, e = 1.0e8, nu = 0.25;
  const Simulation sim = sphere_on_wall(ContactLaw::hertz_mindlin, overlap);
  // Rigid wall: E* = E / (1 - nu^2), R* = R; k_n = dF/dd = 2 E* sqrt(R* d) is larger than the
  // Mindlin k_s = 8 G* sqrt(R* d), G* = E / (2 (2 - nu)(1 + nu)).
  const double kn = 2.0 * e / (1.0 - nu * nu) * std::sqrt(kR * overlap);
  const double ks = 8.0 * e / (2.0 * (2.0 - nu) * (1.0 + nu)) * std::sqrt(kR * overlap);
  ASSERT_GT(kn, ks);
  const double expected = std::sqrt(sphere_mass(kR) / kn);
  const double rayleigh =
      M_PI * kR * std::sqrt(kDensity / (e / (2.0 * (1.0 + nu)))) / (0.1631 * nu + 0.8766);
  std::printf("Hertz-Mindlin on a wall: dt_crit %.6g s, sqrt(m / k_n) %.6g s, Rayleigh %.6g s\n",
              sim.critical_time_step(), expected, rayleigh);
  ASSERT_LT(expected, 0.8 * rayleigh);  // the contact, not the Rayleigh bound, is binding
  EXPECT_NEAR(sim.critical_time_step(), expected, 1e-12 * expected);
}

TEST(CriticalTimeStep, LinearSphereBetweenTwoWallsIsThatOfBothSprings) {
  // One wall alone gives k_w in series with the sphere's k < k, which the floor of the own
  // stiffness covers; two walls press it with 2 k (rigid walls: the series stiffness is k).
  Simulation sim = sphere_on_wall(ContactLaw::linear, 0.01 * kR);
  Wall top = Wall::plane({0, 0, 2 * kR - 0.02 * kR}, {0, 0, -1}, 1.0e-4);
  top.stiffness = 4.0e6;  // in series with the sphere's 1e6 N/m: 0.8e6 N/m
  top.shear_normal_ratio = 1.0;
  sim.walls().push_back(top);
  const double k = 4.0 * kR * 5.0e8;
  const double expected = std::sqrt(sphere_mass(kR) / (k + k * 4.0e6 / (k + 4.0e6)));
  EXPECT_NEAR(sim.critical_time_step(), expected, 1e-12 * expected);
}

TEST(CriticalTimeStep, HertzMindlinPairIsThatOfItsTangentStiffness) {
  Simulation sim;
  sim.domain().set({-4 * kR, -4 * kR, -4 * kR}, {4 * kR, 4 * kR, 4 * kR}, {false, false, false});
  sim.contact().law = ContactLaw::hertz_mindlin;
  sim.contact().young_modulus = 1.0e8;
  sim.contact().poisson_ratio = 0.25;
  const double overlap = 0.1 * kR, e = 1.0e8, nu = 0.25;
  sim.add_particle({-kR + 0.5 * overlap, 0, 0}, kR, kDensity);
  sim.add_particle({kR - 0.5 * overlap, 0, 0}, kR, kDensity);
  sim.setup();
  // Two equal grains: E* = E / (2 (1 - nu^2)), R* = R / 2.
  const double kn = 2.0 * e / (2.0 * (1.0 - nu * nu)) * std::sqrt(0.5 * kR * overlap);
  const double expected = std::sqrt(sphere_mass(kR) / kn);
  EXPECT_NEAR(sim.critical_time_step(), expected, 1e-12 * expected);
}

// (b) The blow-up watch: a lattice run at a time step far above critical (the stiffness raised
// after the time step was fixed) is stopped while its state is still finite.
TEST(BlowupWatch, StopsARunFarAboveTheCriticalTimeStepBeforeItIsNaN) {
  Simulation sim;
  lattice(sim, 6, 1.998 * kR, 0.002, 3);
  const double m = sphere_mass(kR);
  sim.integration().time_step = 0.2 * std::sqrt(m / 1.4e7);
  sim.setup();
  const double critical_before = sim.critical_time_step();
  for (double& k : sim.particles().stiffness)
    k *= 400.0;  // contact kn 5.6e9 N/m: the time step is now 8 times the critical one
  bool stopped = false;
  std::string message;
  try {
    sim.step(2000);
  } catch (const UnstableMotionError& e) {
    stopped = true;
    message = e.what();
  }
  ASSERT_TRUE(stopped) << "2000 steps at 8 times the critical time step ran through";
  std::printf("stopped after %ld steps (critical %.4g s before, dt %.4g s): %s\n", sim.n_steps(),
              critical_before, sim.time_step(), message.c_str());
  EXPECT_LE(sim.n_steps(), 100);
  const ParticleSystem& p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i)
    ASSERT_TRUE(std::isfinite(p.x[i] + p.y[i] + p.z[i] + norm2(p.velocity(i))))
        << "particle " << i << " not finite when the run was stopped";
  EXPECT_NE(message.find("moves"), std::string::npos);
  EXPECT_NE(message.find("Integration/time step"), std::string::npos);
  EXPECT_NE(message.find("Contact/contact modulus"), std::string::npos);
  EXPECT_NE(message.find("Contact/restitution"), std::string::npos);
}

TEST(BlowupWatch, ReportsANonFiniteStateAndTheUnbalancedRatioIsNaN) {
  Simulation sim;
  lattice(sim, 4, 1.998 * kR, 0.002, 5);
  sim.integration().time_step = 0.2 * std::sqrt(sphere_mass(kR) / 1.4e7);
  sim.setup();
  sim.step(5);
  EXPECT_GE(sim.unbalanced_force_ratio(), 0.0);
  sim.particles().vx[7] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(std::isnan(sim.unbalanced_force_ratio()));
  try {
    sim.check_motion_is_bounded();
    ADD_FAILURE() << "a NaN velocity passed the watch";
  } catch (const UnstableMotionError& e) {
    EXPECT_NE(std::string(e.what()).find("not finite"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("particle 7 "), std::string::npos) << e.what();
  }
}

TEST(BlowupWatch, AStableRunIsNotStopped) {
  // The watch must not trip on fast but stable motion: grains at 5 m/s in a loose lattice at
  // the automatic time step move far less than half a radius per step.
  Simulation sim;
  lattice(sim, 5, 2.2 * kR, 0.0, 9);
  for (std::size_t i = 0; i < sim.particles().size(); ++i)
    sim.particles().set_velocity(i, 500.0 * sim.particles().velocity(i));
  sim.setup();
  EXPECT_NO_THROW(sim.step(500));
  EXPECT_EQ(sim.n_steps(), 500);
}

// (c) The soft-grain Hertz-Mindlin box consolidation (cases/dem-box-consolidation with
// Contact/young modulus = 1e8 Pa), smaller: 150 grains. With the Rayleigh bound alone its time
// step was 2.2 times critical at the target stress and the run ended in NaN.
TEST(BlowupWatch, SoftHertzMindlinBoxConsolidationStaysBounded) {
  Simulation sim;
  sim.contact().law = ContactLaw::hertz_mindlin;
  sim.contact().law_name = "hertz_mindlin";
  sim.contact().young_modulus = 1.0e8;
  sim.contact().poisson_ratio = 0.25;
  sim.contact().friction = 0.3;
  sim.contact().restitution = 1.0;
  sim.integration().local_damping = 0.7;
  BoxSampleRequest request;
  request.upper = {0.0063, 0.0063, 0.0063};
  request.n_particles = 150;
  request.radius_min = 0.4e-3;
  request.radius_max = 0.5e-3;
  request.seed = 3;
  add_random_spheres_in_box(sim, request);
  const std::size_t first = add_box_walls(sim, request.lower, request.upper, 1.0e6, 0.0);
  for (std::size_t k = 0; k < 6; ++k)
    sim.walls()[first + k].servo_max_velocity = 0.2;
  sim.setup();
  const ConsolidationResult r = consolidate_box(sim, first, {2e5, 2e5, 2e5}, 0.01, 0.01, 40000);
  double vmax = 0.0;
  for (std::size_t i = 0; i < sim.particles().size(); ++i)
    vmax = std::max(vmax, norm(sim.particles().velocity(i)));
  std::printf(
      "soft Hertz-Mindlin box: %s after %ld steps, unbalanced force ratio %.4g, wall "
      "stress %.4g Pa, largest speed %.3g m/s, dt %.4g s (critical %.4g s)\n",
      r.converged ? "converged" : "not converged", r.steps, r.unbalanced_force_ratio,
      r.wall_stress[0], vmax, sim.time_step(), sim.critical_time_step());
  EXPECT_LT(vmax, 0.2);  // no faster than the servo may drive the walls
  EXPECT_TRUE(r.converged);
  EXPECT_LT(r.unbalanced_force_ratio, 0.01);
  EXPECT_NEAR(r.wall_stress[0], 2e5, 2e3);
  EXPECT_LE(sim.time_step(), sim.critical_time_step());
}

// (4) The automatic time step of a lattice of exactly touching spheres is the same on one and
// two threads: it is fixed at setup and at list rebuilds from positions that agree to round-off
// (and bit for bit here, where the list is not rebuilt), and it counts all six contacts.
TEST(CriticalTimeStep, TouchingLatticeHasTheSameAutomaticStepOnOneAndTwoThreads) {
  const LatticeRun a = run_touching_lattice(1, 150), b = run_touching_lattice(2, 150);
  EXPECT_EQ(a.dt_at_setup, b.dt_at_setup);
  EXPECT_EQ(a.dt_at_end, b.dt_at_end);
  const double six_contacts = 0.8 * std::sqrt(sphere_mass(kR) / (6.0 * 1.4e7));
  EXPECT_NEAR(a.dt_at_setup, six_contacts, 1e-12 * six_contacts);
  double worst = 0.0;
  for (std::size_t k = 0; k < a.positions.size(); ++k)
    worst = std::max(worst, std::abs(a.positions[k] - b.positions[k]));
  std::printf("touching lattice, 150 steps: 1 and 2 threads differ by %.3g of a radius\n",
              worst / kR);
  EXPECT_LT(worst, 1e-12 * kR);
}

/// Largest position difference (m) between one and two threads after `steps` on the jittered,
/// overlapping lattice of tests/dem/test_threads.cc (8^3 spheres), at the automatic time step.
double thread_difference_at_automatic_step(double safety_factor, double restitution, int steps) {
  std::vector<double> positions[2];
  for (int threads : {1, 2}) {
    Simulation sim;
    lattice(sim, 8, 1.998 * kR, 0.002, 7);
    sim.contact().restitution = restitution;
    sim.integration().safety_factor = safety_factor;
    sim.set_threads(threads);
    sim.setup();
    sim.step(steps);
    for (std::size_t i = 0; i < sim.particles().size(); ++i)
      for (double v : {sim.particles().x[i], sim.particles().y[i], sim.particles().z[i]})
        positions[threads - 1].push_back(v);
  }
  double worst = 0.0;
  for (std::size_t k = 0; k < positions[0].size(); ++k)
    worst = std::max(worst, std::abs(positions[0][k] - positions[1][k]));
  return worst;
}

// The 1-vs-2-thread difference of a lattice at the automatic time step does not come from the
// time step (the same on both, above): without dashpots, or at a smaller safety factor, the two
// agree to round-off. With restitution 0.5 at the default safety factor 0.8 the difference
// grows by about 1.3 a step to 0.25 % of a radius in 150 steps: the dashpots, which
// sqrt(m / k_sum) does not count, put the lattice's fastest (rotational) mode at its stability
// limit (stable step (2 / omega)(sqrt(1 + zeta^2) - zeta)), and round-off grows there.
TEST(CriticalTimeStep, LatticeAtTheAutomaticStepAgreesOnOneAndTwoThreadsWithoutDashpots) {
  const double no_dashpots = thread_difference_at_automatic_step(0.8, 1.0, 150);
  const double smaller_step = thread_difference_at_automatic_step(0.6, 0.5, 150);
  const double dashpots = thread_difference_at_automatic_step(0.8, 0.5, 150);
  std::printf(
      "1 vs 2 threads after 150 steps, of a radius: restitution 1 safety 0.8: %.3g; "
      "restitution 0.5 safety 0.6: %.3g; restitution 0.5 safety 0.8: %.3g\n",
      no_dashpots / kR, smaller_step / kR, dashpots / kR);
  EXPECT_LT(no_dashpots, 1e-12 * kR);
  EXPECT_LT(smaller_step, 1e-12 * kR);
}

}  // namespace
}  // namespace sandbridge::dem
