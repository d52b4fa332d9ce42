// Permeability and porosity update (thesis Eq. 3.19, 3.22-3.23, Fig. 3.4):
// - each formula against values worked by hand from the equations (1e-12 relative);
// - Eq. 3.19 with the porosity strain equals the Kozeny-Carman ratio;
// - a simple cubic lattice compressed uniformly: every block follows Eq. 3.19 with the lattice's
//   exact volumetric strain within 3 % (a dilation that lowers a sphere's count is, by the
//   thesis's rule, taken as sanding: see DilationThatLowersTheCountIsSanding);
// - particles removed from one block: sanding branch with the measured porosities, and a block
//   emptied above T is fully sanded at 100 D;
// - a grid too fine for the packing is rejected with the count and a suggestion.
#include <gtest/gtest.h>

#include <cmath>

#include "dem/spf/permeability.h"

namespace sandbridge::spf {
namespace {

constexpr double kDarcy = 9.869233e-13;

TEST(PermeabilityLaw, TortikeByHand) {
  // (1 - 0.02/0.25)^3 / (1 - 0.02) = 0.92^3 / 0.98 = 0.778688 / 0.98
  EXPECT_NEAR(kozeny_carman_tortike(1e-12, 0.25, -0.02), 1e-12 * 0.778688 / 0.98, 1e-24);
  // (1 + 0.01/0.25)^3 / 1.01 = 1.124864 / 1.01
  EXPECT_NEAR(kozeny_carman_tortike(1e-12, 0.25, 0.01), 1e-12 * 1.124864 / 1.01, 1e-24);
  EXPECT_EQ(kozeny_carman_tortike(3e-13, 0.3, 0.0), 3e-13);
  EXPECT_THROW(kozeny_carman_tortike(1e-12, 0.25, -0.25), std::domain_error);
}

TEST(PermeabilityLaw, TortikeWithPorosityStrainIsKozenyCarman) {
  const double phi0 = 0.25, k0 = 5e-13;
  for (double phi : {0.18, 0.22, 0.25, 0.3, 0.4}) {
    const double eps = volumetric_strain_from_porosity(phi0, phi);
    const double kc = k0 * std::pow(phi / phi0, 3) * std::pow((1 - phi0) / (1 - phi), 2);
    EXPECT_NEAR(kozeny_carman_tortike(k0, phi0, eps), kc, 1e-12 * kc) << phi;
  }
}

TEST(PermeabilityLaw, SandingByHand) {
  // Eq. 3.22: 0.6 D + (100 - 0.6) D (0.55 - 0.25)/(0.85 - 0.25) = 0.6 + 99.4 x 0.5 = 50.3 D.
  EXPECT_NEAR(sanding_permeability(0.6 * kDarcy, 100 * kDarcy, 0.25, 0.55, 0.85), 50.3 * kDarcy,
              1e-12 * 50.3 * kDarcy);
  // Eq. 3.23: 0.25 + (0.95 - 0.25) x 0.5 = 0.6.
  EXPECT_NEAR(sanding_porosity(0.25, 0.95, 0.25, 0.55, 0.85), 0.6, 1e-15);
  // 0.3 + (0.95 - 0.3)(0.4 - 0.3)/(0.85 - 0.3) = 0.3 + 0.65 / 5.5
  EXPECT_NEAR(sanding_porosity(0.3, 0.95, 0.3, 0.4, 0.85), 0.3 + 0.65 / 5.5, 1e-15);
  // The ends: no change at phi_full, the upper bound at T and beyond.
  EXPECT_EQ(sanding_permeability(1e-12, 1e-10, 0.3, 0.3, 0.85), 1e-12);
  EXPECT_EQ(sanding_permeability(1e-12, 1e-10, 0.3, 0.85, 0.85), 1e-10);
  EXPECT_EQ(sanding_permeability(1e-12, 1e-10, 0.3, 0.95, 0.85), 1e-10);
}

GridParameters small_grid() {
  GridParameters g;
  g.inner_radius = 0.008;
  g.outer_radius = 0.024;
  g.height = 0.006;
  g.n_r = 2;
  g.n_theta = 12;
  g.n_z = 1;
  g.spacing = RadialSpacing::uniform;
  return g;
}

// Simple cubic lattice of R = 0.5 mm spheres at spacing a, over a box larger than the grid so
// that every measurement sphere sees the same medium.
dem::ParticleSystem lattice(double a) {
  dem::ParticleSystem ps;
  const double half = 0.034, zlo = -0.008, zhi = 0.014;
  const int n = static_cast<int>(2 * half / a), nz = static_cast<int>((zhi - zlo) / a);
  for (int ix = 0; ix <= n; ++ix)
    for (int iy = 0; iy <= n; ++iy)
      for (int iz = 0; iz <= nz; ++iz)
        ps.add({-half + ix * a, -half + iy * a, zlo + iz * a}, 0.5e-3, 2650.0, 1.0e6);
  return ps;
}

// The lattice extends beyond the grid, so the spheres are measured whole.
PermeabilityParameters unclipped() {
  PermeabilityParameters p;
  p.clip_to_grid = false;
  return p;
}

void scale_about_origin(dem::ParticleSystem& ps, double s) {
  for (std::size_t i = 0; i < ps.size(); ++i)
    ps.set_position(i, s * ps.position(i));
}

TEST(PermeabilityUpdate, ClippedSpheresSeeTheSamplePorosity) {
  // A lattice only inside the grid's annulus and slab: spheres of the inner ring reach into the
  // well and all reach beyond the platens. Clipped to the grid, every block reads the lattice
  // porosity 1 - (pi/6)(2R/a)^3 within 8 % (the rest is the looser layer of a cubic lattice cut
  // by the curved walls, 5.7 % at worst); measured whole, they read 37 % off.
  const CylindricalGrid grid{small_grid()};
  const double a = 1.05e-3;
  dem::ParticleSystem ps;
  for (int ix = -40; ix <= 40; ++ix)
    for (int iy = -40; iy <= 40; ++iy)
      for (int iz = 0; iz < 6; ++iz) {
        const dem::Vec3 x{ix * a, iy * a, 0.5 * a + iz * a};
        const double r = std::hypot(x.x, x.y);
        if (r > 0.008 + 0.5 * a && r < 0.024 - 0.5 * a)
          ps.add(x, 0.5e-3, 2650.0, 1.0e6);
      }
  const double phi = 1.0 - M_PI / 6.0 * std::pow(1.0e-3 / a, 3);
  PermeabilityUpdate clipped(PermeabilityParameters{}, grid);
  clipped.initialise(ps, 1e-12);
  PermeabilityUpdate whole(unclipped(), grid);
  whole.initialise(ps, 1e-12);
  double worst_clipped = 0.0, worst_whole = 0.0;
  for (std::size_t b = 0; b < grid.n_blocks(); ++b) {
    worst_clipped = std::max(worst_clipped, std::abs(clipped.porosity()[b] - phi) / phi);
    worst_whole = std::max(worst_whole, std::abs(whole.porosity()[b] - phi) / phi);
  }
  std::printf("lattice porosity %.4f: worst block error clipped %.3e, whole %.3e\n", phi,
              worst_clipped, worst_whole);
  EXPECT_LT(worst_clipped, 0.08);
  EXPECT_GT(worst_whole, 0.3);
}

TEST(PermeabilityUpdate, InsideFractionOfKnownCuts) {
  GridParameters g;
  g.inner_radius = 0.01;
  g.outer_radius = 10.0;  // the radial walls far away: only the platens cut
  g.height = 0.02;
  g.n_r = 1;
  g.n_theta = 3;
  g.n_z = 1;
  const CylindricalGrid grid{g};
  // A small sphere (size 0.0625: R = 0.041 m ~ 2 h) at the block centre, r = 5 m: the fraction
  // inside the slab of height h through its centre is 3 h / (4 R) - h^3 / (16 R^3).
  const double size = 0.0625;
  const double rm = measurement_radius(grid, 0, size);
  const double h = g.height;
  const double exact = 3.0 * h / (4.0 * rm) - h * h * h / (16.0 * rm * rm * rm);
  const double f = measurement_inside_fraction(grid, 0, size, 64);
  std::printf("slab fraction %.5f, exact %.5f\n", f, exact);
  EXPECT_NEAR(f, exact, 0.01 * exact);
  GridParameters big = g;
  big.height = 100.0;
  big.n_z = 20;
  EXPECT_NEAR(measurement_inside_fraction(CylindricalGrid{big}, 3 * 10, 0.2), 1.0, 1e-12);
}

TEST(PermeabilityUpdate, UniformStrainFollowsTortike) {
  const CylindricalGrid grid{small_grid()};
  const double a0 = 1.05e-3;
  for (double a1 : {1.035e-3, 1.02e-3}) {  // compression: the counts do not fall
    dem::ParticleSystem ps = lattice(a0);
    PermeabilityUpdate up(unclipped(), grid);
    up.initialise(ps, 1e-12);
    scale_about_origin(ps, a1 / a0);
    up.update(ps);
    const double eps = std::pow(a1 / a0, 3) - 1.0;  // the lattice's volumetric strain
    const double phi0 = 1.0 - M_PI / 6.0 * std::pow(1.0e-3 / a0, 3);
    const double k_exact = kozeny_carman_tortike(1e-12, phi0, eps);
    double worst = 0.0;
    for (std::size_t b = 0; b < grid.n_blocks(); ++b) {
      EXPECT_FALSE(up.sanding(b));
      worst = std::max(worst, std::abs(up.permeability()[b] - k_exact) / k_exact);
    }
    std::printf("eps_v %.4f: k/k0 exact %.4f, worst block error %.3e\n", eps, k_exact / 1e-12,
                worst);
    EXPECT_LT(worst, 0.03);
  }
}

TEST(PermeabilityUpdate, DilationThatLowersTheCountIsSanding) {
  const CylindricalGrid grid{small_grid()};
  dem::ParticleSystem ps = lattice(1.05e-3);
  PermeabilityUpdate up(unclipped(), grid);
  up.initialise(ps, 1e-12);
  const std::vector<BlockSample> before = up.samples();
  scale_about_origin(ps, 1.10 / 1.05);
  up.update(ps);
  for (std::size_t b = 0; b < grid.n_blocks(); ++b)
    EXPECT_EQ(up.sanding(b), up.samples()[b].n_particles < before[b].n_particles) << b;
}

TEST(PermeabilityUpdate, SandingBranchAndFullySanded) {
  const CylindricalGrid grid{small_grid()};
  dem::ParticleSystem ps = lattice(1.05e-3);
  const PermeabilityParameters pp = unclipped();
  PermeabilityUpdate up(pp, grid);
  up.initialise(ps, 0.6 * kDarcy);
  const std::vector<BlockSample> before = up.samples();
  // Block 0 loses every other particle of its sphere; block 5 loses all of them.
  const std::size_t b0 = 0, b5 = 5;
  const dem::Vec3 c0 = grid.block_centre(b0), c5 = grid.block_centre(b5);
  const double r0 = measurement_radius(grid, b0, pp.sphere_size);
  const double r5 = measurement_radius(grid, b5, pp.sphere_size);
  int m = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (norm(ps.position(i) - c0) < r0 && (m++ % 2) == 0)
      ps.flags[i] |= dem::flag_removed;
    if (norm(ps.position(i) - c5) < r5 + 0.5e-3)
      ps.flags[i] |= dem::flag_removed;
  }
  up.update(ps);
  const std::vector<BlockSample>& after = up.samples();
  ASSERT_LT(after[b0].n_particles, before[b0].n_particles);
  EXPECT_TRUE(up.sanding(b0));
  EXPECT_FALSE(up.fully_sanded(b0));
  const double k_hand = sanding_permeability(0.6 * kDarcy, 100 * kDarcy, before[b0].porosity,
                                             after[b0].porosity, 0.85);
  EXPECT_NEAR(up.permeability()[b0], k_hand, 1e-12 * k_hand);
  EXPECT_NEAR(
      up.porosity()[b0],
      sanding_porosity(before[b0].porosity, 0.95, before[b0].porosity, after[b0].porosity, 0.85),
      1e-12);
  EXPECT_GT(up.permeability()[b0], 0.6 * kDarcy);
  EXPECT_GT(after[b5].porosity, 0.85);
  EXPECT_TRUE(up.fully_sanded(b5));
  EXPECT_EQ(up.permeability()[b5], 100 * kDarcy);
  EXPECT_EQ(up.porosity()[b5], 0.95);
  std::printf("block 0: porosity %.4f -> %.4f, k = %.3f D\n", before[b0].porosity,
              after[b0].porosity, up.permeability()[b0] / kDarcy);
}

// A fully sanded block keeps the upper bounds of k and phi whatever loose grain passes through
// its sphere: one grain in or out of an emptied sphere is a 100 % change of its count, and
// counted it would hold the convergence measure at exactly 1 for as long as grains pass.
TEST(PermeabilityUpdate, ALooseGrainInAFullySandedBlockIsNoChange) {
  const CylindricalGrid grid{small_grid()};
  dem::ParticleSystem ps = lattice(1.05e-3);
  const PermeabilityParameters pp = unclipped();
  PermeabilityUpdate up(pp, grid);
  up.initialise(ps, 0.6 * kDarcy);
  const std::size_t b5 = 5;
  const dem::Vec3 c5 = grid.block_centre(b5);
  const double r5 = measurement_radius(grid, b5, pp.sphere_size);
  std::size_t loose = ps.size();
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (norm(ps.position(i) - c5) < r5 + 0.5e-3) {
      if (loose == ps.size() && norm(ps.position(i) - c5) < 0.5 * r5)
        loose = i;  // the one grain that stays, near the sphere's centre
      else
        ps.flags[i] |= dem::flag_removed;
    }
  ASSERT_LT(loose, ps.size());
  const UpdateChange emptied = up.update(ps);
  ASSERT_TRUE(up.fully_sanded(b5));
  // The sanding itself is a change: 0.6 D to 100 D, a relative change of 165.7.
  EXPECT_EQ(emptied.largest, UpdateChange::Quantity::permeability);
  EXPECT_NEAR(emptied.max(), 100.0 / 0.6 - 1.0, 1e-9);
  // The grain leaves the sphere and comes back: the flow's inputs stay where they are.
  const dem::Vec3 home = ps.position(loose);
  ps.set_position(loose, home + dem::Vec3{0.0, 0.0, 2.0 * r5});
  const UpdateChange out = up.update(ps);
  ps.set_position(loose, home);
  const UpdateChange back = up.update(ps);
  EXPECT_EQ(up.permeability()[b5], 100 * kDarcy);
  for (const UpdateChange* c : {&out, &back}) {
    EXPECT_LT(c->max(), 1e-12) << UpdateChange::name(c->largest) << " at block " << c->block;
  }
  // Elsewhere a change is found, and named with its block: block 0 loses half of its sphere.
  const dem::Vec3 c0 = grid.block_centre(0);
  const double r0 = measurement_radius(grid, 0, pp.sphere_size);
  int m = 0;
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (norm(ps.position(i) - c0) < r0 && (m++ % 2) == 0)
      ps.flags[i] |= dem::flag_removed;
  const UpdateChange half = up.update(ps);
  EXPECT_EQ(half.block, 0u);
  EXPECT_NEAR(half.particles, 0.5, 0.05);
  EXPECT_EQ(half.max(), std::max({half.particles, half.permeability, half.porosity}));
  EXPECT_NE(half.largest, UpdateChange::Quantity::none);
}

TEST(PermeabilityUpdate, TooFewParticlesNamesTheCount) {
  GridParameters g = small_grid();
  g.n_theta = 200;  // thin sectors: spheres too small for 0.5 mm grains
  g.n_z = 6;
  const CylindricalGrid grid{g};
  dem::ParticleSystem ps = lattice(1.05e-3);
  PermeabilityUpdate up(unclipped(), grid);
  try {
    up.initialise(ps, 1e-12);
    FAIL() << "expected an InputError";
  } catch (const dem::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("holds"), std::string::npos) << what;
    EXPECT_NE(what.find("coarser"), std::string::npos) << what;
  }
}

TEST(PermeabilityUpdate, ParametersRejectImpossibleValues) {
  dem::ParameterSchema schema;
  PermeabilityParameters::declare_parameters(schema);
  dem::ParameterValues v = dem::default_values(schema);
  PermeabilityParameters p;
  p.parse_parameters(v);
  EXPECT_EQ(p.min_particles, 6);
  EXPECT_DOUBLE_EQ(p.sanded_porosity, 0.85);
  v.set("SPF/Permeability update/sanded permeability", "0");
  EXPECT_THROW(p.parse_parameters(v), dem::InputError);
}

}  // namespace
}  // namespace sandbridge::spf
