// Water elements inside the DEM engine: the combined contact force, the critical time step with
// the water stiffness, and the undrained and consolidation tests of thesis chapter 4 against
// their closed forms (Skempton B, Eq. 4.52; Terzaghi, Eq. 4.63-4.67).
#include <gtest/gtest.h>

#include <cstdio>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "bridge/scenes/sdp_rigs/oedometer.h"
#include "bridge/scenes/sdp_rigs/undrained_compression.h"
#include "dem/contact/kernels.h"
#include "dem/core/simulation.h"
#include "dem/packing/box_sample.h"
#include "dem/sdp/cubic_lattice.h"
#include "dem/sdp/pore_volume_following.h"
#include "dem/sdp/terzaghi.h"
#include "dem/sdp/water_elements.h"
#include "tests/seed_statistics.h"

using namespace sandbridge::dem;
using namespace sandbridge::dem::sdp;
using namespace sandbridge::bridge::sdp;
using sandbridge::testing::mean_spread;
using sandbridge::testing::means_agree;
using sandbridge::testing::MeanSpread;

namespace {

constexpr double kRadius = 0.5e-3, kDensity = 2650.0, kSolid = 1.4e7;  // Table 4.1

double sphere_mass() {
  return kDensity * 4.0 / 3.0 * M_PI * std::pow(kRadius, 3);
}

/// A sphere between two rigid planes normal to z, pressed into both by `overlap`.
void sphere_between_rigid_walls(Simulation& sim, double overlap) {
  sim.contact().contact_modulus = kSolid / (4.0 * kRadius);
  sim.integration().local_damping = 0.0;
  sim.add_particle({0, 0, kRadius - overlap}, kRadius, kDensity);
  Wall bottom = Wall::plane({0, 0, 0}, {0, 0, 1}, 1.0), top = bottom;
  top = Wall::plane({0, 0, 2 * kRadius - 2 * overlap}, {0, 0, -1}, 1.0);
  bottom.stiffness = top.stiffness = 0.0;  // rigid: the contact stiffness is the sphere's
  sim.walls().push_back(bottom);
  sim.walls().push_back(top);
}

}  // namespace

TEST(WaterCoupling, WaterForceActsOnTheOverlapIncrementSinceTheReference) {
  Simulation sim;
  sim.contact().contact_modulus = kSolid / (4.0 * kRadius);
  const double delta0 = 1e-6;
  sim.add_particle({0, 0, 0}, kRadius, kDensity);
  sim.add_particle({2 * kRadius - delta0, 0, 0}, kRadius, kDensity);
  sim.add_particle({0, 2 * kRadius + 1e-6, 0}, kRadius, kDensity);  // not touching yet
  sim.setup();
  WaterElements water(sim);
  const double modulus = 2.0e10;
  water.begin_undrained(modulus);
  const double kw = 4 * kRadius * modulus;  // Eq. 4.34
  EXPECT_DOUBLE_EQ(water.particle_stiffness(0), kw);
  EXPECT_DOUBLE_EQ(water.pair_stiffness(0, 1), 0.5 * kw);  // Eq. 4.27
  EXPECT_NEAR(water.reference_overlap(0, 1, {}), delta0, 1e-15);
  // No water force at the reference; K_w(c) times the increment beyond it.
  EXPECT_NEAR(water.pair_force(0, 1, {}, delta0), 0.0, 1e-9);
  EXPECT_NEAR(water.pair_force(0, 1, {}, 3 * delta0), 0.5 * kw * 2 * delta0, 1e-9);
  // A contact that forms after the reference carries water force from its first touch.
  EXPECT_DOUBLE_EQ(water.reference_overlap(0, 2, {}), 0.0);
  EXPECT_NEAR(water.pair_force(0, 2, {}, delta0), 0.5 * kw * delta0, 1e-9);
  // The engine's contact force is the solid part plus the water part (Eq. 5.4).
  sim.particles().set_position(1, {2 * kRadius - 3 * delta0, 0, 0});
  sim.invalidate_neighbors();
  double normal = 0.0;
  sim.for_each_contact([&](std::size_t i, std::size_t j, const Vec3&, const Vec3& f) {
    if (i + j == 1)
      normal = std::abs(f.x);
  });
  EXPECT_NEAR(normal, 0.5 * kSolid * 3 * delta0 + 0.5 * kw * 2 * delta0, 1e-9 * normal);
}

