// One and two threads on the sample the sanding scenes run: a bonded cylinder of grains between
// rigid platens, the outer wall under servo control, drilled, with produced grains removed. From
// one state, a short run on one thread and on two threads must agree within round-off: the same
// bonds break, the same grains are produced, and positions, velocities and wall states differ
// by no more than the round-off that a few hundred steps of a dense packing amplify.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "dem/contact/parallel_bond.h"
#include "dem/core/simulation.h"
#include "dem/packing/drilling.h"
#include "dem/packing/radius_expansion.h"
#include "dem/production/sand_production.h"

namespace sandbridge::dem {
namespace {

constexpr double kHole = 2.0e-3;        // m, radius of the drilled hole
constexpr double kStress = 2.0e6;       // Pa, radial and axial consolidation stress
constexpr double kRadiusMin = 0.4e-3;   // m
constexpr double kRadiusMax = 0.65e-3;  // m

struct Sample {
  Simulation sim;
  VesselWalls walls;
};

/// About 500 grains in a cylinder of 6 mm radius, bonded at a low stress, consolidated,
/// drilled, the platens then fixed and the outer wall servo-controlled to kStress. Bonds are
/// weak enough that some break around the hole in the run that follows.
Sample drilled_sample() {
  Sample s;
  Simulation& sim = s.sim;
  sim.contact().contact_modulus = 1.0e9;
  sim.contact().shear_normal_ratio = 0.2;
  sim.contact().friction = 0.5;
  sim.contact().restitution = 1.0;
  sim.integration().local_damping = 0.7;
  RadiusExpansionParameters q;
  q.vessel.shape = VesselShape::cylinder;
  q.vessel.outer_radius = 6.0e-3;
  q.vessel.height = 4.0e-3;
  q.sizes = SizeDistribution::uniform(kRadiusMin, kRadiusMax);
  q.target_porosity = 0.40;
  q.expansion_stages = 5;
  q.steps_per_stage = 300;
  q.max_equilibrium_steps = 5000;
  q.seed = 3;
  s.walls = pack_by_radius_expansion(sim, q).walls;
  consolidate_cylinder(sim, s.walls, 0.2e6, 0.2e6, 0.02, 0.02, 20000);
  BondParameters bp;
  bp.normal_strength = 4.0e6;
  bp.shear_strength = 8.0e6;
  bp.radius_multiplier_min = 0.3;
  bp.radius_multiplier_max = 1.0;
  bp.degree_of_bonding = 0.5;
  bp.gap_tolerance = 1.0e-6;
  bond_sample(sim, bp, 5.0e9, 0.2, 7);
  consolidate_cylinder(sim, s.walls, kStress, kStress, 0.02, 0.02, 20000);
  drill_hole(sim, {0, 0, 0}, {0, 0, 1}, kHole, 0);
  for (const std::size_t k : {s.walls.bottom, s.walls.top}) {
    Wall& w = sim.walls()[k];
    w.servo = false;
    w.velocity = Vec3{};
  }
  Wall& outer = sim.walls()[s.walls.outer];
  outer.servo = true;
  outer.target_stress = kStress;
  return s;
}

struct RunRecord {
  std::vector<double> x, y, z, vx, vy, vz, fx;
  std::vector<std::uint8_t> broken, removed;
  std::size_t produced = 0;
  double outer_radius = 0.0, outer_stress = 0.0;
};

RunRecord run(const Simulation& prepared, int threads, long steps) {
  Simulation sim = prepared;
  sim.set_threads(threads);
  ProductionParameters pp;
  pp.well_radius = kHole;
  pp.check_interval = 50;
  SandProduction production(pp);
  production.step(sim, steps);
  RunRecord r;
  const ParticleSystem& p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    r.x.push_back(p.x[i]);
    r.y.push_back(p.y[i]);
    r.z.push_back(p.z[i]);
    r.vx.push_back(p.vx[i]);
    r.vy.push_back(p.vy[i]);
    r.vz.push_back(p.vz[i]);
    r.fx.push_back(p.fx[i]);
    r.removed.push_back(p.is_removed(i) ? 1 : 0);
  }
  r.broken.assign(sim.bonds().broken.begin(), sim.bonds().broken.end());
  r.produced = production.cumulative_grains();
  for (const Wall& w : sim.walls())
    if (w.shape == WallShape::cylinder_outside || w.shape == WallShape::cylinder_inside) {
      r.outer_radius = w.radius;
      r.outer_stress = w.stress();
    }
  return r;
}

double largest_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k)
    d = std::max(d, std::abs(a[k] - b[k]));
  return d;
}

