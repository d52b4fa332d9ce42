// Restart equality: a bonded sample between servo walls (with and without rolling resistance) run
// for 2N steps equals the same sample run N steps, written to a checkpoint file, restored into a
// fresh Simulation and run N more: positions, velocities, spins, forces, torques, contact and wall
// histories, bond states and break records, wall positions and servo velocities, time and time step
// bit for bit. And the ways a checkpoint is refused: missing file, other format version (a file of
// format version 1 too), missing section. And its integrity: the CRC-32 itself, eight changed
// bytes inside any dataset found and named, eight changed bytes anywhere in the file either found
// or harmless (never another state, never a crash or an HDF5 error dump).
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>

#include "dem/core/simulation.h"
#include "dem/io/checkpoint_file.h"
#include "dem/packing/box_sample.h"

namespace sandbridge::dem {
namespace {

namespace fs = std::filesystem;

constexpr double kR = 0.5e-3;

struct Variant {
  bool energy;
  int threads;
  long reorder_interval;
  bool rolling;
};

// n^3 spheres on a slightly overlapping cubic lattice with random radii and velocities inside six
// servo walls, gravity on, all contacts bonded with a random radius multiplier and a strength low
// enough that bonds break while the walls compress the sample.
void bonded_sample(Simulation& sim, const Variant& v) {
  const int n = 6;
  const double a = 1.996 * kR;
  sim.set_threads(v.threads);
  sim.contact().contact_modulus = 1.0e6 / (4.0 * kR);  // k = 1e6 N/m per particle (Eq. 4.31)
  sim.contact().friction = 0.5;
  sim.contact().restitution = 0.5;
  sim.integration().gravity = {0.0, 0.0, -9.81};
  sim.contact().rolling_resistance = v.rolling;
  sim.contact().rolling_friction = 0.2;
  sim.contact().rolling_damping = 0.3;
  sim.neighbors().set_reorder_interval(v.reorder_interval);
  sim.neighbors().set_skin_fraction(0.005);  // frequent rebuilds (and renumberings)
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  // Added in a scrambled order so that renumbering moves particles.
  for (int c = 0; c < n * n * n; ++c) {
    const int m = (c * 97) % (n * n * n);
    const int i = m % n, j = (m / n) % n, k = m / (n * n);
    const auto p = sim.add_particle({(i + 0.5) * a, (j + 0.5) * a, (k + 0.5) * a},
                                    kR * (1.0 + 0.01 * u(rng)), 2650.0);
    sim.particles().set_velocity(p, {0.05 * u(rng), 0.05 * u(rng), 0.05 * u(rng)});
    sim.particles().set_spin(p, {20.0 * u(rng), 20.0 * u(rng), 20.0 * u(rng)});
  }
  const std::size_t first = add_box_walls(sim, {0, 0, 0}, {n * a, n * a, n * a}, 1.0e6, 0.3);
  const double targets[3] = {4.0e4, 6.0e4, 8.0e4};
  for (std::size_t w = 0; w < 6; ++w) {
    sim.walls()[first + w].servo = true;
    sim.walls()[first + w].target_stress = targets[w / 2];
    sim.walls()[first + w].servo_max_velocity = 0.05;
  }
  sim.enable_energy(v.energy);
  sim.setup();
  BondParameters b;
  b.normal_stiffness = b.shear_stiffness = 2.0e12;
  b.normal_strength = b.shear_strength = 5e6;
  b.radius_multiplier_min = 0.5;
  b.radius_multiplier_max = 1.0;
  b.degree_of_bonding = 0.8;
  b.gap_tolerance = 0.02 * kR;
  sim.bond_contacts(b, 5);
}

// Everything the next step reads, as one vector of numbers in stable-id order where the index
// order may differ (it does not here: both runs renumber at the same steps).
std::vector<double> state(const Simulation& sim) {
  std::vector<double> s;
  const ParticleSystem& p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i)
    for (double v :
         {p.x[i], p.y[i], p.z[i], p.vx[i], p.vy[i], p.vz[i], p.wx[i], p.wy[i], p.wz[i], p.fx[i],
          p.fy[i], p.fz[i], p.tx[i], p.ty[i], p.tz[i], static_cast<double>(p.id[i])})
      s.push_back(v);
  sim.neighbors().for_each_pair([&](std::uint32_t i, std::uint32_t j, std::uint8_t sh,
                                    const Vec3& h) {
    for (double v :
         {static_cast<double>(i), static_cast<double>(j), static_cast<double>(sh), h.x, h.y, h.z})
      s.push_back(v);
  });
  sim.neighbors().for_each_rolling([&](std::uint32_t i, std::uint32_t j, const Vec3& m) {
    for (double v : {static_cast<double>(i), static_cast<double>(j), m.x, m.y, m.z})
      s.push_back(v);
  });
  sim.for_each_wall_contact([&](std::size_t i, const Vec3& point, const Vec3& force) {
    for (double v : {static_cast<double>(i), point.x, point.y, point.z, force.x, force.y, force.z})
      s.push_back(v);
  });
  const BondSet& b = sim.bonds();
  for (std::size_t k = 0; k < b.size(); ++k)
    for (double v :
         {static_cast<double>(b.i[k]), static_cast<double>(b.j[k]), b.state[k].fn, b.state[k].fs.x,
          b.state[k].fs.y, b.state[k].fs.z, b.state[k].mn, b.state[k].ms.x, b.state[k].ms.y,
          b.state[k].ms.z, static_cast<double>(b.broken[k])})
      s.push_back(v);
  for (const BondBreak& br : b.breaks)
    for (double v :
         {br.time, br.position.x, br.position.y, br.position.z, static_cast<double>(br.mode),
          static_cast<double>(br.id_i), static_cast<double>(br.id_j)})
      s.push_back(v);
  for (const Wall& w : sim.walls())
    for (double v : {w.point.x, w.point.y, w.point.z, w.velocity.x, w.velocity.y, w.velocity.z,
                     w.normal_force, w.stiffness_sum})
      s.push_back(v);
  const EnergyBudget& e = sim.energy();
  for (double v : {sim.time(), sim.time_step(), static_cast<double>(sim.n_steps()), e.kinetic,
                   e.strain, e.contact_damping, e.friction, e.local_damping, e.external_work,
                   static_cast<double>(sim.neighbors().n_builds())})
    s.push_back(v);
  return s;
}

// Index of the first value that differs in its bits, or -1.
long first_difference(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size())
    return static_cast<long>(std::min(a.size(), b.size()));
  for (std::size_t k = 0; k < a.size(); ++k)
    if (std::memcmp(&a[k], &b[k], sizeof(double)) != 0)
      return static_cast<long>(k);
  return -1;
}

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() /
                       ("sandbridge-checkpoint-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

class RestartEquality : public ::testing::TestWithParam<Variant> {};

TEST_P(RestartEquality, TwoNStepsEqualNStepsCheckpointRestoreNSteps) {
  const Variant v = GetParam();
  const long n_steps = 800;
  Simulation straight;
  bonded_sample(straight, v);
  const std::size_t n_bonds = straight.bonds().n_intact();
  straight.step(2 * n_steps);

  Simulation first_half;
  bonded_sample(first_half, v);
  first_half.step(n_steps);
  const fs::path dir = scratch("restart");
  const fs::path file = dir / "checkpoint.h5";
  CheckpointHeader header;
  header.step = first_half.n_steps();
  header.time = first_half.time();
  header.parameters = "set Scene = test\n";
  write_checkpoint(file, header, {&first_half});
  EXPECT_FALSE(fs::exists(file.string() + ".partial"));

  // A fresh engine with default parameters: everything comes from the file.
  Simulation resumed;
  resumed.set_threads(v.threads);
  read_checkpoint(file, {&resumed});
  EXPECT_EQ(first_difference(state(resumed), state(first_half)), -1)
      << "the restored state differs from the saved one";
  resumed.step(n_steps);

  const auto a = state(straight), b = state(resumed);
  EXPECT_EQ(first_difference(a, b), -1) << "of " << a.size() << " values";
  // The window exercised what it should: bonds intact and broken, wall contacts, renumbering.
  EXPECT_GT(straight.bonds().n_intact(), 0u);
  EXPECT_GT(straight.bonds().breaks.size(), 0u);
  std::printf("%zu of %zu bonds broken, %zu list builds, %zu values compared\n",
              straight.bonds().breaks.size(), n_bonds, straight.neighbors().n_builds(), a.size());
  EXPECT_GT(straight.statistics().n_wall_contacts, 0u);
  EXPECT_GT(straight.neighbors().n_builds(), 4u);
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Variants, RestartEquality,
                         ::testing::Values(Variant{false, 1, 0, false}, Variant{true, 1, 2, true},
                                           Variant{false, 2, 2, true}));

TEST(Checkpoint, RefusedWhenMissingOfAnotherVersionOrWithoutTheSection) {
  const fs::path dir = scratch("refused");
  Simulation sim;
  bonded_sample(sim, {false, 1, 0, false});
  EXPECT_THROW(read_checkpoint(dir / "none.h5", {&sim}), CheckpointError);

  CheckpointHeader future;
  future.format_version = checkpoint_format_version + 1;
  write_checkpoint(dir / "future.h5", future, {&sim});
  try {
    read_checkpoint_header(dir / "future.h5");
    ADD_FAILURE() << "a checkpoint of another format version was accepted";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("format version " +
                                         std::to_string(checkpoint_format_version + 1)),
              std::string::npos)
        << e.what();
  }

  write_checkpoint(dir / "empty.h5", CheckpointHeader{}, {});
  try {
    read_checkpoint(dir / "empty.h5", {&sim});
    ADD_FAILURE() << "a checkpoint without the dem section was accepted";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("/dem is missing"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(Crc32, GivesTheCatalogueValuesAndContinuesOverBuffers) {
  // The check value of CRC-32/ISO-HDLC in the catalogue of parametrised CRC algorithms.
  EXPECT_EQ(crc32("123456789", 9), 0xCBF43926u);
  EXPECT_EQ(crc32("", 0), 0u);
  EXPECT_EQ(crc32("a", 1), 0xE8B7BE43u);
  EXPECT_EQ(crc32("12345", 5, crc32("", 0)), crc32("12345", 5));
  EXPECT_EQ(crc32("6789", 4, crc32("12345", 5)), 0xCBF43926u);
  // Any change of up to 32 consecutive bits is found; eight bytes in a block of doubles too.
  std::vector<double> block(1000);
  for (std::size_t k = 0; k < block.size(); ++k)
    block[k] = 1.0e-3 * static_cast<double>(k);
  const std::uint32_t clean = crc32(block.data(), block.size() * sizeof(double));
  auto* bytes = reinterpret_cast<unsigned char*>(block.data());
  for (std::size_t at = 0; at + 8 <= block.size() * sizeof(double); at += 61) {
    for (int k = 0; k < 8; ++k)
      bytes[at + k] ^= 0xA5;
    EXPECT_NE(crc32(block.data(), block.size() * sizeof(double)), clean) << "at byte " << at;
    for (int k = 0; k < 8; ++k)
      bytes[at + k] ^= 0xA5;
  }
}

// The raw bytes of a dataset in a checkpoint file, found through HDF5.
struct StoredDataset {
  std::string name;    // "/dem/x"
  haddr_t offset = 0;  // in the file
  hsize_t size = 0;    // bytes
};

herr_t collect_dataset(hid_t file, const char* name, const H5L_info_t*, void* data) {
  const hid_t object = H5Oopen(file, name, H5P_DEFAULT);
  if (object >= 0 && H5Iget_type(object) == H5I_DATASET) {
    const haddr_t offset = H5Dget_offset(object);
    const hsize_t size = H5Dget_storage_size(object);
    // Compact datasets live inside their object header, which HDF5 checksums itself.
    if (offset != HADDR_UNDEF && size > 0)
      static_cast<std::vector<StoredDataset>*>(data)->push_back(
          {std::string("/") + name, offset, size});
  }
  if (object >= 0)
    H5Oclose(object);
  return 0;
}

std::vector<StoredDataset> stored_datasets(const fs::path& file) {
  std::vector<StoredDataset> sets;
  const hid_t h5 = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(h5, 0);
  H5Lvisit(h5, H5_INDEX_NAME, H5_ITER_INC, collect_dataset, &sets);
  H5Fclose(h5);
  return sets;
}

std::string read_bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// A copy of `bytes` at `path` with the 8 bytes from `at` (fewer at the end) inverted in half of
// their bits, so that every one of them differs.
void write_damaged(const fs::path& path, std::string bytes, std::size_t at, std::size_t n = 8) {
  for (std::size_t k = at; k < std::min(bytes.size(), at + n); ++k)
    bytes[k] = static_cast<char>(bytes[k] ^ 0x5A);
  std::ofstream(path, std::ios::binary) << bytes;
}

// A checkpoint of the bonded sample after 200 steps: `sim` holds the state it stores.
fs::path sample_checkpoint(const fs::path& dir, Simulation& sim) {
  bonded_sample(sim, {true, 1, 2, true});
  sim.step(200);
  CheckpointHeader header;
  header.step = sim.n_steps();
  header.time = sim.time();
  header.parameters = "set Scene = test\n";
  const fs::path file = dir / "checkpoint.h5";
  write_checkpoint(file, header, {&sim});
  return file;
}

TEST(CheckpointIntegrity, EightChangedBytesInAnyDatasetAreFoundAndNamed) {
  const fs::path dir = scratch("dataset-damage");
  Simulation sim;
  const fs::path file = sample_checkpoint(dir, sim);
  EXPECT_NO_THROW(verify_checkpoint(file));
  const std::string bytes = read_bytes(file);
  const auto sets = stored_datasets(file);
  // The particles, the contact histories, the bonds, the walls, the header: dozens of arrays.
  EXPECT_GT(sets.size(), 20u);
  const fs::path damaged = dir / "damaged.h5";
  std::size_t found = 0;
  for (const StoredDataset& set : sets) {
    // In the middle of the dataset, 8 bytes or all it has.
    const std::size_t n = std::min<std::size_t>(8, set.size);
    const std::size_t at = set.offset + (set.size - n) / 2;
    write_damaged(damaged, bytes, at, n);
    const std::string name = damaged.string() + ":" + set.name;
    try {
      verify_checkpoint(damaged);
      ADD_FAILURE() << set.name << ": 8 changed bytes at " << at << " were not found";
    } catch (const CheckpointDamaged& e) {
      EXPECT_NE(std::string(e.what()).find(name + " does not match its checksum"),
                std::string::npos)
          << e.what();
      ++found;
    }
    // The restore checks what it reads itself, whether or not the file was verified first.
    if (set.name.rfind("/dem/", 0) == 0) {
      Simulation resumed;
      EXPECT_THROW(read_checkpoint(damaged, {&resumed}), CheckpointDamaged) << set.name;
    } else {
      EXPECT_THROW(read_checkpoint_header(damaged), CheckpointDamaged) << set.name;
    }
  }
  std::printf("%zu of %zu datasets with 8 changed bytes found (%zu bytes of file)\n", found,
              sets.size(), bytes.size());
  fs::remove_all(dir);
}

TEST(CheckpointIntegrity, EightChangedBytesAnywhereAreFoundOrChangeNothing) {
  const fs::path dir = scratch("file-damage");
  Simulation sim;
  const fs::path file = sample_checkpoint(dir, sim);
  const std::vector<double> saved = state(sim);
  const std::string bytes = read_bytes(file);
  const fs::path damaged = dir / "damaged.h5";
  std::size_t found = 0, harmless = 0;
  ::testing::internal::CaptureStderr();
  // Every 8-byte block of the first 4 KiB (the superblock, the root group, the header
  // section's object headers), then a block every 211 bytes through the rest.
  for (std::size_t at = 0; at < bytes.size(); at += at < 4096 ? 8 : 211) {
    write_damaged(damaged, bytes, at);
    Simulation resumed;
    resumed.set_threads(1);
    bool refused = false;
    try {
      read_checkpoint(damaged, {&resumed});
    } catch (const CheckpointError&) {
      refused = true;
    }
    // Nothing of the damaged file stays open (HDF5 would hang or crash on it at exit).
    EXPECT_EQ(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL), 0) << "8 changed bytes at " << at;
    if (refused) {
      ++found;
      continue;
    }
    // Bytes no read depends on (free space, padding, reserved fields): the state must be the
    // one written, exactly.
    ++harmless;
    EXPECT_EQ(first_difference(state(resumed), saved), -1)
        << "8 changed bytes at " << at << " were read as another state";
  }
  const std::string hdf5_output = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(hdf5_output, "") << "HDF5 printed its error stack";
  std::printf("8 changed bytes at %zu places of %zu: %zu found, %zu in bytes nothing reads\n",
              found + harmless, bytes.size(), found, harmless);
  EXPECT_GT(found, 10 * harmless);
  fs::remove_all(dir);
}

TEST(CheckpointIntegrity, AFileOfFormatVersionOneIsRefusedForItsVersion) {
  // What version 1 wrote: the header datasets, no checksums, the default HDF5 formats.
  const fs::path dir = scratch("version-1");
  const fs::path file = dir / "old.h5";
  {
    const hid_t h5 = H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    const hid_t group = H5Gcreate2(h5, "checkpoint", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const hsize_t one = 1;
    const hid_t space = H5Screate_simple(1, &one, nullptr);
    const hid_t set = H5Dcreate2(group, "format version", H5T_NATIVE_INT64, space, H5P_DEFAULT,
                                 H5P_DEFAULT, H5P_DEFAULT);
    const std::int64_t version = 1;
    H5Dwrite(set, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, &version);
    H5Dclose(set);
    H5Sclose(space);
    H5Gclose(group);
    H5Fclose(h5);
  }
  for (const auto& read : {read_checkpoint_header, verify_checkpoint}) {
    try {
      read(file);
      ADD_FAILURE() << "a checkpoint of format version 1 was accepted";
    } catch (const CheckpointDamaged& e) {
      ADD_FAILURE() << "a checkpoint of format version 1 was called damaged: " << e.what();
    } catch (const CheckpointError& e) {
      EXPECT_NE(std::string(e.what()).find("has format version 1; this program reads version " +
                                           std::to_string(checkpoint_format_version)),
                std::string::npos)
          << e.what();
    }
  }
  fs::remove_all(dir);
}

TEST(CheckpointIntegrity, AFileThatIsNotHdf5IsDamagedNotACrash) {
  const fs::path dir = scratch("not-hdf5");
  Simulation sim;
  const std::string bytes = read_bytes(sample_checkpoint(dir, sim));
  // Cut to half, and all zeros of the same size.
  std::ofstream(dir / "half.h5", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  std::ofstream(dir / "zeros.h5", std::ios::binary) << std::string(bytes.size(), '\0');
  for (const char* name : {"half.h5", "zeros.h5"}) {
    try {
      Simulation resumed;
      read_checkpoint(dir / name, {&resumed});
      ADD_FAILURE() << name << " was read";
    } catch (const CheckpointDamaged& e) {
      EXPECT_NE(std::string(e.what()).find((dir / name).string()), std::string::npos) << e.what();
    }
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sandbridge::dem
