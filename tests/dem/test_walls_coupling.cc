// Cylinder walls (inside and outside faces), the servo of a cylinder, and the external-force
// hook the fluid couplings use.
#include <gtest/gtest.h>

#include <cmath>

#include "dem/contact/kernels.h"
#include "dem/core/simulation.h"

namespace sandbridge::dem {
namespace {

constexpr double kR = 0.5e-3;

TEST(CylinderWall, InsideAndOutsideFacesPushTheRightWay) {
  for (bool inside : {true, false}) {
    Simulation sim;
    sim.integration().local_damping = 0.0;
    // Axis z through the origin, radius 5 mm; the sphere overlaps the face by 1 um.
    const double rc = 5e-3, overlap = 1e-6;
    const double x = inside ? rc - kR + overlap : rc + kR - overlap;
    sim.add_particle({x, 0, 0}, kR, 2650);
    Wall w = Wall::cylinder({0, 0, 0}, {0, 0, 1}, rc, 0.01, inside);
    w.stiffness = 0.0;  // rigid: the particle's own stiffness
    sim.walls().push_back(w);
    sim.step(1);
    const double k = 4 * kR * sim.contact().contact_modulus;
    const double expected = inside ? -k * overlap : k * overlap;  // inward from the inside face
    EXPECT_NEAR(sim.particles().fx[0], expected, 1e-9 * std::abs(expected)) << inside;
    EXPECT_NEAR(sim.walls()[0].normal_force, k * overlap, 1e-9 * k * overlap);
    const double stress = k * overlap / (2 * M_PI * rc * 0.01);
    EXPECT_NEAR(sim.walls()[0].stress(), stress, 1e-9 * stress);
  }
}

TEST(CylinderWall, ServoOpensWhenTheStressIsTooHigh) {
  Simulation sim;
  sim.integration().local_damping = 0.0;
  const double rc = 5e-3;
  sim.add_particle({rc - kR + 1e-6, 0, 0}, kR, 2650);
  sim.particles().flags[0] |= flag_fixed;
  Wall w = Wall::cylinder({0, 0, 0}, {0, 0, 1}, rc, 0.01, true);
  w.servo = true;
  w.target_stress = 0.0;
  sim.walls().push_back(w);
  sim.step(1);
  EXPECT_GT(sim.walls()[0].radial_velocity, 0.0);
  EXPECT_GT(sim.walls()[0].radius, rc);
}

// A coupling that pushes every particle with a constant force, as a seepage force would.
class ConstantForce : public ForceCoupling {
 public:
  explicit ConstantForce(Vec3 f) : f_(f) {}
  void apply(ParticleSystem& p, double, double) override {
    ++calls;
    for (std::size_t i = 0; i < p.size(); ++i) {
      p.efx[i] = f_.x;
      p.efy[i] = f_.y;
      p.efz[i] = f_.z;
    }
  }
  int calls = 0;

 private:
  Vec3 f_;
};

TEST(ForceCoupling, ExternalForceAcceleratesAsNewtonSays) {
  Simulation sim;
  sim.integration().local_damping = 0.0;
  sim.integration().time_step = 1e-6;
  sim.add_particle({0, 0, 0}, kR, 2650);
  ConstantForce push({0, 0, 1e-3});
  sim.add_coupling(&push);
  sim.step(1000);
  const double a = 1e-3 / sim.particles().mass[0];  // Eq. 3.6: F_fluid = m a
  EXPECT_EQ(push.calls, 1000);
  EXPECT_NEAR(sim.particles().vz[0], a * 1e-3, 1e-12 * a);
  const double z_exact = 0.5 * a * 1e-12 * 1000 * 1001;  // central differences, from rest
  EXPECT_NEAR(sim.particles().z[0], z_exact, 1e-9 * z_exact);
}

}  // namespace
}  // namespace sandbridge::dem
