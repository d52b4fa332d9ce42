// Sample preparation: size distributions, radius expansion in cylinders, servo consolidation,
// bonding and drilling.

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <algorithm>
#include <functional>

#include <cmath>
#include <cstdio>
#include <random>

#include "dem/contact/parallel_bond.h"
#include "dem/core/memory_estimate.h"
#include "dem/core/simulation.h"
#include "dem/packing/box_sample.h"
#include "dem/packing/drilling.h"
#include "dem/packing/equilibrium_parameters.h"
#include "dem/packing/radius_expansion.h"
#include "dem/packing/size_distribution.h"

namespace sandbridge::dem {
namespace {

TEST(EquilibriumParameters, OneSubsectionWithTheThesisDefaultsRefusesControlsNoStageCanMeet) {
  ParameterSchema schema;
  EquilibriumParameters::declare_parameters(schema);
  ASSERT_EQ(schema.entries().size(), 4u);
  for (const ParameterEntry& e : schema.entries())
    EXPECT_EQ(e.section, std::vector<std::string>{"Equilibrium"}) << e.name;
  ParameterValues values = default_values(schema);
  EquilibriumParameters q;
  q.parse_parameters(values);
  EXPECT_DOUBLE_EQ(q.unbalanced_force_tolerance, 0.01);
  EXPECT_DOUBLE_EQ(q.stress_tolerance, 0.01);
  EXPECT_EQ(q.max_steps, 200000);
  EXPECT_DOUBLE_EQ(q.servo_max_velocity, 1.0);
  for (const char* name :
       {"unbalanced force tolerance", "stress tolerance", "servo max velocity"}) {
    ParameterValues bad = values;
    bad.set(std::string("Equilibrium/") + name, "0");
    try {
      q.parse_parameters(bad);
      FAIL() << name << " = 0 was accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.parameter(), std::string("Equilibrium/") + name);
    }
  }
}

TEST(SizeDistribution, TableMassFractionsAreReproducedBySampling) {
  const SizeDistribution d = SizeDistribution::table({{0.8e-3, 0.0}, {1.6e-3, 0.3}, {2.6e-3, 1.0}});
  d.check();
  EXPECT_DOUBLE_EQ(d.cumulative_mass_fraction(1.6e-3), 0.3);
  EXPECT_DOUBLE_EQ(d.cumulative_mass_fraction(2.6e-3), 1.0);
  std::mt19937_64 rng(7);
  double below = 0.0, total = 0.0;
  for (int k = 0; k < 200000; ++k) {
    const double r = d.sample_radius(rng);
    ASSERT_GE(r, 0.4e-3);
    ASSERT_LE(r, 1.3e-3);
    total += r * r * r;
    if (2.0 * r < 1.6e-3)
      below += r * r * r;
  }
  // The mass fraction of 200,000 grains scatters by about 0.001 (one standard error).
  EXPECT_NEAR(below / total, 0.3, 0.005);
}

TEST(SizeDistribution, UniformRadiiFollowTheVolumeLaw) {
  const SizeDistribution d = SizeDistribution::uniform(0.4e-3, 1.3e-3);
  std::mt19937_64 rng(3);
  double below = 0.0, total = 0.0;
  for (int k = 0; k < 200000; ++k) {
    const double r = d.sample_radius(rng);
    total += r * r * r;
    if (r < 0.9e-3)
      below += r * r * r;
  }
  EXPECT_NEAR(below / total, d.cumulative_mass_fraction(1.8e-3), 0.005);
}

TEST(SizeDistribution, MeanGrainVolumeIsTheMeanOfTheDraws) {
  const SizeDistribution uniform = SizeDistribution::uniform(0.4e-3, 1.3e-3);
  const SizeDistribution table =
      SizeDistribution::table({{0.8e-3, 0.0}, {1.6e-3, 0.3}, {2.6e-3, 1.0}});
  for (const SizeDistribution* d : {&uniform, &table}) {
    std::mt19937_64 rng(11);
    double sum = 0.0;
    const int n = 200000;
    for (int k = 0; k < n; ++k) {
      const double r = d->sample_radius(rng);
      sum += 4.0 / 3.0 * M_PI * r * r * r;
    }
    // r^3 spreads by about 70 % of its mean: the mean of 200,000 draws by about 0.2 %.
    EXPECT_NEAR(sum / n / d->mean_grain_volume(), 1.0, 0.01) << d->is_table();
  }
}

TEST(RadiusExpansion, ExpectedGrainCountIsTheCountThePackingDraws) {
  RadiusExpansionParameters q;
  q.vessel.outer_radius = 0.01;
  q.vessel.height = 0.01;
  q.sizes = SizeDistribution::uniform(0.4e-3, 0.8e-3);
  q.target_porosity = 0.4;
  Simulation sim;
  sim.contact().contact_modulus = 1e8;
  q.expansion_stages = 1;
  q.steps_per_stage = 1;
  q.max_equilibrium_steps = 1;
  const PackingResult packed = pack_by_radius_expansion(sim, q);
  // About 2,000 grains: their count scatters by a few percent around the expectation.
  EXPECT_NEAR(static_cast<double>(packed.n_particles) / q.expected_particle_count(), 1.0, 0.05);
}

TEST(BoxSample, TheGridGrowsWithTheGrainsNotWithTheBox) {
  // 500 grains of 1 mm in a 1 m box: a grid of cells one diameter wide would hold 1e9 cells
  // (24 GB of empty lists); sized by the grains it holds about 500.
  rusage before{};
  getrusage(RUSAGE_SELF, &before);
  Simulation sim;
  BoxSampleRequest q;
  q.lower = {0, 0, 0};
  q.upper = {1, 1, 1};
  q.n_particles = 500;
  q.radius_min = 0.4e-3;
  q.radius_max = 0.5e-3;
  add_random_spheres_in_box(sim, q);
  rusage after{};
  getrusage(RUSAGE_SELF, &after);
  EXPECT_EQ(sim.particles().size(), 500u);
  EXPECT_LT(after.ru_maxrss - before.ru_maxrss, 50 * 1024) << "kB of peak memory added";
  double solid = 0.0;
  for (std::size_t i = 0; i < sim.particles().size(); ++i)
    solid += 4.0 / 3.0 * M_PI * std::pow(sim.particles().radius[i], 3);
  EXPECT_NEAR(solid / expected_solid_fraction(q), 1.0, 0.05) << "m^3 against the expectation";
}

TEST(BoxSample, ACountNoPackingHoldsOrNoMemoryHoldsIsRefusedAtOnce) {
  BoxSampleRequest q;
  q.upper = {9e-3, 9e-3, 9e-3};
  q.radius_min = 0.4e-3;
  q.radius_max = 0.5e-3;
  q.n_particles = 1000000;  // 530 times the box
  try {
    check_box_sample(q, "Sample/number of particles");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), "Sample/number of particles");
    EXPECT_NE(std::string(e.what()).find("random close packing"), std::string::npos) << e.what();
  }
  // Room enough, but 1e11 grains of 2 kB are 200 TB.
  q.upper = {100, 100, 100};
  q.n_particles = 100000000000ull;
  try {
    check_box_sample(q, "Sample/number of particles");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fits in memory"), std::string::npos) << e.what();
  }
  EXPECT_GT(estimated_dem_bytes(1e11), available_memory_bytes());
}

