// Invariance: one and two threads agree within round-off; the same thread count is
// bit-identical. Neighbour list equals the brute-force pair search in a periodic box.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <set>

#include "dem/core/simulation.h"
#include "test_helpers.h"

namespace sandbridge::dem {
namespace {

constexpr double kR = 0.5e-3;

// n^3 spheres on a jittered simple cubic lattice in a periodic box, slightly overlapping (0.1 %
// on the lattice), with random velocities.
void lattice(Simulation& sim, int n, std::uint64_t seed) {
  testing::periodic_lattice(sim, n, kR, 1.998 * kR, 0.002, seed);
}

/// Bonds on about 30 % of the contacts, weak enough that some break within the run.
BondParameters lattice_bonds() {
  BondParameters b;
  b.normal_stiffness = b.shear_stiffness = 1.4e7 / (M_PI * kR * kR);  // as the contact
  b.normal_strength = b.shear_strength = 2.0e7;  // Pa: about 40 % break within the run
  b.radius_multiplier_min = 0.5;
  b.radius_multiplier_max = 1.0;
  b.degree_of_bonding = 0.3;
  return b;
}

struct RunOptions {
  bool batched = true;
  bool bonded = false;
};

/// Positions, velocity x and spin z of every sphere after `steps`, then the number of bonds
/// intact.
std::vector<double> run(int threads, int steps, RunOptions options = {}) {
  Simulation sim;
  lattice(sim, 10, 7);
  sim.set_threads(threads);
  sim.set_batched_contacts(options.batched);
  const double m = 2650 * 4.0 / 3.0 * M_PI * kR * kR * kR;
  sim.integration().time_step = 0.2 * std::sqrt(m / 1.4e7);  // as the benchmark
  sim.setup();
  if (options.bonded)
    sim.bond_contacts(lattice_bonds(), 11);
  sim.step(steps);
  std::vector<double> out;
  const auto& p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i)
    for (double v : {p.x[i], p.y[i], p.z[i], p.vx[i], p.wz[i]})
      out.push_back(v);
  out.push_back(static_cast<double>(sim.bonds().n_intact()));
  return out;
}

struct Differences {
  double position = 0.0, velocity = 0.0, spin = 0.0;
};

Differences largest_differences(const std::vector<double>& a, const std::vector<double>& b) {
  Differences d;
  for (std::size_t k = 0; k + 5 <= a.size(); k += 5) {
    for (int c = 0; c < 3; ++c)
      d.position = std::max(d.position, std::abs(a[k + c] - b[k + c]));
    d.velocity = std::max(d.velocity, std::abs(a[k + 3] - b[k + 3]));
    d.spin = std::max(d.spin, std::abs(a[k + 4] - b[k + 4]));
  }
  return d;
}

/// Positions within 1e-12 of a radius, velocities within 1e-9 of the initial speed and spins
/// within 1e-9 of the initial speed over a radius: round-off, not another trajectory.
void expect_round_off(const std::vector<double>& a, const std::vector<double>& b) {
  const Differences d = largest_differences(a, b);
  EXPECT_LT(d.position, 1e-12 * kR);
  EXPECT_LT(d.velocity, 1e-9 * 0.01);
  EXPECT_LT(d.spin, 1e-9 * 0.01 / kR);
  std::printf("largest differences: position %.3g m, velocity %.3g m/s, spin %.3g 1/s\n",
              d.position, d.velocity, d.spin);
}

TEST(Threads, SameThreadCountIsBitIdentical) {
  EXPECT_EQ(run(2, 300), run(2, 300));
}

TEST(Threads, OneAndTwoThreadsAgreeWithinRoundOff) {
  const std::vector<double> a = run(1, 300), b = run(2, 300);
  ASSERT_EQ(a.size(), b.size());
  const Differences d = largest_differences(a, b);
  EXPECT_LT(d.position, 1e-12 * kR);   // round-off only: 1e-12 of a radius
  EXPECT_LT(d.velocity, 1e-9 * 0.01);  // 1e-9 of the initial speed
}

TEST(Threads, EightLaneContactLoopAgreesWithTheScalarOneWithinRoundOff) {
  // The same contacts (sliding and sticking, across the periodic faces, list tails shorter than
  // eight) through contact/linear_pair_batch.h and through the scalar kernels; where this build
  // has no eight-lane loop both runs take the scalar one.
  const std::vector<double> a = run(1, 300), b = run(1, 300, {false, false});
  ASSERT_EQ(a.size(), b.size());
  expect_round_off(a, b);
}

TEST(Threads, EightLaneBondedLoopAgreesWithTheScalarOneWithinRoundOff) {
  // Parallel bonds on 30 % of the contacts, updated in the lanes of the eight-lane contact law;
  // bonded pairs that do not touch, and bonds that break during the run, included. The same
  // bonds break in both loops.
  const std::vector<double> a = run(1, 300, {true, true}), b = run(1, 300, {false, true});
  ASSERT_EQ(a.size(), b.size());
  const double intact = a.back(), bonded = run(1, 0, {false, true}).back();
  std::printf("bonds: %.0f at the start, %.0f intact after 300 steps (scalar loop: %.0f)\n", bonded,
              intact, b.back());
  EXPECT_EQ(intact, b.back());
  EXPECT_GT(bonded, 500.0);   // about 30 % of the lattice's contacts
  EXPECT_LT(intact, bonded);  // some broke
  EXPECT_GT(intact, 0.3 * bonded);
  expect_round_off(a, b);
}

TEST(NeighborList, MatchesBruteForceInPeriodicBox) {
  Simulation sim;
  lattice(sim, 8, 3);
  sim.neighbors().set_block_size(100);  // several blocks
  sim.setup();
  sim.step(200);  // particles have moved, the list has been rebuilt at least once or not
  sim.neighbors().build(sim.particles(), sim.domain());
  const auto& p = sim.particles();
  const double cut = sim.neighbors().skin();
  std::set<std::pair<std::uint32_t, std::uint32_t>> brute, listed;
  for (std::uint32_t i = 0; i < p.size(); ++i)
    for (std::uint32_t j = i + 1; j < p.size(); ++j) {
      const Vec3 d = sim.domain().minimum_image(p.position(j) - p.position(i));
      if (norm(d) < p.radius[i] + p.radius[j] + cut)
        brute.insert({i, j});
    }
  sim.neighbors().for_each_pair([&](std::uint32_t i, std::uint32_t j, std::uint8_t, const Vec3&) {
    listed.insert({i, j});
  });
  EXPECT_EQ(brute, listed);
  EXPECT_GT(sim.statistics().n_contacts, p.size());  // overlapping lattice: many contacts
}

TEST(NeighborList, HistoryCarriesOverARebuild) {
  Simulation sim;
  lattice(sim, 6, 5);
  sim.neighbors().set_block_size(50);  // several blocks
  sim.setup();
  sim.step(50);
  std::vector<Vec3> before;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  sim.neighbors().for_each_pair(
      [&](std::uint32_t i, std::uint32_t j, std::uint8_t, const Vec3& shear) {
        pairs.push_back({i, j});
        before.push_back(shear);
      });
  sim.neighbors().set_skin_fraction(0.2);  // a different list
  sim.neighbors().build(sim.particles(), sim.domain());
  std::size_t nonzero = 0;
  for (std::size_t m = 0; m < pairs.size(); ++m) {
    const Vec3* h = sim.neighbors().find(pairs[m].first, pairs[m].second);
    ASSERT_NE(h, nullptr);
    EXPECT_EQ(norm(*h - before[m]), 0.0);
    if (norm(before[m]) > 0.0)
      ++nonzero;
  }
  EXPECT_GT(nonzero, 0u);
}

}  // namespace
}  // namespace sandbridge::dem

