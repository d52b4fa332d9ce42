// Snapshots read back exactly, skip removed particles, and are listed in the XDMF series.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

#include "dem/io/particle_snapshot.h"

using namespace sandbridge::dem;
namespace fs = std::filesystem;

namespace {
fs::path fresh_dir() {
  const fs::path dir =
      fs::temp_directory_path() / ("sandbridge-snapshot-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}
}  // namespace

TEST(SnapshotSeries, ParticlesRoundTripAndRemovedOnesAreLeftOut) {
  ParticleSystem p;
  p.add({0.0, 0.0, 0.0}, 1e-3, 2650, 1e7);
  p.add({1e-2, 2e-2, 3e-2}, 2e-3, 2650, 1e7);
  p.add({5e-2, 0.0, 0.0}, 3e-3, 2650, 1e7);
  p.set_velocity(1, {1.0, -2.0, 0.5});
  p.flags[2] |= flag_removed;
  const auto dir = fresh_dir();
  SnapshotSeries series(dir, "particles");
  PointFields extra;
  extra.scalars["contact force magnitude"] = {10.0, 20.0, 30.0};
  series.write_particles(p, 0.25, extra);
  series.write_particles(p, 0.5, extra);

  const auto file = dir / "particles_000001.h5";
  ASSERT_TRUE(fs::exists(file));
  EXPECT_EQ(read_snapshot_dataset(file, "position"),
            (std::vector<double>{0, 0, 0, 1e-2, 2e-2, 3e-2}));
  EXPECT_EQ(read_snapshot_dataset(file, "radius"), (std::vector<double>{1e-3, 2e-3}));
  EXPECT_EQ(read_snapshot_dataset(file, "velocity"), (std::vector<double>{0, 0, 0, 1, -2, 0.5}));
  EXPECT_EQ(read_snapshot_dataset(file, "contact force magnitude"), (std::vector<double>{10, 20}));
  EXPECT_EQ(read_snapshot_dataset(file, "id"), (std::vector<double>{0, 1}));

  std::ifstream in(series.xdmf_path());
  std::stringstream xdmf;
  xdmf << in.rdbuf();
  const std::string text = xdmf.str();
  EXPECT_NE(text.find("<Time Value=\"0.5\"/>"), std::string::npos);
  EXPECT_NE(text.find("particles_000000.h5:/position"), std::string::npos);
  EXPECT_NE(text.find("NumberOfElements=\"2\""), std::string::npos);
  EXPECT_NE(text.find("Name=\"velocity\" AttributeType=\"Vector\""), std::string::npos);
  // Nothing half-written is left behind.
  for (const auto& entry : fs::directory_iterator(dir))
    EXPECT_EQ(entry.path().string().find(".partial"), std::string::npos) << entry.path();
  fs::remove_all(dir);
}

TEST(SnapshotSeries, PointSetsAndWrongFieldSizesAreRejected) {
  const auto dir = fresh_dir();
  SnapshotSeries bonds(dir, "broken_bonds");
  PointFields f;
  f.scalars["mode"] = {1.0, 2.0};
  bonds.write_points({0, 0, 0, 1, 1, 1}, 1.0, f);
  EXPECT_EQ(read_snapshot_dataset(dir / "broken_bonds_000000.h5", "mode"),
            (std::vector<double>{1, 2}));
  f.scalars["mode"] = {1.0};
  EXPECT_THROW(bonds.write_points({0, 0, 0, 1, 1, 1}, 2.0, f), std::invalid_argument);
  EXPECT_THROW(bonds.write_points({0, 0}, 2.0, {}), std::invalid_argument);
  fs::remove_all(dir);
}