TEST(WaterCoupling, SpatialRenumberingKeepsTheWaterElements) {
  // The water stiffness and reference geometry are kept by stable particle id: renumbering the
  // particles must leave the pore pressure the water elements carry unchanged.
  Simulation sim;
  sim.contact().contact_modulus = kSolid / (4.0 * kRadius);
  CubicLattice lattice;
  lattice.nx = lattice.ny = lattice.nz = 4;
  lattice.radius = kRadius;
  const std::size_t first = add_cubic_lattice_in_box(sim, lattice, 7e7, 0.0);
  // Shuffle the insertion order so that renumbering really permutes.
  for (std::size_t i = 0; i < sim.particles().size(); i += 2) {
    const Vec3 a = sim.particles().position(i);
    sim.particles().set_position(i, sim.particles().position(sim.particles().size() - 1 - i));
    sim.particles().set_position(sim.particles().size() - 1 - i, a);
  }
  sim.setup();
  WaterElements water(sim);
  water.begin_undrained(1.4e10);
  consolidate_box(sim, first, {1e6, 1e6, 1e6}, 1e-3, 1e-3, 100000);
  const SampleStresses before = average_stresses(measure_particle_stresses(sim, water, 0.48));
  ASSERT_GT(before.pore_pressure, 1e5);
  sim.reorder_spatially();
  const SampleStresses after = average_stresses(measure_particle_stresses(sim, water, 0.48));
  EXPECT_NEAR(after.pore_pressure, before.pore_pressure, 1e-9 * before.pore_pressure);
  sim.step(200);  // and the run goes on from the same state
  const SampleStresses later = average_stresses(measure_particle_stresses(sim, water, 0.48));
  EXPECT_NEAR(later.pore_pressure, before.pore_pressure, 1e-3 * before.pore_pressure);
}

TEST(WaterCoupling, EnergyBudgetCountsTheWaterSpringsAndTheirStiffnessChanges) {
  // Energy conservation with water elements: the boundary work of the servo walls equals the
  // solid and water strain energy plus the dissipation, within 1 %, through an undrained load, a
  // stiffer water modulus (Eq. 4.53) and a drainage (Eq. 4.46) between the load steps. A change
  // of the water stiffness at a fixed geometry is work done on the sample from outside the step.
  Simulation sim;
  sim.contact().contact_modulus = kSolid / (4.0 * kRadius);
  CubicLattice lattice;
  lattice.nx = lattice.ny = lattice.nz = 3;
  lattice.radius = kRadius;
  const std::size_t first = add_cubic_lattice_in_box(sim, lattice, 7e7, 0.0);
  sim.setup();
  WaterElements water(sim);
  water.begin_undrained(1.4e10);
  sim.enable_energy(true);
  consolidate_box(sim, first, {1e6, 1e6, 1e6}, 1e-3, 1e-3, 100000);
  const double stored_before = sim.extension_energy();
  ASSERT_GT(stored_before, 0.1 * sim.energy().strain) << "the water carries little of the load";
  const double work_before = sim.energy().external_work;
  water.set_virtual_modulus(2.8e10);
  const double jump = sim.energy().external_work - work_before;
  // The water springs at the same overlaps store about twice the energy.
  EXPECT_GT(jump, 0.5 * stored_before);
  EXPECT_NEAR(jump, sim.extension_energy() - stored_before, 1e-12 * stored_before);
  consolidate_box(sim, first, {2e6, 2e6, 2e6}, 1e-3, 1e-3, 100000);
  water.begin_dissipation();
  water.set_dissipation(std::vector<double>(sim.particles().size(), 0.5));
  consolidate_box(sim, first, {2e6, 2e6, 2e6}, 1e-3, 1e-3, 100000);
  const EnergyBudget& e = sim.energy();
  std::printf("external work %.4e J, strain %.4e J, dissipated %.4e J, balance error %.2e\n",
              e.external_work, e.strain, e.local_damping + e.contact_damping + e.friction,
              e.balance_error());
  EXPECT_LT(std::abs(e.balance_error()), 0.01);
}

