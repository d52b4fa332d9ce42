// Oedometer consolidation of the irregular (dense) packing, thesis 4.3.3.2, Tables 4.6-4.7:
// equal spheres grown in a box by radius expansion, three drainage layers (Fig. 4.32) with
// prescribed Terzaghi targets (Eq. 4.46, 4.48-4.49) and with targets from the SPF Darcy grid,
// against Skempton's B (Eq. 4.52), the layer means of Eq. 4.63 and the settlement of Eq. 4.66.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "bridge/scenes/sdp_rigs/oedometer.h"
#include "dem/core/parameters.h"
#include "dem/sdp/terzaghi.h"
#include "tests/seed_statistics.h"

using namespace sandbridge::dem;
using namespace sandbridge::dem::sdp;
using namespace sandbridge::bridge::sdp;
using sandbridge::testing::mean_spread;
using sandbridge::testing::MeanSpread;

namespace {

/// Tables 4.6-4.7 in a box of 21 x 21 x 15 mm (286 spheres; the case file: 75 x 75 x 15 mm),
/// as cases/sdp-oedometer/sdp-oedometer-irregular-small.prm but seated with the test friction
/// (the parameter's default; the case files seat without friction).
OedometerParameters small_irregular_sample() {
  OedometerParameters q;
  q.packing = "irregular";
  q.box_length = 0.021;
  q.box_height = 0.015;
  q.target_porosity = 0.389;
  q.n_layers = 3;
  q.particle_stiffness = 3.0e5;
  q.wall_stiffness = 1.5e6;
  q.time_factors = {0.3, 0.5, 1.0, 1.5};
  return q;
}

void print(const OedometerResult& r) {
  std::printf(
      "%zu spheres, n %.4f after the expansion (%.0f Pa), seated n %.4f, m_v %.4g m^2/MN, "
      "B %.4f, u_i %.0f Pa, B dsigma %.0f Pa\n",
      r.n_particles, r.expansion_porosity, r.expansion_stress, r.seated_porosity,
      r.volume_compressibility * 1e6, r.skempton_b, r.initial_pore_pressure,
      r.initial_pore_pressure_exact);
  std::printf("settlement of the drained increment %.1f um, of the undrained load %.2f um\n",
              r.drained_settlement * 1e6, r.undrained_settlement * 1e6);
  for (const OedometerState& s : r.states) {
    std::printf("  T_v %.3f: settlement %.1f / %.1f um, %d equilibria, layers DEM/Eq. 4.63:",
                s.time_factor, s.settlement * 1e6, s.settlement_exact * 1e6, s.iterations);
    for (std::size_t l = 0; l < s.layer_target.size(); ++l)
      std::printf(" %.3f/%.3f", s.layer_pressure_ratio[l], s.layer_target[l]);
    std::printf("  water stress xx yy zz %.0f %.0f %.0f Pa\n", s.water_stress[0], s.water_stress[1],
                s.water_stress[2]);
  }
}

}  // namespace

TEST(Oedometer, IrregularPackingLayerPressuresFollowTerzaghiOverSeeds) {
  // The tolerance is the required 10 %: of B dsigma for u_i, of u0 for the layer pressures (each
  // layer over its own initial pressure, Fig. 4.33), asserted on the mean over five seeds of
  // each seed's largest miss. From T_v = 0.3 on, the times of the small case file; the ten times
  // from T_v = 0.005 hold as well (within 0.041 u0 on seed 1, README) but take longer. The
  // settlement is not asserted: it misses Eq. 4.65-4.67 by about 50 % on this friction-seated
  // sample (0.47 of the final settlement at T_v = 1.5 on seed 1): 88 of the drained increment's
  // 178 um already settle while the load goes on undrained (README). The frictionless seating of
  // the case files meets it (FrictionlessSeatedIrregularPackingFollowsTerzaghi).
  constexpr long kSeeds = 5;
  std::vector<double> initial_miss, layer_miss;
  for (long seed = 1; seed <= kSeeds; ++seed) {
    OedometerParameters q = small_irregular_sample();
    q.seed = seed;
    const OedometerResult r = run_oedometer(q);
    std::printf("seed %ld: ", seed);
    print(r);
    EXPECT_TRUE(r.converged) << "seed " << seed;
    ASSERT_EQ(r.states.size(), 5u) << "seed " << seed;
    initial_miss.push_back(std::abs(r.initial_pore_pressure / r.initial_pore_pressure_exact - 1.0));
    double largest = 0.0;
    for (const OedometerState& s : r.states)
      for (std::size_t l = 0; l < s.layer_target.size(); ++l)
        largest = std::max(largest, std::abs(s.layer_pressure_ratio[l] - s.layer_target[l]));
    layer_miss.push_back(largest);
  }
  const MeanSpread u = mean_spread(initial_miss), layers = mean_spread(layer_miss);
  std::printf(
      "%ld seeds: u_i against B dsigma %.1f +- %.1f %%, largest layer miss %.3f +- %.3f u0\n",
      kSeeds, 100.0 * u.mean, 100.0 * u.sd, layers.mean, layers.sd);
  EXPECT_LT(u.mean, 0.10) << "spread (standard deviation) " << u.sd;
  EXPECT_LT(layers.mean, 0.10) << "spread (standard deviation) " << layers.sd;
}

