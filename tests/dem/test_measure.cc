// Measurement spheres and servo consolidation: simple cubic porosity 1 - pi/6 within 1 %; servo
// walls reach their target within 1 %; the average stress (Eq. 4.24) of a central measurement
// sphere equals the wall stress within 5 %.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "dem/core/simulation.h"
#include "dem/measure/measurement.h"
#include "dem/packing/box_sample.h"

namespace sandbridge::dem {
namespace {

TEST(Measurement, IntersectionVolumeLimits) {
  const double r = 1.0;
  EXPECT_EQ(sphere_intersection_volume(r, r, 2.0), 0.0);
  EXPECT_NEAR(sphere_intersection_volume(2.0, 0.5, 0.5), 4.0 / 3.0 * M_PI * 0.125, 1e-15);
  // Two unit spheres at distance 1: 5 pi / 12.
  EXPECT_NEAR(sphere_intersection_volume(r, r, 1.0), 5.0 * M_PI / 12.0, 1e-14);
  // Continuity at internal tangency.
  EXPECT_NEAR(sphere_intersection_volume(2.0, 0.5, 1.5 - 1e-12),
              sphere_intersection_volume(2.0, 0.5, 1.5 + 1e-12), 1e-10);
}

TEST(Measurement, SimpleCubicPorosity) {
  Simulation sim;
  const double R = 0.5e-3, a = 2 * R;
  const int n = 16;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k)
        sim.add_particle({i * a, j * a, k * a}, R, 2650);
  sim.setup();
  const double exact = 1.0 - M_PI / 6.0;
  // The region cuts the lattice differently at each radius; the error oscillates and shrinks
  // as the region grows (about 1/radius^2).
  auto worst = [&](double from, double to) {
    double w = 0.0;
    for (double radius = from; radius <= to + 1e-9; radius += 0.25) {
      const Measurement m = measure(sim, {{7.5 * a, 7.5 * a, 7.5 * a}, radius * a});
      w = std::max(w, std::abs(m.porosity - exact) / exact);
    }
    return w;
  };
  const double small = worst(3.0, 4.0), large = worst(5.0, 6.5);
  EXPECT_LT(large, 0.01);
  EXPECT_LT(large, 0.5 * small);
}

// A simple cubic lattice between six servo walls: the stress field is uniform, so the
// measurement sphere must see the wall stress; sigma = (1 - n) / sum V_p sum (x_c - x_p) F
// (Eq. 4.24) gives f / a^2 per axis.
TEST(Consolidation, ServoReachesTargetAndAverageStressMatchesWallsOnALattice) {
  Simulation sim;
  const double R = 0.5e-3, a = 2 * R;
  const int n = 8;
  sim.contact().contact_modulus = 1.0e6 / (4.0 * R);  // k = 1e6 N/m per particle
  sim.contact().friction = 0.0;
  sim.integration().local_damping = 0.7;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k)
        sim.add_particle({(i + 0.5) * a, (j + 0.5) * a, (k + 0.5) * a}, R, 2650);
  const Vec3 lo{0, 0, 0}, hi{n * a, n * a, n * a};
  const std::size_t first = add_box_walls(sim, lo, hi, 1.0e6, 0.0);
  sim.setup();
  const double target = 2.0e5;
  const ConsolidationResult r =
      consolidate_box(sim, first, {target, target, 1.5 * target}, 0.01, 0.01, 50000);
  ASSERT_TRUE(r.converged) << "steps " << r.steps << " ratio " << r.unbalanced_force_ratio;
  for (int k = 0; k < 6; ++k) {
    const double t = k < 4 ? target : 1.5 * target;
    EXPECT_LT(std::abs(r.wall_stress[static_cast<std::size_t>(k)] - t) / t, 0.01) << "wall " << k;
  }
  const Measurement m = measure(sim, {0.5 * (lo + hi), 2.6 * a});
  const double wall[3] = {
      0.5 * (sim.walls()[first].stress() + sim.walls()[first + 1].stress()),
      0.5 * (sim.walls()[first + 2].stress() + sim.walls()[first + 3].stress()),
      0.5 * (sim.walls()[first + 4].stress() + sim.walls()[first + 5].stress())};
  for (int d = 0; d < 3; ++d)
    EXPECT_LT(std::abs(m.stress[static_cast<std::size_t>(4 * d)] - wall[d]) / wall[d], 0.05)
        << "axis " << d << ": " << m.stress[static_cast<std::size_t>(4 * d)] << " vs " << wall[d];
  EXPECT_NEAR(m.coordination, 6.0, 1e-9);
  EXPECT_LT(std::abs(m.stress[1]), 1e-6 * target);  // no shear
}

// A random sample of spheres consolidated by the servo walls to an isotropic stress: the walls
// reach the target within 1 % with the unbalanced-force ratio below 1 %.
TEST(Consolidation, ServoConsolidatesARandomSample) {
  Simulation sim;
  sim.contact().contact_modulus = 1.0e6 / (4.0 * 0.5e-3);
  sim.contact().friction = 0.3;
  sim.integration().local_damping = 0.7;
  BoxSampleRequest q;
  q.upper = {9e-3, 9e-3, 9e-3};
  q.n_particles = 500;
  q.radius_min = 0.4e-3;
  q.radius_max = 0.5e-3;
  q.seed = 3;
  add_random_spheres_in_box(sim, q);
  const std::size_t first = add_box_walls(sim, q.lower, q.upper, 1.0e6, 0.0);
  for (std::size_t k = 0; k < 6; ++k)
    sim.walls()[first + k].servo_max_velocity = 0.2;
  sim.setup();
  const double target = 2.0e5;
  const ConsolidationResult r =
      consolidate_box(sim, first, {target, target, target}, 0.01, 0.01, 60000);
  ASSERT_TRUE(r.converged) << "steps " << r.steps << " ratio " << r.unbalanced_force_ratio;
  for (double s : r.wall_stress)
    EXPECT_LT(std::abs(s - target) / target, 0.01);
  EXPECT_LT(r.unbalanced_force_ratio, 0.01);
}

}  // namespace
}  // namespace sandbridge::dem