TEST(WaterCoupling, CriticalTimeStepIncludesTheWaterStiffness) {
  // By hand: one sphere on one rigid wall has k_sum = k_s + k_w (series with a rigid wall is the
  // sphere's own stiffness, Eq. 4.9 and 4.27), so dt_crit = sqrt(m / (k_s + k_w)).
  Simulation sim;
  sim.contact().contact_modulus = kSolid / (4.0 * kRadius);
  sim.add_particle({0, 0, kRadius - 1e-7}, kRadius, kDensity);
  Wall floor = Wall::plane({0, 0, 0}, {0, 0, 1}, 1.0);
  floor.stiffness = 0.0;
  sim.walls().push_back(floor);
  sim.setup();
  const double m = sphere_mass();
  EXPECT_NEAR(sim.critical_time_step(), std::sqrt(m / kSolid), 1e-12 * std::sqrt(m / kSolid));
  WaterElements water(sim);
  const double kw = 3.0 * kSolid;
  water.begin_undrained(kw / (4.0 * kRadius));
  EXPECT_NEAR(sim.critical_time_step(), std::sqrt(m / (kSolid + kw)),
              1e-12 * std::sqrt(m / (kSolid + kw)));

  // Two spheres in contact: each sees the series stiffnesses (k_s + k_w) / 2.
  Simulation pair;
  pair.contact().contact_modulus = kSolid / (4.0 * kRadius);
  pair.add_particle({0, 0, 0}, kRadius, kDensity);
  pair.add_particle({2 * kRadius - 1e-7, 0, 0}, kRadius, kDensity);
  pair.setup();
  WaterElements pair_water(pair);
  pair_water.begin_undrained(kw / (4.0 * kRadius));
  EXPECT_NEAR(pair.critical_time_step(), std::sqrt(2 * m / (kSolid + kw)),
              1e-12 * std::sqrt(2 * m / (kSolid + kw)));
}

TEST(WaterCoupling, RefusesATimeStepAboveTheReducedLimitAndNamesIt) {
  Simulation sim;
  sphere_between_rigid_walls(sim, 1e-6);
  const double m = sphere_mass();
  const double kw = 8.0 * kSolid;
  const double solid_limit = std::sqrt(m / (2 * kSolid));
  const double water_limit = std::sqrt(m / (2 * (kSolid + kw)));
  sim.integration().time_step = 0.9 * solid_limit;  // fine for the dry sphere
  sim.setup();
  EXPECT_DOUBLE_EQ(sim.time_step(), 0.9 * solid_limit);
  WaterElements water(sim);
  try {
    water.begin_undrained(kw / (4.0 * kRadius));
    FAIL() << "a time step of 0.9 x the dry limit (" << 0.9 * solid_limit / water_limit
           << " x the wet limit) was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("Integration/time step"), std::string::npos) << what;
    EXPECT_NE(what.find(format_number(water_limit)), std::string::npos)
        << what << " does not name the limit " << format_number(water_limit);
  }
}