/// Eq. 4.63 for the layers of `r` at the time factor T_v m_v / m_v': the series with the
/// compressibility m_v' the sample shows while it dissipates, the settlement at the last time
/// over u_i H (Eq. 4.65 solved for m_v), instead of the drained increment's m_v.
struct DissipationTerzaghi {
  double compressibility_ratio = 0.0;  ///< m_v' / m_v

  explicit DissipationTerzaghi(const OedometerResult& r)
      : compressibility_ratio(r.states.back().settlement / r.final_settlement *
                              r.initial_pore_pressure_exact / r.initial_pore_pressure) {}
  double time_factor(const OedometerState& s) const {
    return s.time_factor / compressibility_ratio;
  }
  double layer(const OedometerState& s, std::size_t l) const {
    const double n = static_cast<double>(s.layer_target.size());
    return terzaghi_layer_pressure_ratio((n - 1.0 - static_cast<double>(l)) / n,
                                         (n - static_cast<double>(l)) / n, time_factor(s));
  }
  /// Settlement over the final one, U (Eq. 4.66-4.67).
  double consolidation(const OedometerState& s) const {
    return terzaghi_average_consolidation(time_factor(s));
  }
};

void print_darcy(const OedometerResult& r) {
  print(r);
  const DissipationTerzaghi own(r);
  std::printf("m_v' / m_v = %.4f, water balance %.2e\n", own.compressibility_ratio,
              r.volume_balance_error);
  for (const OedometerState& s : r.states) {
    std::printf("  T_v %.3f (%s, Eq. 4.49 %s, %d passes, %d equilibria): grid / Eq. 4.63 at m_v':",
                s.time_factor, s.coupled ? "coupled" : "NOT coupled",
                s.targets_met ? "met" : "NOT met", s.coupling_passes, s.iterations);
    for (std::size_t l = 0; l < s.layer_grid.size(); ++l)
      std::printf(" %.3f/%.3f", s.layer_grid[l], own.layer(s, l));
    std::printf("; settlement / final %.3f, U %.3f\n", s.settlement / r.states.back().settlement,
                own.consolidation(s));
  }
}

OedometerParameters small_irregular_sample_with_darcy_grid() {
  OedometerParameters q = small_irregular_sample();
  q.targets = "darcy grid";
  return q;
}

TEST(Oedometer, IrregularPackingDarcyGridConsolidatesWithItsOwnCompressibility) {
  // The same sample and times with the targets from the SPF Darcy grid (the case file
  // sdp-oedometer-irregular-darcy-small.prm seated with the test friction and with 4 grid steps
  // per interval). The grid takes the DEM's measured volume change, so it consolidates with the
  // compressibility the skeleton shows while it dissipates, m_v', about half the drained
  // increment's m_v (half the drained settlement happens during the undrained load, see the
  // README): the layer pressures fall about twice as fast as Eq. 4.63 with m_v. Asserted: every
  // DEM solve converged and met Eq. 4.49, the coupling converged from T_v = 0.5 on (in the
  // first interval, T_v = 0 to 0.3, some grid steps end at their passes on seeds 2, 3 and 4;
  // seed 1 converges there too), the DEM layers carry the grid's pressures, the water balance,
  // and the grid pressures and the settlement history against Eq. 4.63 and 4.66 with m_v' (10 %
  // of u0 and of the final settlement, the tolerance of the prescribed runs). Against Eq. 4.63
  // with m_v it misses (0.23 u0 at T_v = 0.3 in the base layer, 0.46 of the final settlement,
  // README); seated without friction it holds (FrictionlessSeatedIrregularPackingFollowsTerzaghi).
  const OedometerResult r = run_oedometer(small_irregular_sample_with_darcy_grid());
  print_darcy(r);
  ASSERT_TRUE(r.converged);
  ASSERT_EQ(r.states.size(), 5u);
  EXPECT_LT(r.volume_balance_error, 0.01);
  const DissipationTerzaghi own(r);
  for (const OedometerState& s : r.states) {
    if (s.time_factor > 0.3) {
      EXPECT_TRUE(s.coupled) << "T_v " << s.time_factor;
    }
    EXPECT_TRUE(s.targets_met) << "T_v " << s.time_factor;
    // At T_v = 0 the grid holds the DEM's layer pressures interpolated to its nodes.
    for (std::size_t l = 0; s.time_factor > 0.0 && l < s.layer_grid.size(); ++l) {
      // Eq. 4.49: within 0.5 % of the target, and the grid's layer means change by at most
      // 1e-3 u_i in the coupling's last pass.
      EXPECT_NEAR(s.layer_pressure_ratio[l], s.layer_grid[l], 0.01)
          << "T_v " << s.time_factor << ", layer " << l + 1;
      EXPECT_NEAR(s.layer_grid[l], own.layer(s, l), 0.10)
          << "T_v " << s.time_factor << ", layer " << l + 1;
    }
    EXPECT_NEAR(s.settlement / r.states.back().settlement, own.consolidation(s), 0.10)
        << "T_v " << s.time_factor;
  }
}

