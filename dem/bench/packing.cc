#include "dem/bench/packing.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numeric>
#include <random>
#include <sstream>
#include <stdexcept>

#include "dem/core/parameters.h"
#include "dem/core/simulation.h"

namespace sandbridge::dem {

namespace {

// Random sequential addition of n spheres of radius r in a periodic cube of side box.
std::vector<Vec3> random_sequential_addition(std::size_t n, double r, double box,
                                             std::mt19937_64& rng) {
  const int nc = std::max(1, static_cast<int>(std::floor(box / (2.0 * r))));
  const double cell = box / nc;
  std::vector<std::vector<std::uint32_t>> cells(static_cast<std::size_t>(nc) * nc * nc);
  std::uniform_real_distribution<double> u(0.0, box);
  std::vector<Vec3> out;
  out.reserve(n);
  auto wrap = [&](int k) { return ((k % nc) + nc) % nc; };
  std::size_t attempts = 0;
  while (out.size() < n) {
    if (++attempts > 200 * n + 1000)
      throw InputError("packing solid fraction", "initial insertion",
                       "a fraction random sequential addition can reach (below 0.35)");
    const Vec3 p{u(rng), u(rng), u(rng)};
    const int cx = std::min(nc - 1, static_cast<int>(p.x / cell));
    const int cy = std::min(nc - 1, static_cast<int>(p.y / cell));
    const int cz = std::min(nc - 1, static_cast<int>(p.z / cell));
    bool free = true;
    for (int dz = -1; dz <= 1 && free; ++dz)
      for (int dy = -1; dy <= 1 && free; ++dy)
        for (int dx = -1; dx <= 1 && free; ++dx) {
          const auto& c =
              cells[(static_cast<std::size_t>(wrap(cz + dz)) * nc + wrap(cy + dy)) * nc +
                    wrap(cx + dx)];
          for (std::uint32_t q : c) {
            Vec3 d = out[q] - p;
            d.x -= box * std::nearbyint(d.x / box);
            d.y -= box * std::nearbyint(d.y / box);
            d.z -= box * std::nearbyint(d.z / box);
            if (norm2(d) < 4.0 * r * r) {
              free = false;
              break;
            }
          }
        }
    if (!free)
      continue;
    cells[(static_cast<std::size_t>(cz) * nc + cy) * nc + cx].push_back(
        static_cast<std::uint32_t>(out.size()));
    out.push_back(p);
  }
  return out;
}

}  // namespace

Packing make_periodic_packing(const PackingRequest& q) {
  if (!(q.solid_fraction > 0.0 && q.solid_fraction < 0.74))
    throw InputError("packing solid fraction", dem::format_number(q.solid_fraction),
                     "0 < fraction < 0.74 (the densest sphere packing)");
  if (q.n_particles < 8)
    throw InputError("packing particles", std::to_string(q.n_particles), "at least 8");
  const double r = q.radius;
  const double volume = static_cast<double>(q.n_particles) * 4.0 / 3.0 * M_PI * r * r * r;
  const double box = std::cbrt(volume / q.solid_fraction);
  std::mt19937_64 rng(q.seed);
  const double fraction0 = std::min(0.3, q.solid_fraction);
  const double r0 = r * std::cbrt(fraction0 / q.solid_fraction);
  const std::vector<Vec3> start = random_sequential_addition(q.n_particles, r0, box, rng);

  // Radius expansion: grow all radii from r0 to r in stages, cycling with frictionless
  // contacts and strong local damping between stages.
  Simulation sim;
  sim.set_threads(q.threads);
  sim.domain().set({0, 0, 0}, {box, box, box}, {true, true, true});
  sim.contact().friction = 0.0;
  sim.contact().restitution = 1.0;
  sim.contact().contact_modulus = 2.0 * q.contact_stiffness / (4.0 * r);  // series: kn/2
  sim.integration().local_damping = 0.7;
  sim.neighbors().set_skin_fraction(0.1);
  sim.particles().reserve(q.n_particles);
  for (const Vec3& p : start)
    sim.add_particle(p, r, q.density);
  ParticleSystem& ps = sim.particles();
  const double m = ps.mass[0];
  sim.integration().time_step = 0.2 * std::sqrt(m / q.contact_stiffness);
  for (std::size_t i = 0; i < ps.size(); ++i)
    ps.radius[i] = r0;
  sim.setup();
  const int stages = 40;
  const int steps_per_stage = 60;
  for (int s = 1; s <= stages; ++s) {
    const double rs = r0 + (r - r0) * s / stages;
    for (std::size_t i = 0; i < ps.size(); ++i)
      ps.radius[i] = rs;
    // Growth uses up the Verlet skin: rebuild at every stage.
    sim.neighbors().build(ps, sim.domain());
    sim.invalidate_neighbors();
    sim.step(steps_per_stage);
  }
  sim.step(600);  // relax at the final size
  Packing out;
  out.box = box;
  out.radius = r;
  out.position.resize(ps.size());
  out.velocity.resize(ps.size());
  for (std::size_t i = 0; i < ps.size(); ++i) {
    Vec3 p = ps.position(i);
    p.x -= box * std::floor(p.x / box);
    p.y -= box * std::floor(p.y / box);
    p.z -= box * std::floor(p.z / box);
    out.position[i] = p;
    out.velocity[i] = ps.velocity(i);
  }
  return out;
}

void sort_spatially(Packing& p) {
  const int nc = std::max(1, static_cast<int>(std::floor(p.box / (2.0 * p.radius))));
  const double cell = p.box / nc;
  std::vector<std::size_t> key(p.size()), order(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    auto c = [&](double v) {
      return static_cast<std::size_t>(std::min(nc - 1, std::max(0, static_cast<int>(v / cell))));
    };
    key[i] = (c(p.position[i].z) * nc + c(p.position[i].y)) * nc + c(p.position[i].x);
  }
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return key[a] < key[b]; });
  Packing sorted = p;
  for (std::size_t k = 0; k < order.size(); ++k) {
    sorted.position[k] = p.position[order[k]];
    sorted.velocity[k] = p.velocity[order[k]];
  }
  p = std::move(sorted);
}