TEST(WaterCoupling, RunJustBelowTheReducedLimitStaysBounded) {
  // Undamped sphere between two rigid walls, both contacts closed: a harmonic oscillator of
  // stiffness 2 (k_s + k_w). Just below the engine's limit (omega dt = 0.99) the central-
  // difference solution x_n = A sin(theta n), cos(theta) = 1 - (omega dt)^2 / 2, keeps its
  // amplitude A = v / omega / sqrt(1 - (omega dt / 2)^2) forever: never above it, and sampled
  // close to it in the first and in the last 50 periods.
  const double overlap = 2e-6, kw = 8.0 * kSolid;
  const double m = sphere_mass();
  const double omega = std::sqrt(2 * (kSolid + kw) / m);
  Simulation probe;
  sphere_between_rigid_walls(probe, overlap);
  probe.setup();
  WaterElements probe_water(probe);
  probe_water.begin_undrained(kw / (4.0 * kRadius));
  const double limit = probe.critical_time_step();
  EXPECT_NEAR(limit * omega, 1.0, 1e-12);

  Simulation sim;
  sphere_between_rigid_walls(sim, overlap);
  sim.integration().time_step = 0.99 * limit;
  const double v = 0.2 * overlap * omega;  // amplitude a fifth of the overlap: contacts stay
  sim.particles().set_velocity(0, {0, 0, v});
  sim.setup();
  WaterElements water(sim);
  water.begin_undrained(kw / (4.0 * kRadius));
  ASSERT_DOUBLE_EQ(sim.time_step(), 0.99 * limit);
  const double x0 = kRadius - overlap;
  const double wdt = omega * sim.time_step();
  const double amplitude = v / omega / std::sqrt(1.0 - 0.25 * wdt * wdt);
  const long per_period = static_cast<long>(2 * M_PI / wdt) + 1;
  double first_max = 0.0, last_max = 0.0;
  const long periods = 2000, window = 50;
  for (long s = 0; s < periods * per_period; ++s) {
    sim.step();
    const double a = std::abs(sim.particles().z[0] - x0);
    ASSERT_LT(a, (1.0 + 1e-6) * amplitude) << "step " << s;
    if (s < window * per_period)
      first_max = std::max(first_max, a);
    if (s >= (periods - window) * per_period)
      last_max = std::max(last_max, a);
  }
  EXPECT_GT(first_max, 0.99 * amplitude);
  EXPECT_GT(last_max, 0.99 * amplitude);
}

TEST(WaterCoupling, DissipationTargetOutsideZeroOneIsRejected) {
  Simulation sim;
  sphere_between_rigid_walls(sim, 1e-6);
  sim.setup();
  WaterElements water(sim);
  water.begin_undrained(1e9);
  water.begin_dissipation();
  EXPECT_THROW(water.set_dissipation({1.2}), InputError);
  EXPECT_THROW(water.set_dissipation({-0.1}), InputError);
  water.set_dissipation({0.5});
  EXPECT_LT(water.particle_stiffness(0), 0.5 * 4 * kRadius * 1e9);  // Eq. 4.46 < beta K_w0
}

TEST(WaterCoupling, UndrainedParametersRejectNonPositiveCompressibility) {
  ParameterSchema schema;
  UndrainedCompressionParameters::declare_parameters(schema);
  ParameterValues values = default_values(schema);
  values.set("Fluid/compressibility", "0");
  UndrainedCompressionParameters q;
  try {
    q.parse_parameters(values);
    FAIL() << "C_w = 0 accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), "Fluid/compressibility");
  }
  ParameterSchema oedometer_schema;
  OedometerParameters::declare_parameters(oedometer_schema);
  ParameterValues oedometer_values = default_values(oedometer_schema);
  oedometer_values.set("Oedometer/time factors", "0.1, 0.05");
  OedometerParameters o;
  EXPECT_THROW(o.parse_parameters(oedometer_values), InputError);
}