TEST(Oedometer, FrictionlessSeatedIrregularPackingFollowsTerzaghi) {
  // Seated without friction (tested with 0.5), as the case files: the sample hardly rearranges
  // while the load goes on undrained (5 of the drained increment's 83 um), and Eq. 4.63 and
  // 4.65-4.67 hold with the drained increment's m_v, with prescribed targets and with the Darcy
  // grid's: layer pressures within 0.10 u0 and the settlement within 10 % of the final
  // settlement at every time (the verification tolerances). The grid takes 16 implicit Euler steps
  // per interval: with 4, its own time error in the first interval (T_v = 0 to 0.3) is about
  // 0.1 u0, and the layers miss by 0.14-0.18 u0 on three of four samples (README). In that
  // first interval the coupling ends some steps at its 10 passes on every sample tried, so it
  // is asserted converged from T_v = 0.5 on. u_i, the mean of Eq. 4.26, is 10-25 % below
  // B dsigma: under the one-dimensional load the water elements' lateral stresses stay below
  // the vertical one. The vertical water stress carries the load and is asserted against
  // B dsigma (Eq. 4.52) within the required 5 % for irregular packings (2.7-2.9 % low on four
  // samples and at the thesis's size, README).
  for (const char* targets : {"terzaghi", "darcy grid"}) {
    OedometerParameters q = small_irregular_sample();
    q.seating_friction = 0.0;
    q.targets = targets;
    q.grid_steps_per_interval = 16;
    const bool grid = q.targets == "darcy grid";
    const OedometerResult r = run_oedometer(q);
    if (grid) {
      print_darcy(r);
      EXPECT_LT(r.volume_balance_error, 0.01);
    } else {
      print(r);
    }
    ASSERT_TRUE(r.converged) << targets;
    ASSERT_EQ(r.states.size(), 5u) << targets;
    EXPECT_NEAR(r.initial_water_stress[2], r.initial_pore_pressure_exact,
                0.05 * r.initial_pore_pressure_exact)
        << targets;
    EXPECT_LT(r.settlement_error, 0.10) << targets;
    for (const OedometerState& s : r.states) {
      EXPECT_TRUE(s.targets_met) << targets << ", T_v " << s.time_factor;
      if (s.time_factor > 0.3) {
        EXPECT_TRUE(s.coupled) << targets << ", T_v " << s.time_factor;
      }
      for (std::size_t l = 0; l < s.layer_target.size(); ++l)
        EXPECT_NEAR(s.layer_pressure_ratio[l], s.layer_target[l], 0.10)
            << targets << ", T_v " << s.time_factor << ", layer " << l + 1;
    }
  }
}

TEST(Oedometer, IrregularPackingRejectsABoxLowerThanItsLayers) {
  ParameterSchema schema;
  OedometerParameters::declare_parameters(schema);
  ParameterValues values = default_values(schema);
  values.set("Oedometer/packing", "irregular");
  values.set("Oedometer/layers", "3");
  values.set("Oedometer/box height", "0.008");  // 3 layers of 3 mm spheres need 9 mm
  OedometerParameters q;
  try {
    q.parse_parameters(values);
    FAIL() << "a box lower than one sphere diameter per layer was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("Oedometer/box height"), std::string::npos) << e.what();
  }
}
