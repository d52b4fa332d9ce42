// The Risnes (1982) closed form, checked against independent closed forms and the thesis.
#include <gtest/gtest.h>

#include <cmath>

#include "bridge/analytic/risnes.h"
#include "bridge/scenes/wellbore_parameters.h"

using namespace sandbridge::bridge;

namespace {
RisnesInput table_3_1() {
  return WellboreParameters{}.risnes_input();
}
constexpr double pi = 3.14159265358979323846;
}  // namespace

TEST(Risnes, FarBoundaryWithoutFlowIsDuncanFama) {
  RisnesInput in = table_3_1();
  in.outer_radius = 1000 * in.inner_radius;
  const double exact =
      duncan_fama_plastic_radius(in.inner_radius, 60e6, 0, in.cohesion, in.friction_angle);
  EXPECT_NEAR(RisnesSolution(in).plastic_radius() / exact, 1.0, 1e-4);
}

TEST(Risnes, ThesisCylinderPlasticThicknessAt60MPa) {
  // Thesis section 3.3: about 2.6 mm (rounded to 0.1 mm).
  const RisnesSolution twc(table_3_1());
  EXPECT_NEAR((twc.plastic_radius() - 0.008) * 1e3, 2.6, 0.08);
}

TEST(Risnes, YieldHoldsThroughoutThePlasticZoneAndStressIsContinuous) {
  RisnesInput in = table_3_1();
  in.outer_pressure = 10e6;
  const RisnesSolution s(in);
  const double Rc = s.plastic_radius();
  ASSERT_GT(Rc, in.inner_radius);
  const double q = s.passive_coefficient();
  const double C0 = 2 * in.cohesion * std::sqrt(q);
  for (double f : {0.0, 0.3, 0.7, 1.0}) {
    const auto p = s.at(in.inner_radius + f * (Rc - in.inner_radius));
    const double excess = (p.sigma_theta - p.pressure) - (C0 + q * (p.sigma_r - p.pressure));
    EXPECT_NEAR(excess / C0, 0.0, 1e-10) << "at fraction " << f;
  }
  // Across R_c the radial stress and the pressure are continuous (equilibrium, Darcy).
  const auto inside = s.at(Rc * (1 - 1e-9));
  const auto outside = s.at(Rc * (1 + 1e-9));
  EXPECT_NEAR(inside.sigma_r / outside.sigma_r, 1.0, 1e-6);
  EXPECT_NEAR(inside.pressure / outside.pressure, 1.0, 1e-6);
  // The boundary conditions: sigma_r = P_i at the well, sigma'_r0 + P_0 at the outer radius.
  EXPECT_NEAR(s.at(in.inner_radius).sigma_r, in.inner_pressure, 1e-6);
  EXPECT_NEAR(s.at(in.outer_radius).sigma_r / (60e6 + 10e6), 1.0, 1e-12);
}

TEST(Risnes, DrawdownWidensThePlasticZone) {
  RisnesInput in = table_3_1();
  const double dry = RisnesSolution(in).plastic_radius();
  in.outer_pressure = 10e6;
  EXPECT_GT(RisnesSolution(in).plastic_radius(), dry * 1.05);
}

TEST(Risnes, FlowRateIsThesisEquation3_26) {
  RisnesInput in = table_3_1();
  in.outer_pressure = 10e6;
  const double q = 2 * pi * in.permeability_elastic * in.height * 10e6 /
                   (in.viscosity * std::log(in.outer_radius / in.inner_radius));
  EXPECT_NEAR(RisnesSolution(in).flow_rate() / q, 1.0, 1e-12);
}

TEST(Risnes, StrongRockIsLame) {
  RisnesInput in = table_3_1();
  in.cohesion = 1e9;
  const RisnesSolution s(in);
  EXPECT_DOUBLE_EQ(s.plastic_radius(), in.inner_radius);
  for (double r : {0.008, 0.02, 0.06})
    EXPECT_NEAR(s.at(r).sigma_theta / lame_tangential_stress(0.008, 0.08, 0, 60e6, r), 1.0, 1e-12);
}

TEST(Risnes, RejectsImpossibleInput) {
  RisnesInput in = table_3_1();
  in.outer_radius = in.inner_radius;
  EXPECT_THROW(RisnesSolution{in}, std::invalid_argument);
  in = table_3_1();
  in.poisson_ratio = 0.5;
  EXPECT_THROW(RisnesSolution{in}, std::invalid_argument);
}