TEST(TimeStep, TheSmallestGrainAloneBoundsTheCriticalStepOfAnySample) {
  for (const ContactLaw law : {ContactLaw::linear, ContactLaw::hertz_mindlin}) {
    Simulation sim;
    sim.contact().law = law;
    sim.contact().contact_modulus = 5e8;
    sim.contact().young_modulus = 7e10;
    BoxSampleRequest q;
    q.upper = {6e-3, 6e-3, 6e-3};
    q.n_particles = 150;
    q.radius_min = 0.4e-3;
    q.radius_max = 0.5e-3;
    add_random_spheres_in_box(sim, q);
    add_box_walls(sim, q.lower, q.upper, 1e6, 0.0);
    sim.setup();
    const auto& radius = sim.particles().radius;
    const double smallest = *std::min_element(radius.begin(), radius.end());
    const double bound = single_grain_time_step(sim.contact(), smallest, q.density);
    EXPECT_LE(sim.critical_time_step(), bound * (1.0 + 1e-12));
    // Under the linear law contacts and walls add at most a few springs to a grain's own.
    if (law == ContactLaw::linear) {
      EXPECT_GT(sim.critical_time_step(), 0.2 * bound);
    }
    // The check takes the smallest radius the distribution allows, which no drawn grain undercuts.
    IntegrationParameters integration;
    integration.time_step = 1.01 * single_grain_time_step(sim.contact(), q.radius_min, q.density);
    EXPECT_THROW(check_time_step_for_grains(integration, sim.contact(), q.radius_min, q.density),
                 InputError);
    integration.time_step = 0.99 * single_grain_time_step(sim.contact(), q.radius_min, q.density);
    EXPECT_NO_THROW(
        check_time_step_for_grains(integration, sim.contact(), q.radius_min, q.density));
  }
}