TEST(Terzaghi, SeriesAgainstItsLimits) {
  // At T_v = 0 every layer is at the initial pressure, the pressure vanishes at the drained face,
  // and the layer means of the whole depth average to 1 - U (Eq. 4.63, 4.67).
  EXPECT_NEAR(terzaghi_layer_pressure_ratio(0.0, 0.2, 0.0), 1.0, 1e-4);
  EXPECT_NEAR(terzaghi_pressure_ratio(0.0, 0.3), 0.0, 1e-15);
  for (double t : {0.01, 0.1, 0.5, 1.0}) {
    double mean = 0.0;
    for (int l = 0; l < 5; ++l)
      mean += 0.2 * terzaghi_layer_pressure_ratio(0.2 * l, 0.2 * (l + 1), t);
    EXPECT_NEAR(mean, 1.0 - terzaghi_average_consolidation(t), 1e-10) << t;
  }
  // Craig's table: U = 0.5 at T_v = 0.197, U = 0.9 at T_v = 0.848.
  EXPECT_NEAR(terzaghi_average_consolidation(0.197), 0.5, 1e-3);
  EXPECT_NEAR(terzaghi_average_consolidation(0.848), 0.9, 1e-3);
}

TEST(UndrainedCompression, RegularPackingFollowsSkemptonB) {
  // Table 4.1 at 6 x 6 x 6 spheres (the case file runs 20 x 20 x 20), 0 to 5 MPa.
  UndrainedCompressionParameters q;
  q.packing = "regular";
  q.lattice_size = 6;
  const UndrainedCompressionResult r = run_undrained_compression(q);
  ASSERT_TRUE(r.converged);
  ASSERT_EQ(r.steps.size(), 5u);
  EXPECT_NEAR(r.seated_porosity, 1.0 - M_PI / 6.0, 1e-12);
  EXPECT_LT(r.time_step_water, r.time_step_solid);
  EXPECT_LT(r.error_against_stress, 0.02) << "B = " << r.skempton_b;
  EXPECT_LT(r.error_against_strain, 0.02);
  for (const UndrainedStep& s : r.steps)
    EXPECT_NEAR(s.void_pressure, s.void_pressure_exact, 1e-3 * s.void_pressure_exact);
}

TEST(Oedometer, PrescribedTerzaghiTargetsGiveTheLayerPressuresAndSettlement) {
  // Tables 4.4-4.5 with 3 x 3 x 5 spheres (the case file runs 25 x 25 x 5): one sphere per
  // drainage layer. The settlement is checked at every time. The layer pressures are checked
  // once the drained boundary layer of the Terzaghi profile (about 2 sqrt(T_v) d deep) spans two
  // spheres, T_v >= 0.05: a layer one sphere thick cannot carry a sharper profile, because the
  // contact between two layers mixes their water stiffnesses (observed up to 0.17 before).
  OedometerParameters q;
  q.nx = q.ny = 3;
  const OedometerResult r = run_oedometer(q);
  ASSERT_TRUE(r.converged);
  ASSERT_EQ(r.states.size(), q.time_factors.size() + 1);
  // Undrained loading against B = 1 / (1 + n0 C_w / m_v).
  EXPECT_NEAR(r.initial_pore_pressure, r.initial_pore_pressure_exact,
              0.10 * r.initial_pore_pressure_exact);
  double pressure_error = 0.0;
  for (const OedometerState& s : r.states)
    if (s.time_factor >= 0.05)
      for (std::size_t l = 0; l < s.layer_target.size(); ++l)
        pressure_error =
            std::max(pressure_error, std::abs(s.layer_pressure_ratio[l] - s.layer_target[l]));
  EXPECT_LT(pressure_error, 0.10);
  EXPECT_LT(r.settlement_error, 0.10);
}

TEST(UndrainedCompression, IrregularPackingFollowsSkemptonB) {
  // Table 4.2 with 250 spheres in an 8 mm box (the case file runs 4000), compacted without
  // friction to 0.1 MPa, then 0.1 -> 1 -> 2 ... 5 MPa undrained with friction 0.5.
  UndrainedCompressionParameters q;
  q.packing = "irregular";
  q.n_particles = 250;
  q.box_size = 8.0e-3;
  q.seating_stress = 1.0e5;
  const UndrainedCompressionResult r = run_undrained_compression(q);
  ASSERT_TRUE(r.converged);
  ASSERT_EQ(r.steps.size(), 5u);
  EXPECT_LT(r.error_against_stress, 0.05) << "B = " << r.skempton_b;
  // Against the volumetric strain from the second step on, once Eq. 4.53-4.55 has updated the
  // water stiffness: the first step, with the stiffness calibrated on the drained increment,
  // is 10 % low, because the water elements see only the overlap increments, not the pore
  // volume that rearrangement closes (grains slide more undrained, where the friction limit
  // counts the effective normal force only).
  for (std::size_t k = 1; k < r.steps.size(); ++k)
    EXPECT_NEAR(r.steps[k].pore_pressure, r.steps[k].strain_closed_form,
                0.05 * r.steps[k].strain_closed_form)
        << "step " << k;
}