double largest_magnitude(const std::vector<double>& a) {
  double m = 0.0;
  for (double v : a)
    m = std::max(m, std::abs(v));
  return m;
}

class ThreadsOnADrilledSample : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { sample_ = new Sample(drilled_sample()); }
  static void TearDownTestSuite() {
    delete sample_;
    sample_ = nullptr;
  }
  static Sample* sample_;
};
Sample* ThreadsOnADrilledSample::sample_ = nullptr;

void expect_round_off(const RunRecord& a, const RunRecord& b, const char* what) {
  ASSERT_EQ(a.x.size(), b.x.size());
  const double dx = std::max(
      {largest_difference(a.x, b.x), largest_difference(a.y, b.y), largest_difference(a.z, b.z)});
  const double speed = std::max(largest_magnitude(a.vx), 1e-30);
  const double dv = std::max({largest_difference(a.vx, b.vx), largest_difference(a.vy, b.vy),
                              largest_difference(a.vz, b.vz)});
  const double df = largest_difference(a.fx, b.fx), force = largest_magnitude(a.fx);
  std::printf(
      "%s: largest differences: position %.3g m (%.2g of the smallest radius), velocity %.3g "
      "m/s (%.2g of the largest), force x %.3g N (%.2g of the largest); %zu grains produced, "
      "outer wall %.9g m at %.6g Pa\n",
      what, dx, dx / kRadiusMin, dv, dv / speed, df, df / force, a.produced, a.outer_radius,
      a.outer_stress);
  // Round-off of 200 steps: one part in 1e10 of a radius, 1e8 of the largest speed and force.
  // The difference grows about tenfold every 20 steps here while bonds break around the hole
  // (200 steps: 1e-16 m and 1e-10 m/s; 400 steps: 1e-12 m and 1e-7 m/s, the same for two
  // threads as for the other loop), so the run stops before it reaches the tolerance; another
  // trajectory would differ at the level of the motion itself.
  EXPECT_LT(dx, 1e-10 * kRadiusMin);
  EXPECT_LT(dv, 1e-8 * speed);
  EXPECT_LT(df, 1e-8 * force);
  EXPECT_EQ(a.broken, b.broken) << "another set of bonds broke";
  EXPECT_EQ(a.removed, b.removed) << "other grains were produced";
  EXPECT_EQ(a.produced, b.produced);
  EXPECT_NEAR(a.outer_radius, b.outer_radius, 1e-10 * kRadiusMin);
  EXPECT_NEAR(a.outer_stress, b.outer_stress, 1e-8 * kStress);
}

TEST_F(ThreadsOnADrilledSample, OneAndTwoThreadsAgreeWithinRoundOffScalarLoop) {
  Simulation prepared = sample_->sim;
  prepared.set_batched_contacts(false);
  const long steps = 200;
  const RunRecord one = run(prepared, 1, steps), two = run(prepared, 2, steps);
  // The run must test something: bonds break during it.
  std::size_t broke = 0;
  for (std::size_t b = 0; b < one.broken.size(); ++b)
    broke += one.broken[b] != prepared.bonds().broken[b] ? 1 : 0;
  std::printf("%zu bonds broke or left with their grains during the run\n", broke);
  EXPECT_GT(broke, 0u);
  expect_round_off(one, two, "scalar loop, 1 vs 2 threads");
}

TEST_F(ThreadsOnADrilledSample, OneAndTwoThreadsAgreeWithinRoundOffEightLaneLoop) {
  Simulation prepared = sample_->sim;
  prepared.set_batched_contacts(true);
  const long steps = 200;
  expect_round_off(run(prepared, 1, steps), run(prepared, 2, steps),
                   "eight-lane loop, 1 vs 2 threads");
}

TEST_F(ThreadsOnADrilledSample, EightLaneAndScalarLoopsAgreeWithinRoundOff) {
  Simulation scalar = sample_->sim, vector = sample_->sim;
  scalar.set_batched_contacts(false);
  vector.set_batched_contacts(true);
  expect_round_off(run(scalar, 1, 200), run(vector, 1, 200), "scalar vs eight-lane, 1 thread");
}

TEST_F(ThreadsOnADrilledSample, TwoThreadsAreBitIdenticalRunToRun) {
  const RunRecord a = run(sample_->sim, 2, 200), b = run(sample_->sim, 2, 200);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.vx, b.vx);
  EXPECT_EQ(a.broken, b.broken);
}

}  // namespace
}  // namespace sandbridge::dem