TEST(SizeDistribution, BadTablesAreRefusedWithTheParameterNamed) {
  EXPECT_THROW(parse_size_table("Packing/size table", "0.8e-3:0, 1e-3"), InputError);
  EXPECT_THROW(parse_size_table("Packing/size table", "0.8e-3:0, x:1"), InputError);
  try {
    SizeDistribution::table({{1e-3, 0.0}, {0.9e-3, 1.0}}).check("Packing/");
    FAIL() << "decreasing diameters accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), "Packing/size table");
    EXPECT_NE(std::string(e.what()).find("increasing"), std::string::npos);
  }
  EXPECT_THROW(SizeDistribution::table({{1e-3, 0.0}, {2e-3, 0.9}}).check(), InputError);
  EXPECT_THROW(SizeDistribution::uniform(2e-3, 1e-3).check(), InputError);
}

/// A small cylinder of about 150 grains (soft contacts so that the time step is large).
RadiusExpansionParameters small_cylinder() {
  RadiusExpansionParameters q;
  q.vessel.shape = VesselShape::cylinder;
  q.vessel.outer_radius = 4.0e-3;
  q.vessel.height = 6.0e-3;
  q.sizes = SizeDistribution::uniform(0.5e-3, 0.8e-3);
  q.target_porosity = 0.42;
  q.expansion_stages = 5;
  q.steps_per_stage = 300;
  q.max_equilibrium_steps = 20000;
  return q;
}

/// The same grains in a 6 x 7 x 8 mm box.
RadiusExpansionParameters small_box() {
  RadiusExpansionParameters q = small_cylinder();
  q.vessel.shape = VesselShape::box;
  q.vessel.lower = {0, 0, 0};
  q.vessel.upper = {6e-3, 7e-3, 8e-3};
  return q;
}

void soft_contacts(Simulation& sim) {
  sim.contact().contact_modulus = 1.0e8;
  sim.contact().friction = 0.5;
}

TEST(RadiusExpansion, SameSeedSameSampleOtherSeedOtherSample) {
  RadiusExpansionParameters q = small_cylinder();
  q.max_equilibrium_steps = 500;
  Simulation a, b, c;
  for (Simulation* s : {&a, &b, &c})
    soft_contacts(*s);
  pack_by_radius_expansion(a, q);
  pack_by_radius_expansion(b, q);
  q.seed = 2;
  pack_by_radius_expansion(c, q);
  ASSERT_EQ(a.particles().size(), b.particles().size());
  for (std::size_t i = 0; i < a.particles().size(); ++i) {
    ASSERT_EQ(a.particles().x[i], b.particles().x[i]);
    ASSERT_EQ(a.particles().radius[i], b.particles().radius[i]);
  }
  EXPECT_NE(a.particles().x[0], c.particles().x[0]);
}