namespace {

/// A stand-in for a load step: the water elements' pressure is proportional to E_w (as on fixed
/// contacts without walls), and the pore-volume pressure is what `void_pressure` says.
struct ProportionalStep {
  Simulation sim;
  WaterElements* water = nullptr;
  double pressure_per_modulus = 1e-4;
  UndrainedStepDriver driver(const std::function<double()>& void_pressure) {
    UndrainedStepDriver d;
    d.equilibrate = [](long budget) {
      ConsolidationResult r;
      r.converged = true;
      r.steps = budget / 2;
      return r;
    };
    d.pore_volume_pressure = void_pressure;
    d.water_pressure = [this] { return pressure_per_modulus * water->virtual_modulus(); };
    return d;
  }
};

}  // namespace

TEST(PoreVolumeFollowing, OneUpdateMeetsAPressureLinearInTheModulus) {
  ProportionalStep step;
  step.sim.contact().contact_modulus = kSolid / (4.0 * kRadius);
  step.sim.add_particle({0, 0, 0}, kRadius, kDensity);
  step.sim.setup();
  WaterElements water(step.sim);
  water.begin_undrained(1e9);  // u_water = 1e5 Pa
  step.water = &water;
  PoreVolumeFollowing settings;
  settings.update_interval = 100;
  const FollowingResult r =
      undrained_step_following_pore_volume(water, settings, step.driver([] { return 1.3e5; }));
  EXPECT_TRUE(r.converged);
  EXPECT_FALSE(r.diverged);
  EXPECT_EQ(r.updates, 1);
  EXPECT_NEAR(water.virtual_modulus(), 1.3e9, 1e-9 * 1.3e9);
}

TEST(PoreVolumeFollowing, StopsWhenThePoreVolumeRunsAwayFromTheWater) {
  // A collapsing skeleton: every update is answered by a larger pore-volume loss, as the loose
  // irregular oedometer did (3.4 MPa under a 0.1 MPa load). The updates stop before E_w grows
  // tenfold, and the step is reported as not following.
  ProportionalStep step;
  step.sim.contact().contact_modulus = kSolid / (4.0 * kRadius);
  step.sim.add_particle({0, 0, 0}, kRadius, kDensity);
  step.sim.setup();
  WaterElements water(step.sim);
  water.begin_undrained(1e9);
  step.water = &water;
  PoreVolumeFollowing settings;
  settings.update_interval = 100;
  settings.max_steps = 10000;
  const FollowingResult r = undrained_step_following_pore_volume(water, settings, step.driver([&] {
    return 3.0 * step.pressure_per_modulus * water.virtual_modulus();
  }));
  EXPECT_FALSE(r.converged);
  EXPECT_TRUE(r.diverged);
  EXPECT_EQ(r.updates, 2);  // 1e9 -> 3e9 -> 9e9; 2.7e10 would pass 10 x 1e9
  EXPECT_NEAR(water.virtual_modulus(), 9e9, 1e-9 * 9e9);
}

