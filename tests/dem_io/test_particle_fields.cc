// Snapshot fields read back from the file against closed forms: two spheres pressed together
// with overlap d carry |f| = k d, the per-particle stress of Eq. 4.24,
// sigma_xx = (R - d/2) k d / V, and one bonded neighbour each; a bond pulled apart is written to
// the broken-bond point set with its mode and position, and both XDMF series list the fields.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "dem/core/simulation.h"
#include "dem/io/particle_fields.h"
#include "dem/io/particle_snapshot.h"

namespace sandbridge::dem {
namespace {

namespace fs = std::filesystem;

constexpr double kR = 1.0e-3, kK = 1.0e6, kOverlap = 1.0e-5;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

double relative(double a, double b) {
  return std::abs(a - b) / std::abs(b);
}

TEST(ParticleFields, ForceStressAndBondsOfTwoPressedSpheresReadBack) {
  Simulation sim;
  sim.contact().contact_modulus = 2.0 * kK / (4.0 * kR);  // each 2k, in series k (Eq. 4.9)
  sim.integration().local_damping = 0.0;
  sim.add_particle({0, 0, 0}, kR, 2650);
  sim.add_particle({2 * kR - kOverlap, 0, 0}, kR, 2650);
  sim.add_particle({0.1, 0, 0}, kR, 2650);  // alone, removed: left out of the file
  sim.particles().flags[2] |= flag_removed;
  sim.setup();
  BondParameters b;
  b.normal_strength = b.shear_strength = 1.0e6;
  ASSERT_EQ(sim.bond_contacts(b, 1), 1u);  // bond state zero: it adds no force yet

  const fs::path dir =
      fs::temp_directory_path() / ("sandbridge-fields-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  SnapshotSeries series(dir, "particles");
  series.write_particles(sim.particles(), sim.time(), particle_fields(sim));
  const fs::path file = dir / "particles_000000.h5";

  const auto force = read_snapshot_dataset(file, "contact force magnitude");
  ASSERT_EQ(force.size(), 2u);
  EXPECT_LT(relative(force[0], kK * kOverlap), 1e-9);
  EXPECT_LT(relative(force[1], kK * kOverlap), 1e-9);
  const auto stress = read_snapshot_dataset(file, "stress");
  ASSERT_EQ(stress.size(), 18u);
  const double volume = 4.0 / 3.0 * M_PI * kR * kR * kR;
  const double sigma_xx = (kR - 0.5 * kOverlap) * kK * kOverlap / volume;  // compression > 0
  for (int p = 0; p < 2; ++p) {
    EXPECT_LT(relative(stress[9 * p], sigma_xx), 1e-9) << "particle " << p;
    for (int c = 1; c < 9; ++c)
      EXPECT_LT(std::abs(stress[9 * p + c]), 1e-9 * sigma_xx) << "particle " << p << " " << c;
  }
  const auto mean = read_snapshot_dataset(file, "mean stress");
  EXPECT_LT(relative(mean[0], sigma_xx / 3.0), 1e-9);
  EXPECT_EQ(read_snapshot_dataset(file, "bonded neighbours"), (std::vector<double>{1, 1}));
  EXPECT_EQ(read_snapshot_dataset(file, "radius"), (std::vector<double>{kR, kR}));
  const std::string xdmf = slurp(series.xdmf_path());
  EXPECT_NE(xdmf.find("Name=\"stress\" AttributeType=\"Tensor\""), std::string::npos);
  EXPECT_NE(xdmf.find("Dimensions=\"2 9\""), std::string::npos);
  EXPECT_NE(xdmf.find("Name=\"contact force magnitude\" AttributeType=\"Scalar\""),
            std::string::npos);

  // Pull the pair apart until the bond breaks in tension.
  sim.particles().set_velocity(0, {-0.5, 0, 0});
  sim.particles().set_velocity(1, {0.5, 0, 0});
  sim.particles().flags[0] |= flag_fixed;
  sim.particles().flags[1] |= flag_fixed;
  for (long s = 0; s < 100000 && sim.bonds().breaks.empty(); ++s)
    sim.step(1);
  ASSERT_EQ(sim.bonds().breaks.size(), 1u);
  SnapshotSeries broken(dir, "broken_bonds");
  write_broken_bonds(broken, sim, sim.time());
  const fs::path bonds_file = dir / "broken_bonds_000000.h5";
  const BondBreak& br = sim.bonds().breaks[0];
  EXPECT_EQ(read_snapshot_dataset(bonds_file, "mode"), (std::vector<double>{1.0}));
  EXPECT_EQ(read_snapshot_dataset(bonds_file, "time"), (std::vector<double>{br.time}));
  EXPECT_EQ(read_snapshot_dataset(bonds_file, "id i"), (std::vector<double>{0.0}));
  EXPECT_EQ(read_snapshot_dataset(bonds_file, "id j"), (std::vector<double>{1.0}));
  const auto position = read_snapshot_dataset(bonds_file, "position");
  ASSERT_EQ(position.size(), 3u);
  // The bond centre lies half-way between the two centres (equal radii, symmetric motion).
  EXPECT_NEAR(position[0], 0.5 * (2 * kR - kOverlap), 1e-12);
  EXPECT_EQ(position[1], 0.0);
  EXPECT_NE(slurp(broken.xdmf_path()).find("broken_bonds_000000.h5:/mode"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sandbridge::dem