TEST(RadiusExpansion, CylinderReachesAReachablePorosityAndConsolidates) {
  Simulation sim;
  soft_contacts(sim);
  const RadiusExpansionParameters q = small_cylinder();
  const PackingResult r = pack_by_radius_expansion(sim, q);
  EXPECT_TRUE(r.target_reached) << r.message;
  EXPECT_NEAR(r.porosity, q.target_porosity, 0.005);
  EXPECT_LT(r.unbalanced_force_ratio, 0.01);
  const ParticleSystem& p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    ASSERT_LT(std::hypot(p.x[i], p.y[i]), q.vessel.outer_radius);
    ASSERT_GT(p.z[i], 0.0);
    ASSERT_LT(p.z[i], q.vessel.height);
  }
  // Unequal radial and axial stresses, servo to 1 % and unbalanced force below 1 %.
  const CylinderConsolidationResult c =
      consolidate_cylinder(sim, r.walls, 1.0e5, 2.0e5, 0.01, 0.01, 200000);
  ASSERT_TRUE(c.converged);
  EXPECT_NEAR(c.radial_stress, 1.0e5, 1.0e3);
  EXPECT_NEAR(c.axial_stress, 2.0e5, 2.0e3);
  EXPECT_LT(c.unbalanced_force_ratio, 0.01);
  EXPECT_GT(vessel_porosity(sim, r.walls), 0.3);
  std::printf(
      "cylinder: %zu grains, porosity %.4f (target %.2f) after %ld steps; consolidated in "
      "%ld steps to sigma_r %.5g, sigma_z %.5g Pa, porosity %.4f\n",
      r.n_particles, r.porosity, q.target_porosity, r.steps, c.steps, c.radial_stress,
      c.axial_stress, vessel_porosity(sim, r.walls));
}

TEST(RadiusExpansion, HollowCylinderKeepsTheHoleFree) {
  Simulation sim;
  soft_contacts(sim);
  RadiusExpansionParameters q = small_cylinder();
  q.vessel.shape = VesselShape::hollow_cylinder;
  q.vessel.inner_radius = 1.5e-3;
  q.vessel.outer_radius = 5.0e-3;
  const PackingResult r = pack_by_radius_expansion(sim, q);
  ASSERT_TRUE(r.walls.has_inner());
  const ParticleSystem& p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i)
    ASSERT_GT(std::hypot(p.x[i], p.y[i]), q.vessel.inner_radius);
  EXPECT_TRUE(r.target_reached) << r.message;
  const CylinderConsolidationResult c =
      consolidate_cylinder(sim, r.walls, 1.0e5, 1.0e5, 0.01, 0.01, 200000);
  EXPECT_TRUE(c.converged);
  EXPECT_NEAR(c.inner_stress, 1.0e5, 1.0e3);
}

TEST(RadiusExpansion, BoxReachesItsPorosityAndTakesThreeUnequalStresses) {
  Simulation sim;
  soft_contacts(sim);
  const RadiusExpansionParameters q = small_box();
  const PackingResult r = pack_by_radius_expansion(sim, q);
  EXPECT_TRUE(r.target_reached) << r.message;
  const ConsolidationResult c =
      consolidate_box(sim, r.walls.first, {1.0e5, 1.5e5, 2.0e5}, 0.01, 0.01, 200000);
  ASSERT_TRUE(c.converged);
  EXPECT_NEAR(c.wall_stress[0], 1.0e5, 1.0e3);
  EXPECT_NEAR(c.wall_stress[3], 1.5e5, 1.5e3);
  EXPECT_NEAR(c.wall_stress[5], 2.0e5, 2.0e3);
}

// Energy conservation with moving walls: the work of the servo walls equals the change of the
// kinetic and strain energy plus the friction, dashpot and local damping losses while a packed
// sample is consolidated (plane walls of a box; the radial servo of a cylinder). The wall work
// uses the integrator's mid-step rule, exact for a linear spring; what is left is the step in
// which a contact opens or closes, so the balance is asked to hold to 0.1 % (the wall work
// taken with the servo's lagged velocity alone misses by 0.6-1 % here).
void expect_energy_balance(Simulation& sim, const std::function<void()>& load) {
  sim.enable_energy(true);
  load();
  const EnergyBudget& e = sim.energy();
  std::printf(
      "boundary work %.4e J, strain %.4e J, kinetic %.3e J, friction %.4e J, damping "
      "%.4e J, balance error %.2e\n",
      e.external_work, e.strain - e.initial, e.kinetic, e.friction,
      e.local_damping + e.contact_damping, e.balance_error());
  EXPECT_GT(std::abs(e.external_work), 0.1 * e.strain) << "the walls did too little to test";
  EXPECT_LT(std::abs(e.balance_error()), 1e-3);
}

