// Cylindrical-sector measurement regions: exact slice areas, sphere-sector volumes against
// closed forms, porosity of a regular packing, and the best-fit strain rate.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "dem/core/simulation.h"
#include "dem/measure/sector.h"

namespace sandbridge::dem {
namespace {

double rel(double computed, double exact) {
  return std::abs(computed - exact) / std::abs(exact);
}

CylindricalSector sector(double r1, double r2, double t1, double t2, double z1, double z2) {
  CylindricalSector s;
  s.r_inner = r1;
  s.r_outer = r2;
  s.theta_begin = t1;
  s.theta_end = t2;
  s.z_bottom = z1;
  s.z_top = z2;
  return s;
}

TEST(DiscSectorArea, ClosedForms) {
  const double a = 1.0;
  // Disc wholly inside.
  EXPECT_NEAR(disc_sector_area(sector(0.0, 10.0, 0.0, 2 * M_PI, 0, 1), 3.0, 1.0, a), M_PI, 1e-14);
  // Disc on the axis, quarter wedge: a quarter of the disc.
  EXPECT_NEAR(disc_sector_area(sector(0.0, 2.0, 0.3, 0.3 + M_PI / 2, 0, 1), 0.0, 0.0, a), M_PI / 4,
              1e-14);
  // Disc on the axis, full annulus r1 < a: the ring.
  EXPECT_NEAR(disc_sector_area(sector(0.4, 2.0, 0.0, 2 * M_PI, 0, 1), 0.0, 0.0, a),
              M_PI * (1.0 - 0.16), 1e-14);
  // Half-plane x > 0 (wedge -pi/2 .. pi/2) and a disc centred at (h, 0): disc less the segment.
  for (double h : {-0.7, -0.2, 0.0, 0.35, 0.9}) {
    const double segment_beyond = a * a * std::acos(h / a) - h * std::sqrt(a * a - h * h);
    EXPECT_NEAR(disc_sector_area(sector(0.0, 50.0, -M_PI / 2, M_PI / 2, 0, 1), h, 0.0, a),
                M_PI * a * a - segment_beyond, 1e-12)
        << "h = " << h;
  }
  // Lens of the disc and the outer circle (full turn): two circular segments.
  const double r = 1.5, d = 2.0;
  const double lens = r * r * std::acos((d * d + r * r - a * a) / (2 * d * r)) +
                      a * a * std::acos((d * d + a * a - r * r) / (2 * d * a)) -
                      0.5 * std::sqrt((-d + r + a) * (d + r - a) * (d - r + a) * (d + r + a));
  EXPECT_NEAR(disc_sector_area(sector(0.0, r, 0.0, 2 * M_PI, 0, 1), 0.0, d, a), lens, 1e-13);
}

TEST(SphereSectorVolume, ClosedFormsWithinOneInABillion) {
  const double R = 1.0, full = 4.0 / 3.0 * M_PI;
  double worst = 0.0;
  const auto check = [&](double computed, double exact) {
    worst = std::max(worst, rel(computed, exact));
    EXPECT_LT(rel(computed, exact), 1e-9) << computed << " vs " << exact;
  };
  // Inside.
  check(sphere_sector_volume(sector(0.0, 10.0, 0.0, 2 * M_PI, -5, 5), {2.0, 1.0, 0.0}, R), full);
  // Cap cut by the top plane: pi h^2 (3R - h) / 3.
  for (double h : {0.1, 0.8, 1.5}) {
    const double z_top = -R + h;
    check(sphere_sector_volume(sector(0.0, 10.0, 0.0, 2 * M_PI, -5, z_top), {0, 0, 0}, R),
          M_PI * h * h * (3 * R - h) / 3.0);
  }
  // Coaxial cylinder of radius c < R: 4 pi / 3 (R^3 - (R^2 - c^2)^(3/2)).
  for (double c : {0.3, 0.7, 0.95})
    check(sphere_sector_volume(sector(0.0, c, 0.0, 2 * M_PI, -5, 5), {0, 0, 0}, R),
          4.0 * M_PI / 3.0 * (R * R * R - std::pow(R * R - c * c, 1.5)));
  // The rest of a sphere beyond the inner cylinder of a ring: full less the coaxial part.
  check(sphere_sector_volume(sector(0.6, 10.0, 0.0, 2 * M_PI, -5, 5), {0, 0, 0}, R),
        full - 4.0 * M_PI / 3.0 * (R * R * R - std::pow(R * R - 0.36, 1.5)));
  // Half-space x > 0 as a wedge, sphere centred at x_c: full less a cap of height R - x_c.
  for (double xc : {-0.6, 0.25, 0.8}) {
    const double h = R + xc;  // height of the part with x > 0
    check(sphere_sector_volume(sector(0.0, 50.0, -M_PI / 2, M_PI / 2, -5, 5), {xc, 0.0, 0.0}, R),
          M_PI * h * h * (3 * R - h) / 3.0);
  }
  std::printf("worst relative error of the closed-form cases: %.2e\n", worst);
}

TEST(SphereSectorVolume, SectorsOfAPartitionAddUpToTheSphere) {
  // 3 rings x 5 wedges x 3 slabs tile space; a sphere in general position is cut by all of them.
  const double rings[] = {0.0, 0.7, 1.6, 100.0};
  const double slabs[] = {-100.0, -0.3, 0.4, 100.0};
  const Vec3 centre{0.9, 0.5, 0.1};
  const double R = 1.1;
  double sum = 0.0;
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 5; ++k)
      for (int l = 0; l < 3; ++l) {
        const double t1 = 0.2 + 2 * M_PI * k / 5.0, t2 = 0.2 + 2 * M_PI * (k + 1) / 5.0;
        sum += sphere_sector_volume(sector(rings[i], rings[i + 1], t1, t2, slabs[l], slabs[l + 1]),
                                    centre, R);
      }
  const double exact = 4.0 / 3.0 * M_PI * R * R * R;
  std::printf("partition of 45 sectors: relative error %.2e\n", rel(sum, exact));
  EXPECT_LT(rel(sum, exact), 1e-9);
}

TEST(SectorMeasurement, PorosityOfARingPackingMatchesTheClosedForm) {
  // N touching spheres on a ring of radius rho0 = R / sin(pi/N), layers touching in z. A sector
  // from the inner to the outer edge of the ring whose four cuts pass through sphere centres
  // holds m x L sphere volumes (halves and quarters at the cuts), so that
  // porosity = 1 - N sin(pi/N) / 6 whatever m and L. A centroid count would not see the halves.
  const int N = 12, m = 4, L = 3;
  const double R = 0.5e-3, rho0 = R / std::sin(M_PI / N);
  Simulation sim;
  for (int layer = 0; layer <= L + 1; ++layer)
    for (int k = 0; k < N; ++k) {
      const double t = 2 * M_PI * k / N;
      sim.add_particle({rho0 * std::cos(t), rho0 * std::sin(t), R + 2 * R * layer}, R, 2650.0);
    }
  sim.setup();
  const CylindricalSector s = sector(rho0 - R, rho0 + R, 0.0, 2 * M_PI * m / N, R, R + 2 * R * L);
  const Measurement meas = measure(sim, s);
  const double exact = 1.0 - N * std::sin(M_PI / N) / 6.0;
  std::printf("ring packing porosity %.12f, closed form %.12f\n", meas.porosity, exact);
  EXPECT_NEAR(meas.porosity, exact, 1e-9);
  // Every sphere touches two ring and (inside the stack) two layer neighbours; the sector holds
  // at least the (m - 1) x (L - 1) spheres whose centres are strictly inside.
  EXPECT_GE(meas.n_particles, static_cast<std::size_t>((m - 1) * (L - 1)));
}

TEST(SectorMeasurement, StrainRateOfAUniformDeformationIsRecoveredExactly) {
  const double g[9] = {1.5, -0.4, 0.2, 0.7, -2.0, 0.3, -0.1, 0.9, 0.6};  // 1/s
  const Vec3 v0{0.01, -0.02, 0.005};
  Simulation sim;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 300; ++k) {
    const Vec3 x{0.02 * u(rng), 0.02 * u(rng), 0.01 + 0.01 * u(rng)};
    const std::size_t i = sim.add_particle(x, 1.0e-4, 2650.0);
    sim.particles().set_velocity(i, {v0.x + g[0] * x.x + g[1] * x.y + g[2] * x.z,
                                     v0.y + g[3] * x.x + g[4] * x.y + g[5] * x.z,
                                     v0.z + g[6] * x.x + g[7] * x.y + g[8] * x.z});
  }
  sim.setup();
  const Measurement meas = measure(sim, sector(0.004, 0.018, 0.5, 4.0, 0.002, 0.018));
  ASSERT_GE(meas.n_particles, 20u);
  double worst = 0.0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const double exact = 0.5 * (g[3 * i + j] + g[3 * j + i]);
      worst =
          std::max(worst, std::abs(meas.strain_rate[static_cast<std::size_t>(3 * i + j)] - exact));
    }
  std::printf("strain rate: largest error %.2e 1/s (largest component 2 1/s)\n", worst);
  EXPECT_LT(worst, 1e-12 * 2.0);

  // The full gradient, spin included.
  std::vector<Vec3> points, values;
  for (std::size_t i = 0; i < sim.particles().size(); ++i) {
    points.push_back(sim.particles().position(i));
    values.push_back(sim.particles().velocity(i));
  }
  const GradientFit fit = fit_gradient(points, values);
  ASSERT_TRUE(fit.defined);
  for (int k = 0; k < 9; ++k)
    EXPECT_NEAR(fit.gradient[static_cast<std::size_t>(k)], g[k], 2e-12);
}

TEST(SectorMeasurement, GradientOfPointsInOnePlaneIsNotDefined) {
  std::vector<Vec3> points, values;
  for (int k = 0; k < 10; ++k) {
    points.push_back({0.1 * k, 0.03 * k * k, 0.0});
    values.push_back({1.0, 0.0, 0.0});
  }
  EXPECT_FALSE(fit_gradient(points, values).defined);
}

TEST(SectorMeasurement, BadSectorsAreRefused) {
  Simulation sim;
  EXPECT_THROW(measure(sim, sector(0.2, 0.1, 0, 1, 0, 1)), InputError);
  EXPECT_THROW(measure(sim, sector(0.0, 0.1, 1, 0.5, 0, 1)), InputError);
  EXPECT_THROW(measure(sim, sector(0.0, 0.1, 0, 1, 1, 1)), InputError);
}

}  // namespace
}  // namespace sandbridge::dem
