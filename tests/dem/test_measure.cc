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

TEST(Consolidation, ServoReachesTargetAndAverageStressMatchesWalls) {
  Simulation sim;
  sim.contact().contact_modulus = 1.0e6 / (4.0 * 0.5e-3);  // k = 1e6 N/m per particle
  // Frictionless consolidation gives a homogeneous isotropic state; with friction, stresses
  // locked in during compression from the walls make the interior of so small a sample (ten
  // grains across) carry 25-35 % less than the walls.
  sim.contact().friction = 0.0;
  sim.integration().local_damping = 0.7;
  BoxSampleRequest q;
  q.upper = {11e-3, 11e-3, 11e-3};
  q.n_particles = 900;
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
      consolidate_box(sim, first, {target, target, target}, 0.01, 0.01, 100000);
  ASSERT_TRUE(r.converged) << "steps " << r.steps << " ratio " << r.unbalanced_force_ratio;
  for (double s : r.wall_stress)
    EXPECT_LT(std::abs(s - target) / target, 0.01);
  const Vec3 lo{sim.walls()[first].point.x, sim.walls()[first + 2].point.y,
                sim.walls()[first + 4].point.z};
  const Vec3 hi{sim.walls()[first + 1].point.x, sim.walls()[first + 3].point.y,
                sim.walls()[first + 5].point.z};
  const Vec3 centre = 0.5 * (lo + hi);
  // The sphere leaves out the wall layer (about one grain), whose packing differs.
  const double radius = 0.4 * std::min({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
  const Measurement m = measure(sim, {centre, radius});
  EXPECT_GT(m.n_particles, 50u);
  EXPECT_LT(std::abs(m.mean_stress() - target) / target, 0.05) << m.mean_stress();
  for (int d = 0; d < 3; ++d)
    EXPECT_LT(std::abs(m.stress[static_cast<std::size_t>(4 * d)] - target) / target, 0.10);
  EXPECT_GT(m.coordination, 3.0);
  EXPECT_GT(m.porosity, 0.3);
  EXPECT_LT(m.porosity, 0.5);
}

}  // namespace
}  // namespace sandbridge::dem