void write_lammps_data(const Packing& p, double density, const std::string& path) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp);
    if (!f)
      throw std::runtime_error("cannot write " + tmp);
    f.precision(17);
    f << "sandbridge periodic packing, radius " << p.radius << " m\n\n"
      << p.size() << " atoms\n1 atom types\n\n"
      << "0 " << p.box << " xlo xhi\n0 " << p.box << " ylo yhi\n0 " << p.box << " zlo zhi\n\n"
      << "Atoms # sphere\n\n";
    for (std::size_t i = 0; i < p.size(); ++i)
      f << i + 1 << " 1 " << 2.0 * p.radius << " " << density << " " << p.position[i].x << " "
        << p.position[i].y << " " << p.position[i].z << "\n";
    f << "\nVelocities\n\n";
    for (std::size_t i = 0; i < p.size(); ++i)
      f << i + 1 << " " << p.velocity[i].x << " " << p.velocity[i].y << " " << p.velocity[i].z
        << " 0 0 0\n";
    if (!f)
      throw std::runtime_error("error writing " + tmp);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw std::runtime_error("cannot move " + tmp + " to " + path);
}

Packing read_lammps_data(const std::string& path) {
  std::ifstream f(path);
  if (!f)
    throw InputError("packing file", path, "a readable LAMMPS data file");
  Packing p;
  std::string line;
  std::size_t n = 0;
  while (std::getline(f, line)) {
    std::istringstream s(line);
    double a, b;
    std::string w1, w2;
    if (line.find(" atoms") != std::string::npos && !(line.find("atom types") != std::string::npos))
      s >> n;
    else if (line.find("xlo xhi") != std::string::npos && (s >> a >> b))
      p.box = b - a;
    else if (line.rfind("Atoms", 0) == 0) {
      std::getline(f, line);
      p.position.resize(n);
      for (std::size_t k = 0; k < n; ++k) {
        std::size_t id;
        int type;
        double d, rho;
        Vec3 x;
        f >> id >> type >> d >> rho >> x.x >> x.y >> x.z;
        if (!f || id < 1 || id > n)
          throw InputError("packing file", path, "a valid Atoms section");
        p.position[id - 1] = x;
        p.radius = 0.5 * d;
      }
    } else if (line.rfind("Velocities", 0) == 0) {
      std::getline(f, line);
      p.velocity.resize(n);
      for (std::size_t k = 0; k < n; ++k) {
        std::size_t id;
        Vec3 v, w;
        f >> id >> v.x >> v.y >> v.z >> w.x >> w.y >> w.z;
        if (!f || id < 1 || id > n)
          throw InputError("packing file", path, "a valid Velocities section");
        p.velocity[id - 1] = v;
      }
    }
  }
  if (p.position.empty())
    throw InputError("packing file", path, "a file with atoms");
  if (p.velocity.empty())
    p.velocity.assign(n, Vec3{});
  return p;
}

}  // namespace sandbridge::dem
