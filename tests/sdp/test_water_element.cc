// Water-element kernels against the requirements they are derived from and independent closed
// forms: Love-Weber stress of a lattice, fluid mass conservation, Skempton B limits.
#include <gtest/gtest.h>

#include <cmath>

#include "dem/sdp/water_element.h"

using namespace sandbridge::dem;
using namespace sandbridge::dem::sdp;

TEST(WaterElement, DissipatedStiffnessScalesTheWaterForceByBeta) {
  // Eq. 4.43-4.46: the total contact force F_t = (K_s + K_w) delta is held while the water
  // stiffness drops; the water part of the force must become exactly beta times what it was.
  const double Ks = 1.4e7, Ft = 50.0;
  for (double Kw0 : {1e6, 1.4e7, 3e8})
    for (double beta : {0.0, 0.1, 0.5, 0.93, 1.0}) {
      const double Kw1 = dissipated_water_stiffness(Kw0, Ks, beta);
      const double water0 = Kw0 * Ft / (Ks + Kw0);
      const double water1 = Kw1 * Ft / (Ks + Kw1);
      EXPECT_NEAR(water1, beta * water0, 1e-12 * water0) << "Kw0 " << Kw0 << " beta " << beta;
    }
}

TEST(WaterElement, IrregularStiffnessOnACubicLatticeGivesTheFaceStress) {
  // Simple cubic lattice of spheres of radius r, every contact overlapped by delta along the
  // axes. The pore pressure its water elements carry (Eq. 4.28) must be the contact force over
  // the cell face (2r)^2, the Love-Weber average stress of the lattice.
  const double r = 1e-3, delta = 1e-6, dU = 2e6;
  const int n = 4;  // n^3 particles, periodic: six contacts each
  std::vector<WaterContact> contacts;
  for (int p = 0; p < n * n * n; ++p)
    for (int axis = 0; axis < 3; ++axis)
      for (int sign : {-1, 1}) {
        WaterContact c{{0, 0, 0}, {0, 0, 0}, 0.5};
        c.branch[axis] = sign * (r - delta / 2);
        c.overlap[axis] = sign * delta;
        contacts.push_back(c);
      }
  const double volume = n * n * n * std::pow(2 * r - delta, 3);
  const double sum = water_contact_sum(contacts);
  const double Kw = irregular_packing_water_stiffness(dU, volume, sum);
  const double contact_force = 0.5 * Kw * delta;  // two water elements in series, Eq. 4.27
  const double face = std::pow(2 * r - delta, 2);
  EXPECT_NEAR(contact_force / face / dU, 1.0, 1e-12);
  EXPECT_NEAR(pore_pressure_from_water_stiffness(Kw, volume, sum) / dU, 1.0, 1e-14);
}

TEST(WaterElement, RegularPackingStiffnessCarriesThePorePressureOnTheWall) {
  // Eq. 4.14: N1 particles on a wall of side L0, each pair overlapped dS: the water force per
  // particle, k_w/2 dS, spread over the wall must equal dU.
  const double dU = 1e6, L0 = 0.02, dS = 2e-7;
  const long N1 = 100;
  const double kw = regular_packing_water_stiffness(dU, L0, N1, dS);
  EXPECT_NEAR(N1 * 0.5 * kw * dS / (L0 * L0) / dU, 1.0, 1e-14);
  EXPECT_THROW(regular_packing_water_stiffness(dU, L0, N1, 0.0), std::invalid_argument);
}

TEST(WaterElement, VoidChangePressureIsMassConservationToFirstOrder) {
  // Eq. 4.58-4.59 against p = K_f ln(V_p0/V_p): equal to first order, the relative difference
  // is about half the void strain.
  const double Kf = 2.2e9, Cw = 1 / Kf, V0 = 1e-6, n0 = 0.4;
  for (double strain : {1e-5, 1e-4, 1e-3}) {
    const double V1 = V0 * (1 - strain);
    const double n1 = 1 - (1 - n0) * V0 / V1;  // incompressible grains
    const double dVv = void_volume_reduction(V0, n0, V1, n1);
    const double linear = pore_pressure_from_void_change(dVv, Cw, n0, V0);
    const double exact = pore_pressure_exact(Kf, V0 * n0, V1 * n1);
    const double void_strain = dVv / (V0 * n0);
    EXPECT_NEAR(dVv / (V0 * strain), 1.0, 1e-9);  // grains keep their volume
    EXPECT_NEAR((exact - linear) / linear, 0.5 * void_strain, 0.5 * void_strain * void_strain * 2);
  }
}

TEST(WaterElement, SkemptonBLimitsAndValue) {
  // Stiff water in a soft skeleton carries the load, soft water in a stiff skeleton does not.
  EXPECT_NEAR(skempton_b(0.4, 1e-15, 1e-7), 1.0, 1e-7);
  EXPECT_LT(skempton_b(0.4, 1e-6, 1e-10), 1e-3);
  // n0 = 0.4, C_w = 4.5e-10, C_s = 1e-8: B = 1/(1 + 0.018).
  EXPECT_NEAR(skempton_b(0.4, 4.5e-10, 1e-8), 1 / 1.018, 1e-15);
  EXPECT_NEAR(skeleton_compressibility(1e-4, 1e6), 1e-10, 1e-24);
}

TEST(WaterElement, PerParticleStiffnessKeepsTheAverage) {
  // Eq. 4.33-4.34: radii spread around R_avg; the stiffness of a particle of the average radius
  // is the average water stiffness.
  const double Kw_avg = 3e7, R_avg = 0.8e-3;
  const double Ew = virtual_water_modulus(Kw_avg, R_avg);
  EXPECT_NEAR(particle_water_stiffness(R_avg, Ew) / Kw_avg, 1.0, 1e-15);
  EXPECT_NEAR(particle_water_stiffness(2 * R_avg, Ew) / Kw_avg, 2.0, 1e-15);
}

TEST(DissipationBisection, FindsBetaForAMonotoneResponse) {
  // A stand-in for the DEM: the pore pressure ratio grows as beta^1.5.
  const double alpha = 0.4;
  const DissipationBisection search(alpha, 0.005);
  int runs = 0;
  const auto result = search.solve([&](double beta) {
    ++runs;
    return std::pow(beta, 1.5);
  });
  EXPECT_LE(std::abs(result.pressure_ratio - alpha) / alpha, 0.005);
  EXPECT_NEAR(result.beta, std::pow(alpha, 1 / 1.5), 0.005);
  EXPECT_EQ(result.iterations, runs);
  EXPECT_LT(runs, 15);
}

TEST(DissipationBisection, RejectsBadTargetsAndReportsWhenItCannotBracket) {
  EXPECT_THROW(DissipationBisection(1.2, 0.005), std::invalid_argument);
  EXPECT_THROW(DissipationBisection(-0.1, 0.005), std::invalid_argument);
  // A response that never comes near the target: the search must stop and say why.
  const DissipationBisection search(0.5, 0.005, 30);
  try {
    search.solve([](double) { return 0.9; });
    FAIL() << "expected a bracketing error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("did not bracket"), std::string::npos);
  }
}
