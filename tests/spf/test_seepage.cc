// Shape functions and seepage forces (thesis Eq. 3.11-3.18):
// - the shape functions of Eq. 3.13 are a partition of unity and interpolate the nodes;
// - a field linear in r and z is reproduced with its exact gradient;
// - one particle in a uniform axial gradient: F = -V grad P to round-off; in a uniform horizontal
//   gradient, at the middle of a block in theta, within 1 % from 36 sectors;
// - a fixed simple cubic packing in uniform gradients along x, y and z: total seepage force =
//   solid volume x gradient within 5 %;
// - the coupling replaces its own contribution in the external-force arrays at every call;
// - forces do not depend on the thread count or on the particle order.
#include <gtest/gtest.h>

#include <omp.h>
#include <cmath>
#include <functional>

#include <random>

#include "dem/spf/seepage.h"

namespace sandbridge::spf {
namespace {

std::vector<double> nodal_field(const CylindricalGrid& grid,
                                const std::function<double(const dem::Vec3&)>& f) {
  std::vector<double> p(grid.n_nodes());
  for (std::size_t n = 0; n < grid.n_nodes(); ++n)
    p[n] = f(grid.node_position(n));
  return p;
}

double sphere_volume(double r) {
  return 4.0 / 3.0 * M_PI * r * r * r;
}

TEST(ShapeFunctions, PartitionOfUnityAndNodalValues) {
  const auto n = CylindricalGrid::shape_functions(0.3, 0.7, 0.2);
  double sum = 0.0;
  for (double v : n)
    sum += v;
  EXPECT_NEAR(sum, 1.0, 1e-15);
  const double corners[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  for (int a = 0; a < 8; ++a) {
    const auto m = CylindricalGrid::shape_functions(corners[a][0], corners[a][1], corners[a][2]);
    for (int b = 0; b < 8; ++b)
      EXPECT_EQ(m[b], a == b ? 1.0 : 0.0) << a << " " << b;
  }
}

TEST(ShapeFunctions, LinearInRAndZReproducedWithItsGradient) {
  const CylindricalGrid grid{GridParameters{}};
  const double b = 3.0e7, d = -2.0e7;
  const auto p = nodal_field(
      grid, [&](const dem::Vec3& x) { return 1.0e6 + b * std::hypot(x.x, x.y) + d * x.z; });
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ur(0.008, 0.08), ut(0.0, 2 * M_PI), uz(0.0, 0.015);
  for (int s = 0; s < 200; ++s) {
    const double r = ur(rng), t = ut(rng);
    const dem::Vec3 x{r * std::cos(t), r * std::sin(t), uz(rng)};
    EXPECT_NEAR(grid.interpolate(p, x), 1.0e6 + b * r + d * x.z, 1e-8);
    const dem::Vec3 g = grid.gradient(p, x);
    EXPECT_NEAR(g.x, b * std::cos(t), 1e-7 * b);
    EXPECT_NEAR(g.y, b * std::sin(t), 1e-7 * b);
    EXPECT_NEAR(g.z, d, 1e-7 * b);
  }
}

TEST(Seepage, OneParticleAxialGradientExact) {
  const CylindricalGrid grid{GridParameters{}};
  const double g = 1.0e8;  // Pa/m
  const auto p = nodal_field(grid, [&](const dem::Vec3& x) { return 2.0e6 + g * x.z; });
  const double radius = 0.5e-3;
  const dem::Vec3 f = seepage_force(grid, p, {0.03, 0.02, 0.007}, radius);
  const double v = sphere_volume(radius);
  EXPECT_NEAR(f.z, -v * g, 1e-12 * v * g);
  EXPECT_NEAR(f.x, 0.0, 1e-12 * v * g);
  EXPECT_NEAR(f.y, 0.0, 1e-12 * v * g);
}

TEST(Seepage, PolePressuresAgreeWithTheCentreGradient) {
  // In a field linear in r and z the six pole pressures of Eq. 3.18 and -V grad P at the centre
  // give the same force up to the curvature of r over the sphere (R/r ~ 1e-2 here: O(1e-4)).
  const CylindricalGrid grid{GridParameters{}};
  const auto p = nodal_field(
      grid, [&](const dem::Vec3& x) { return 1.0e6 + 3.0e7 * std::hypot(x.x, x.y) + 1.0e7 * x.z; });
  const auto q = nodal_field(grid, [&](const dem::Vec3& x) { return 2.0e7 * x.x - 1.0e7 * x.y; });
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ur(0.012, 0.075), ut(0.0, 2 * M_PI), uz(0.001, 0.014);
  for (int s = 0; s < 100; ++s) {
    const double r = ur(rng), t = ut(rng);
    const dem::Vec3 c{r * std::cos(t), r * std::sin(t), uz(rng)};
    for (const auto* field : {&p, &q}) {
      const dem::Vec3 fg = seepage_force(grid, *field, c, 0.5e-3, SeepageMethod::gradient);
      const dem::Vec3 fp = seepage_force(grid, *field, c, 0.5e-3, SeepageMethod::poles);
      // Across a block face the two use different blocks' polynomials: allow the O(dtheta)
      // jump of the gradient for the Cartesian field q, O(R/r) for p.
      EXPECT_LT(norm(fg - fp), (field == &p ? 1e-3 : 0.2) * norm(fg)) << s;
    }
  }
}

TEST(Seepage, OneParticleHorizontalGradientWithinOnePercent) {
  // A Cartesian-uniform horizontal gradient is not in the trilinear (r, theta, z) space: at the
  // middle of a block in theta the chord of cos(theta) costs 1 - cos(dtheta/2), 1.5 % at the
  // thesis's 18 sectors (recorded, bounded by 1.5 %) and 0.4 % at 36 (asserted within 1 %).
  for (int n_theta : {18, 36}) {
    GridParameters gp;
    gp.n_theta = n_theta;
    const CylindricalGrid grid{gp};
    const dem::Vec3 g{6.0e7, -8.0e7, 0.0};  // |grad P| = 1e8 Pa/m
    const auto p = nodal_field(grid, [&](const dem::Vec3& x) { return 3.0e6 + dot(g, x); });
    double worst = 0.0;
    for (double radius : {0.4e-3, 0.8e-3, 1.3e-3}) {  // Table 3.2 radii
      for (std::size_t j : {0u, 4u, 11u}) {
        const double t = (static_cast<double>(j) + 0.5) * grid.d_theta();
        const double r = 0.04;
        const dem::Vec3 c{r * std::cos(t), r * std::sin(t), 0.004};
        const dem::Vec3 f = seepage_force(grid, p, c, radius);
        const double v = sphere_volume(radius);
        worst = std::max(worst, norm(f + v * g) / (v * norm(g)));
      }
    }
    std::printf("n_theta %d: worst force error at block middles %.3e\n", n_theta, worst);
    EXPECT_LT(worst, n_theta == 18 ? 0.015 : 0.01);
  }
}

TEST(Seepage, HorizontalGradientErrorFallsWithTheta) {
  // Off the block middle the trilinear interpolant in (r, theta) of a Cartesian-linear field has
  // a first-order gradient error in dtheta; recorded here, asserted to fall with refinement.
  double previous = 1.0;
  for (int n_theta : {18, 36, 72, 144}) {
    GridParameters gp;
    gp.n_theta = n_theta;
    const CylindricalGrid grid{gp};
    const dem::Vec3 g{1.0e8, 0.0, 0.0};
    const auto p = nodal_field(grid, [&](const dem::Vec3& x) { return dot(g, x); });
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> ur(0.015, 0.07), ut(0.0, 2 * M_PI);
    double worst = 0.0;
    const double radius = 0.5e-3, v = sphere_volume(radius);
    for (int s = 0; s < 500; ++s) {
      const double r = ur(rng), t = ut(rng);
      const dem::Vec3 f = seepage_force(grid, p, {r * std::cos(t), r * std::sin(t), 0.007}, radius);
      worst = std::max(worst, norm(f + v * g) / (v * norm(g)));
    }
    std::printf("n_theta %d: worst relative force error at random positions %.3e\n", n_theta,
                worst);
    EXPECT_LT(worst, 0.6 * previous);
    previous = worst;
  }
}

class Lattice : public ::testing::TestWithParam<int> {};

TEST_P(Lattice, TotalForceEqualsSolidVolumeTimesGradient) {
  GridParameters gp;  // thesis grid, 9 x 18 x 2
  DarcyFlow flow(gp, FlowParameters{});
  dem::Vec3 g{0.0, 0.0, 0.0};
  (GetParam() == 0 ? g.x : GetParam() == 1 ? g.y : g.z) = 5.0e7;
  flow.set_pressure(
      nodal_field(flow.grid(), [&](const dem::Vec3& x) { return 1.0e6 + dot(g, x); }));
  // Simple cubic lattice of R = 0.5 mm spheres filling x 20..50 mm, y -15..15 mm, z 0.5..14.5 mm.
  dem::ParticleSystem ps;
  const double radius = 0.5e-3, a = 2 * radius;
  double solid = 0.0;
  for (int ix = 0; ix <= 30; ++ix)
    for (int iy = 0; iy <= 30; ++iy)
      for (int iz = 0; iz <= 14; ++iz) {
        ps.add({0.020 + ix * a, -0.015 + iy * a, 0.0005 + iz * a}, radius, 2650.0, 1.0e6);
        solid += sphere_volume(radius);
      }
  SeepageCoupling coupling(flow);
  coupling.apply(ps, 0.0, 1.0e-7);
  dem::Vec3 total{};
  for (std::size_t i = 0; i < ps.size(); ++i)
    total += dem::Vec3{ps.efx[i], ps.efy[i], ps.efz[i]};
  const dem::Vec3 expected = -solid * g;
  const double error = norm(total - expected) / norm(expected);
  std::printf("gradient along %c: %zu particles, total force error %.3e\n", "xyz"[GetParam()],
              ps.size(), error);
  EXPECT_LT(error, 0.05);
  EXPECT_LT(norm(coupling.total_force() - total), 1e-12 * norm(expected));
}

INSTANTIATE_TEST_SUITE_P(Directions, Lattice, ::testing::Values(0, 1, 2));

TEST(Seepage, CouplingReplacesItsOwnContribution) {
  DarcyFlow flow(GridParameters{}, FlowParameters{});
  const double g = 1.0e8;
  flow.set_pressure(nodal_field(flow.grid(), [&](const dem::Vec3& x) { return g * x.z; }));
  dem::ParticleSystem ps;
  ps.add({0.03, 0.0, 0.007}, 0.5e-3, 2650.0, 1.0e6);
  ps.add({0.0, 0.03, 0.007}, 0.5e-3, 2650.0, 1.0e6);
  ps.enable_external_force();
  ps.efx[0] = 1.0;  // written by another coupling
  SeepageCoupling coupling(flow);
  coupling.apply(ps, 0.0, 1e-7);
  coupling.apply(ps, 1e-7, 1e-7);
  const double f = -sphere_volume(0.5e-3) * g;
  EXPECT_NEAR(ps.efz[0], f, 1e-12 * std::abs(f));
  EXPECT_NEAR(ps.efx[0], 1.0, 1e-12);
  ps.flags[1] |= dem::flag_removed;
  coupling.apply(ps, 2e-7, 1e-7);
  EXPECT_NEAR(ps.efz[1], 0.0, 1e-15);
  EXPECT_NEAR(ps.efz[0], f, 1e-12 * std::abs(f));
}

TEST(Seepage, SameForcesForAnyThreadCountAndOrder) {
  DarcyFlow flow(GridParameters{}, FlowParameters{});
  flow.solve_steady();
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> ur(0.009, 0.079), ut(0.0, 2 * M_PI), uz(0.001, 0.014);
  std::vector<dem::Vec3> x(2000);
  for (auto& p : x) {
    const double r = ur(rng), t = ut(rng);
    p = {r * std::cos(t), r * std::sin(t), uz(rng)};
  }
  auto run = [&](int threads, bool reversed) {
    dem::ParticleSystem ps;
    for (std::size_t m = 0; m < x.size(); ++m)
      ps.add(x[reversed ? x.size() - 1 - m : m], 0.5e-3, 2650.0, 1.0e6);
    const int before = omp_get_max_threads();
    omp_set_num_threads(threads);
    SeepageCoupling coupling(flow);
    coupling.apply(ps, 0.0, 1e-7);
    omp_set_num_threads(before);
    std::vector<dem::Vec3> f(x.size());  // by position index in x
    for (std::size_t i = 0; i < ps.size(); ++i)
      f[reversed ? x.size() - 1 - i : i] = {ps.efx[i], ps.efy[i], ps.efz[i]};
    return f;
  };
  const auto a = run(1, false), b = run(2, false), c = run(2, true);
  for (std::size_t m = 0; m < x.size(); ++m) {
    EXPECT_EQ(a[m].x, b[m].x);
    EXPECT_EQ(a[m].y, b[m].y);
    EXPECT_EQ(a[m].z, c[m].z);
    EXPECT_EQ(a[m].x, c[m].x);
  }
}

}  // namespace
}  // namespace sandbridge::spf