namespace sandbridge::dem {
namespace {

// Renumbering the particles in space must not change the motion beyond round-off.
TEST(Reorder, SpatialRenumberingKeepsTheTrajectory) {
  auto make = [](Simulation& sim) {
    const double R = 0.5e-3, a = 1.998 * R;
    sim.domain().set({0, 0, 0}, {8 * a, 8 * a, 8 * a}, {true, true, true});
    sim.contact().contact_modulus = 1.4e7 / (2.0 * R);
    sim.contact().friction = 0.5;
    sim.contact().restitution = 0.5;
    sim.integration().local_damping = 0.0;
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    // Added in a scrambled order so that the renumbering moves them.
    std::vector<int> cells(512);
    for (int c = 0; c < 512; ++c)
      cells[static_cast<std::size_t>(c)] = (c * 197) % 512;
    for (int c : cells) {
      const int i = c % 8, j = (c / 8) % 8, k = c / 64;
      const auto p = sim.add_particle({(i + 0.5) * a, (j + 0.5) * a, (k + 0.5) * a}, R, 2650);
      sim.particles().set_velocity(p, {0.01 * u(rng), 0.01 * u(rng), 0.01 * u(rng)});
    }
    const double m = sim.particles().mass[0];
    sim.integration().time_step = 0.2 * std::sqrt(m / 1.4e7);
    sim.setup();
  };
  Simulation a, b;
  make(a);
  make(b);
  a.step(100);
  b.step(100);
  b.reorder_spatially();
  a.step(100);
  b.step(100);
  std::vector<std::size_t> where(b.particles().size());
  for (std::size_t k = 0; k < b.particles().size(); ++k)
    where[b.particles().id[k]] = k;
  double worst = 0.0;
  for (std::size_t i = 0; i < a.particles().size(); ++i) {
    const std::size_t k = where[a.particles().id[i]];
    worst = std::max(worst, norm(a.domain().minimum_image(a.particles().position(i) -
                                                          b.particles().position(k))));
  }
  EXPECT_LT(worst, 1e-12 * 0.5e-3);
  std::size_t moved = 0;
  for (std::size_t id = 0; id < where.size(); ++id)
    moved += where[id] != id ? 1 : 0;
  EXPECT_GT(moved, where.size() / 2);  // the renumbering did move particles
}

}  // namespace
}  // namespace sandbridge::dem