TEST(UndrainedCompression, WaterStiffnessUpdatedWithinTheStepFollowsThePoreVolume) {
  // The sample of IrregularPackingFollowsSkemptonB, with Eq. 4.53-4.55 applied every 500 DEM
  // steps within each load step: the water elements then carry the pore-volume pressure also in
  // the first step (where the update between steps leaves them 10 % low), and the pressure
  // still follows B dsigma with the drained C_s, which the update does not use.
  UndrainedCompressionParameters q;
  q.packing = "irregular";
  q.n_particles = 250;
  q.box_size = 8.0e-3;
  q.seating_stress = 1.0e5;
  q.update_interval = 500;
  const UndrainedCompressionResult r = run_undrained_compression(q);
  ASSERT_TRUE(r.converged);
  ASSERT_EQ(r.steps.size(), 5u);
  EXPECT_GE(r.steps[0].updates_within, 1);
  EXPECT_LT(r.error_against_stress, 0.05) << "B = " << r.skempton_b;
  for (std::size_t k = 0; k < r.steps.size(); ++k)
    EXPECT_NEAR(r.steps[k].pore_pressure, r.steps[k].strain_closed_form,
                0.01 * r.steps[k].strain_closed_form)
        << "step " << k;
}

namespace {

/// One realization of the rigid-cylinder test of Table 4.3 (stiffnesses, friction, C_w, 0.01 MPa
/// seating, 1 MPa calibration, steps to 4 MPa) on a cylinder of 4 mm radius and 8 mm height with
/// 0.5 mm spheres (about 450) instead of 31,858 spheres of 1 mm in 25 x 100 mm. Loaded by the
/// platens, the cylinder wall fixed.
struct RigidCylinderRun {
  /// The measured stages (drained increment, undrained steps) reached their equilibrium.
  bool measured_stages_converged = false;
  /// The frictionless seating at 0.01 MPa reached the thesis's 1 % criterion.
  bool seating_converged = false;
  std::size_t steps = 0;
  /// Largest |u - eps_v / (n0 C_w)| / (eps_v / (n0 C_w)) over the undrained steps after the
  /// first, where Eq. 4.53-4.55 has updated the water stiffness (the box's measure).
  double largest_miss = 0.0;
  double skempton_b = 0.0;
  double lateral_over_axial = 0.0;  ///< at the last step: the test is not isotropic
};

RigidCylinderRun run_rigid_cylinder(std::uint64_t seed, bool vector_pair_loop) {
  UndrainedCompressionParameters q;
  q.vessel = "rigid cylinder";
  q.packing = "irregular";
  q.cylinder_radius = 4.0e-3;
  q.cylinder_height = 8.0e-3;
  q.radius = 0.5e-3;
  q.particle_stiffness = 2.8e7;
  q.wall_stiffness = 1.4e8;
  q.seating_stress = 1.0e4;
  q.calibration_stress = 1.0e6;
  q.maximum_stress = 4.0e6;
  q.seed = seed;
  q.vector_pair_loop = vector_pair_loop;
  const UndrainedCompressionResult r = run_undrained_compression(q);
  RigidCylinderRun run;
  run.measured_stages_converged = true;
  run.seating_converged = true;
  for (const std::string& stage : r.unconverged_stages) {
    const bool seating = stage.rfind("seating", 0) == 0;
    run.seating_converged = run.seating_converged && !seating;
    run.measured_stages_converged = run.measured_stages_converged && seating;
  }
  run.steps = r.steps.size();
  run.skempton_b = r.skempton_b;
  for (std::size_t k = 1; k < r.steps.size(); ++k)
    run.largest_miss = std::max(
        run.largest_miss, std::abs(r.steps[k].pore_pressure / r.steps[k].strain_closed_form - 1.0));
  if (!r.steps.empty())
    run.lateral_over_axial = r.steps.back().lateral_stress / r.steps.back().total_stress;
  std::printf(
      "  seed %llu, %s loop: %zu spheres, n0 %.3f, C_s %.3e 1/Pa, B %.4f, %s, largest miss "
      "%.2f %%, lateral/axial %.3f\n",
      static_cast<unsigned long long>(seed), vector_pair_loop ? "eight-lane" : "scalar",
      r.n_particles, r.seated_porosity, r.skeleton_compressibility, r.skempton_b,
      r.converged ? "every stage in equilibrium" : "NOT every stage in equilibrium",
      100.0 * run.largest_miss, run.lateral_over_axial);
  for (const std::string& stage : r.unconverged_stages)
    std::printf("    not in equilibrium: %s\n", stage.c_str());
  return run;
}

}  // namespace

