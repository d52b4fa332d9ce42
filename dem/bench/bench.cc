#include "dem/bench/bench.h"

#include <malloc.h>
#include <time.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "dem/bench/packing.h"
#include "dem/core/parameters.h"
#include "dem/core/simulation.h"

namespace sandbridge::dem {

namespace {

constexpr double kRadius = 0.5e-3;
constexpr double kDensity = 2650.0;
constexpr double kStiffness = 1.4e7;  // N/m, contact kn = ks
constexpr double kFriction = 0.5;
constexpr double kRestitution = 0.5;

std::size_t status_field(const char* key) {
  std::ifstream f("/proc/self/status");
  std::string line;
  const std::string k = key;
  while (std::getline(f, line))
    if (line.compare(0, k.size(), k) == 0)
      return std::stoul(line.substr(k.size())) * 1024;
  return 0;
}

}  // namespace

double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

std::size_t resident_bytes() {
  return status_field("VmRSS:");
}
std::size_t peak_resident_bytes() {
  return status_field("VmHWM:");
}
void reset_peak_resident() {
  std::ofstream f("/proc/self/clear_refs");
  f << "5";
}

BenchResult run_dem_benchmark(const BenchRequest& q) {
  if (q.n_steps < 1)
    throw InputError("--steps", std::to_string(q.n_steps), "at least 1");
  if (q.threads < 1)
    throw InputError("--threads", std::to_string(q.threads), "at least 1");
  const auto t0 = std::chrono::steady_clock::now();
  Packing packing;
  if (!q.packing_file.empty()) {
    packing = read_lammps_data(q.packing_file);
  } else {
    PackingRequest pr;
    pr.n_particles = q.n_particles;
    pr.radius = kRadius;
    pr.density = kDensity;
    pr.solid_fraction = 0.64;
    pr.contact_stiffness = kStiffness;
    pr.seed = q.seed;
    pr.threads = q.threads;
    packing = make_periodic_packing(pr);
  }
  sort_spatially(packing);
  if (!q.write_packing.empty())
    write_lammps_data(packing, kDensity, q.write_packing);

  // Memory is counted from here: the particle system, its lists and buffers. glibc's dynamic
  // mmap threshold would keep the arrays freed at each neighbour-list rebuild resident (in the
  // heap); a fixed threshold returns them to the system, so the resident set measures what the
  // model holds rather than allocator history.
  mallopt(M_MMAP_THRESHOLD, 128 * 1024);
  reset_peak_resident();
  const std::size_t rss_before = resident_bytes();
  BenchResult r;
  r.n_particles = packing.size();
  r.threads = q.threads;
  r.n_steps = q.n_steps;
  r.bonded = q.bonded;
  {
    Simulation sim;
    sim.set_threads(q.threads);
    sim.set_batched_contacts(q.vector_pair_loop);
    r.pair_loop = q.vector_pair_loop && Simulation::vector_pair_loop_built() ? "vector" : "scalar";
    const double L = packing.box;
    sim.domain().set({0, 0, 0}, {L, L, L}, {true, true, true});
    sim.contact().law = ContactLaw::linear;
    sim.contact().friction = kFriction;
    sim.contact().restitution = kRestitution;
    sim.contact().shear_normal_ratio = 1.0;
    // Series combination of two equal particles halves k (Eq. 4.9): k_particle = 2 kn.
    sim.contact().contact_modulus = 2.0 * kStiffness / (4.0 * packing.radius);
    sim.integration().local_damping = 0.0;
    sim.neighbors().set_skin_fraction(q.skin_fraction);
    sim.particles().reserve(packing.size());
    for (std::size_t i = 0; i < packing.size(); ++i) {
      sim.add_particle(packing.position[i], packing.radius, kDensity);
      sim.particles().set_velocity(i, packing.velocity[i]);
    }
    // The packing (input data, counted before) stays alive until the measurement is done, so
    // that freeing it does not hide part of the model's memory.
    if (std::getenv("SANDBRIDGE_BENCH_DEBUG"))
      std::fprintf(stderr, "after add: rss %+.1f B/particle\n",
                   (static_cast<double>(resident_bytes()) - static_cast<double>(rss_before)) /
                       static_cast<double>(r.n_particles));
    const double m = sim.particles().mass[0];
    sim.integration().time_step = 0.2 * std::sqrt(m / kStiffness);
    sim.setup();
    if (q.bonded) {
      BondParameters b;
      b.normal_stiffness = b.shear_stiffness = kStiffness / (M_PI * kRadius * kRadius);
      b.normal_strength = b.shear_strength = 1.0e300;  // never break
      r.n_bonds = sim.bond_contacts(b, q.seed);
    }
    r.time_step = sim.time_step();
    if (std::getenv("SANDBRIDGE_BENCH_DEBUG"))
      std::fprintf(stderr, "after setup: rss %+.1f hwm %+.1f B/particle\n",
                   (static_cast<double>(resident_bytes()) - static_cast<double>(rss_before)) /
                       static_cast<double>(r.n_particles),
                   (static_cast<double>(peak_resident_bytes()) - static_cast<double>(rss_before)) /
                       static_cast<double>(r.n_particles));
    sim.step(1);  // first step outside the timing: touches every array once
    const std::size_t builds0 = sim.neighbors().n_builds();
    const auto t1 = std::chrono::steady_clock::now();
    const double cpu1 = process_cpu_seconds();
    r.setup_seconds = std::chrono::duration<double>(t1 - t0).count();
    sim.step(q.n_steps);
    const auto t2 = std::chrono::steady_clock::now();
    r.step_cpu_seconds = process_cpu_seconds() - cpu1;
    r.step_seconds = std::chrono::duration<double>(t2 - t1).count();
    r.n_rebuilds = sim.neighbors().n_builds() - builds0;
    r.pairs_per_particle =
        static_cast<double>(sim.neighbors().n_pairs()) / static_cast<double>(r.n_particles);
    r.particle_steps_per_second =
        static_cast<double>(r.n_particles) * static_cast<double>(q.n_steps) / r.step_seconds;
    r.contacts_per_particle =
        2.0 * static_cast<double>(sim.statistics().n_contacts) / static_cast<double>(r.n_particles);
    const std::size_t peak = peak_resident_bytes();
    if (std::getenv("SANDBRIDGE_BENCH_DEBUG"))
      std::fprintf(stderr, "after stepping: rss %+.1f hwm %+.1f B/particle\n",
                   (static_cast<double>(resident_bytes()) - static_cast<double>(rss_before)) /
                       static_cast<double>(r.n_particles),
                   (static_cast<double>(peak) - static_cast<double>(rss_before)) /
                       static_cast<double>(r.n_particles));
    r.bytes_per_particle = peak > rss_before ? static_cast<double>(peak - rss_before) /
                                                   static_cast<double>(r.n_particles)
                                             : 0.0;
  }
  return r;
}

}  // namespace sandbridge::dem