TEST(EnergyBudget, ServoWallsOfABoxDoTheWorkTheSampleStoresAndDissipates) {
  Simulation sim;
  soft_contacts(sim);
  const RadiusExpansionParameters q = small_box();
  const PackingResult r = pack_by_radius_expansion(sim, q);
  expect_energy_balance(sim, [&] {
    consolidate_box(sim, r.walls.first, {1.0e5, 1.5e5, 2.0e5}, 0.01, 0.01, 200000);
  });
}

TEST(EnergyBudget, RadialServoOfACylinderDoesTheWorkTheSampleStoresAndDissipates) {
  Simulation sim;
  soft_contacts(sim);
  const PackingResult r = pack_by_radius_expansion(sim, small_cylinder());
  expect_energy_balance(
      sim, [&] { consolidate_cylinder(sim, r.walls, 2.0e5, 1.0e5, 0.01, 0.01, 200000); });
}

TEST(RadiusExpansion, AnUnreachablePorosityIsReportedWithWhatWasReached) {
  Simulation sim;
  soft_contacts(sim);
  RadiusExpansionParameters q = small_cylinder();
  q.target_porosity = 0.15;  // denser than any random sphere packing
  const PackingResult r = pack_by_radius_expansion(sim, q);
  EXPECT_FALSE(r.target_reached);
  EXPECT_GT(r.porosity, q.target_porosity + 0.005);
  EXPECT_NE(r.message.find("not reached"), std::string::npos);
  std::printf("%s\n", r.message.c_str());
}

TEST(Drilling, RemovesExactlyTheGrainsInsideTheHoleAndTheirBonds) {
  Simulation sim;
  soft_contacts(sim);
  const PackingResult r = pack_by_radius_expansion(sim, small_cylinder());
  ASSERT_TRUE(r.target_reached);
  BondParameters bp;
  bp.degree_of_bonding = 1.0;
  bp.gap_tolerance = 1.0e-6;
  const double modulus = 1.0e9;
  const std::size_t n_bonds = bond_sample(sim, bp, modulus, 0.2, 5);
  ASSERT_GT(n_bonds, sim.particles().size());
  const BondSet& bonds = sim.bonds();
  const ParticleSystem& p = sim.particles();
  for (std::size_t b = 0; b < bonds.size(); ++b) {
    const double kn = modulus / (p.radius[bonds.i[b]] + p.radius[bonds.j[b]]);
    ASSERT_DOUBLE_EQ(bonds.properties[b].normal_stiffness, kn);
    ASSERT_DOUBLE_EQ(bonds.properties[b].shear_stiffness, 0.2 * kn);
  }
  const double hole = 1.5e-3;
  std::size_t expected = 0;
  double expected_mass = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (std::hypot(p.x[i], p.y[i]) < hole) {
      ++expected;
      expected_mass += p.mass[i];
    }
  ASSERT_GT(expected, 0u);
  const std::size_t intact_before = bonds.n_intact();
  const DrillResult d = drill_hole(sim, {0, 0, 0}, {0, 0, 1}, hole, 200);
  EXPECT_EQ(d.n_removed, expected);
  EXPECT_NEAR(d.removed_mass, expected_mass, 1e-12 * expected_mass);
  EXPECT_EQ(bonds.n_intact() + d.n_bonds_removed, intact_before - bonds.breaks.size());
  for (std::size_t b = 0; b < bonds.size(); ++b) {
    if (!bonds.broken[b]) {
      ASSERT_FALSE(p.is_removed(bonds.i[b]) || p.is_removed(bonds.j[b]));
    }
  }
  sim.step(200);
  for (std::size_t i = 0; i < p.size(); ++i)
    ASSERT_TRUE(std::isfinite(p.x[i]));
  EXPECT_THROW(drill_hole(sim, {0, 0, 0}, {0, 0, 1}, -1.0, 0), InputError);
}

}  // namespace
}  // namespace sandbridge::dem