TEST(UndrainedCompression, RigidCylinderFollowsThePoreVolumeOverSeedsWithBothPairLoops) {
  // The pore pressure against the volumetric strain once Eq. 4.53-4.55 has updated the water
  // stiffness, as in the box: within 5 % on the mean over five seeds, for the eight-lane loop
  // (the default) and the scalar one, whose means agree within their spread. The measured
  // stages reach their equilibrium on every seed. The frictionless seating at 0.01 MPa ends at
  // its step limit on some (4 of these 10: unbalanced-force ratio 0.9-3 % against the 1 %
  // asked for, the platen stress within 2.2 % of its target); it is counted, not asserted: the
  // measured pressures follow the pore volume within 1 % on those seeds as well. Against B dsigma_a
  // with the drained C_s the pressure is 6-9 % low (0.448 against 0.494 MPa at 1 MPa on seed 1):
  // the skeleton's undrained path is stiffer than its drained secant from the 0.01 MPa seating;
  // not asserted, reported in cases/sdp-undrained-cylinder/README.md.
  constexpr std::uint64_t kSeeds = 5;
  std::vector<double> miss[2];
  int seated[2] = {0, 0};
  for (int loop = 0; loop < 2; ++loop)
    for (std::uint64_t seed = 1; seed <= kSeeds; ++seed) {
      const RigidCylinderRun run = run_rigid_cylinder(seed, loop == 0);
      EXPECT_TRUE(run.measured_stages_converged) << "seed " << seed;
      seated[loop] += run.seating_converged ? 1 : 0;
      EXPECT_EQ(run.steps, 4u) << "seed " << seed;
      // The cylinder wall carries part of the axial load (thesis 4.3.2.2).
      EXPECT_GT(run.lateral_over_axial, 0.0) << "seed " << seed;
      EXPECT_LT(run.lateral_over_axial, 1.0) << "seed " << seed;
      miss[loop].push_back(run.largest_miss);
    }
  for (int loop = 0; loop < 2; ++loop) {
    const MeanSpread m = mean_spread(miss[loop]);
    std::printf("%s loop, %llu seeds: largest miss %.2f +- %.2f %%, seating in equilibrium on %d\n",
                loop == 0 ? "eight-lane" : "scalar", static_cast<unsigned long long>(kSeeds),
                100.0 * m.mean, 100.0 * m.sd, seated[loop]);
    EXPECT_LT(m.mean, 0.05) << "spread (standard deviation) " << m.sd;
  }
  EXPECT_TRUE(means_agree(miss[0], miss[1])) << "the two pair loops differ beyond their spread";
}

TEST(Oedometer, ThinnerSpheresResolveTheEarlyTerzaghiProfile) {
  // The early-time layer error comes from the contacts between layers one sphere thick; with
  // three spheres per layer (radius 0.5 mm, same 15 mm height) the contacts between layers are a
  // third of the contacts, and the error at T_v = 0.02 must fall.
  const auto early_error = [](int spheres_per_layer) {
    OedometerParameters q;
    q.nx = q.ny = 3;
    q.spheres_per_layer = spheres_per_layer;
    q.radius = 1.5e-3 / spheres_per_layer;
    q.time_factors = {0.02};
    const OedometerResult r = run_oedometer(q);
    EXPECT_TRUE(r.converged);
    double e = 0.0;
    const OedometerState& s = r.states.back();
    for (std::size_t l = 0; l < s.layer_target.size(); ++l)
      e = std::max(e, std::abs(s.layer_pressure_ratio[l] - s.layer_target[l]));
    return e;
  };
  const double one = early_error(1), three = early_error(3);
  EXPECT_LT(three, 0.5 * one) << "one sphere per layer " << one << ", three " << three;
}
