#include "dem/packing/box_sample.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "dem/core/memory_estimate.h"
#include "dem/core/parameters.h"
#include "dem/core/simulation.h"
#include "dem/packing/size_distribution.h"

namespace sandbridge::dem {

void BoxConsolidationParameters::declare_parameters(ParameterSchema& s) {
  s.enter_subsection("Sample");
  s.declare_real("box size", 9e-3, 1e-6, 100.0, "m", "Side of the initial cubic box.");
  s.declare_integer("number of particles", 500, 1, 100000000, "Spheres placed in the box.");
  s.declare_real("radius min", 0.4e-3, 1e-9, 1.0, "m", "Smallest sphere radius (uniform).");
  s.declare_real("radius max", 0.5e-3, 1e-9, 1.0, "m", "Largest sphere radius (uniform).");
  s.declare_real("density", 2650.0, 1.0, 1e5, "kg/m^3", "Grain density.");
  s.declare_integer("seed", 1, 0, 2147483647, "Seed of the random placement.");
  s.leave_subsection();
  s.enter_subsection("Walls");
  s.declare_real("stiffness", 1.0e6, 0.0, 1.0e15, "N/m",
                 "Wall normal stiffness, in series with the particle's (Eq. 4.9); 0 is rigid.");
  s.declare_real("friction", 0.0, 0.0, 10.0, "1", "Wall friction coefficient.");
  s.leave_subsection();
  s.enter_subsection("Consolidation");
  s.declare_real("target stress x", 2.0e5, 0.0, 1.0e10, "Pa", "Target stress on the x walls.");
  s.declare_real("target stress y", 2.0e5, 0.0, 1.0e10, "Pa", "Target stress on the y walls.");
  s.declare_real("target stress z", 2.0e5, 0.0, 1.0e10, "Pa", "Target stress on the z walls.");
  s.leave_subsection();
  EquilibriumParameters::declare_parameters(s);
}

void BoxConsolidationParameters::parse_parameters(const ParameterValues& v_in) {
  ParameterValues v = v_in;
  v.enter_subsection("Sample");
  const double l = v.get_real("box size");
  sample.lower = {0, 0, 0};
  sample.upper = {l, l, l};
  sample.n_particles = static_cast<std::size_t>(v.get_integer("number of particles"));
  sample.radius_min = v.get_real("radius min");
  sample.radius_max = v.get_real("radius max");
  sample.density = v.get_real("density");
  sample.seed = static_cast<std::uint64_t>(v.get_integer("seed"));
  if (!(sample.radius_max >= sample.radius_min))
    throw InputError("Sample/radius max", std::to_string(sample.radius_max),
                     ">= Sample/radius min");
  if (!(2.0 * sample.radius_max < l))
    throw InputError("Sample/box size", std::to_string(l), "larger than the largest diameter");
  check_box_sample(sample, "Sample/number of particles");
  v.leave_subsection();
  v.enter_subsection("Walls");
  wall_stiffness = v.get_real("stiffness");
  wall_friction = v.get_real("friction");
  v.leave_subsection();
  v.enter_subsection("Consolidation");
  target_stress = {v.get_real("target stress x"), v.get_real("target stress y"),
                   v.get_real("target stress z")};
  equilibrium.parse_parameters(v_in);
}

double expected_solid_fraction(const BoxSampleRequest& q) {
  const Vec3 L = q.upper - q.lower;
  return static_cast<double>(q.n_particles) *
         SizeDistribution::uniform(q.radius_min, q.radius_max).mean_grain_volume() /
         (L.x * L.y * L.z);
}

void check_box_sample(const BoxSampleRequest& q, const std::string& count_parameter) {
  if (!(q.radius_min > 0.0 && q.radius_max >= q.radius_min))
    throw InputError("radius range",
                     std::to_string(q.radius_min) + " .. " + std::to_string(q.radius_max),
                     "0 < min <= max");
  const double fraction = expected_solid_fraction(q);
  if (fraction > kRandomCloseSolidFraction) {
    char b[160];
    std::snprintf(b, sizeof b,
                  "a count whose grains fill at most %.2f of the box (random close packing; "
                  "random placement jams near 0.38): these fill %.3g",
                  kRandomCloseSolidFraction, fraction);
    throw InputError(count_parameter, std::to_string(q.n_particles), b);
  }
  require_memory_for_particles(count_parameter, std::to_string(q.n_particles),
                               static_cast<double>(q.n_particles));
}

void add_random_spheres_in_box(Simulation& sim, const BoxSampleRequest& q) {
  check_box_sample(q, "number of particles");
  const Vec3 L = q.upper - q.lower;
  // Cells at least one diameter wide, so that an overlap can only be with a grain of the 27
  // cells around; and about one cell a grain, so that the grid grows with the grains and not
  // with the box (a 1 m box of 500 grains of 1 mm would otherwise ask for 1e9 cells).
  const double cell =
      std::max(2.0 * q.radius_max, std::cbrt(L.x * L.y * L.z / static_cast<double>(q.n_particles)));
  const int nx = std::max(1, static_cast<int>(L.x / cell)),
            ny = std::max(1, static_cast<int>(L.y / cell)),
            nz = std::max(1, static_cast<int>(L.z / cell));
  std::vector<std::vector<std::uint32_t>> cells(static_cast<std::size_t>(nx) * ny * nz);
  std::vector<Vec3> pos;
  std::vector<double> rad;
  std::mt19937_64 rng(q.seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto cell_of = [&](const Vec3& p, int& cx, int& cy, int& cz) {
    cx = std::min(nx - 1, std::max(0, static_cast<int>((p.x - q.lower.x) / (L.x / nx))));
    cy = std::min(ny - 1, std::max(0, static_cast<int>((p.y - q.lower.y) / (L.y / ny))));
    cz = std::min(nz - 1, std::max(0, static_cast<int>((p.z - q.lower.z) / (L.z / nz))));
  };
  double solid = 0.0;
  std::size_t attempts = 0;
  while (pos.size() < q.n_particles) {
    if (++attempts > 500 * q.n_particles + 1000) {
      char b[128];
      std::snprintf(b, sizeof b, "%zu particles (solid fraction %.3f reached)", pos.size(),
                    solid / (L.x * L.y * L.z));
      throw InputError("number of particles", std::to_string(q.n_particles),
                       std::string("at most what fits without overlap: ") + b);
    }
    const double r = q.radius_min + (q.radius_max - q.radius_min) * u(rng);
    const Vec3 p{q.lower.x + r + (L.x - 2 * r) * u(rng), q.lower.y + r + (L.y - 2 * r) * u(rng),
                 q.lower.z + r + (L.z - 2 * r) * u(rng)};
    int cx, cy, cz;
    cell_of(p, cx, cy, cz);
    bool free = true;
    for (int dz = -1; dz <= 1 && free; ++dz)
      for (int dy = -1; dy <= 1 && free; ++dy)
        for (int dx = -1; dx <= 1 && free; ++dx) {
          const int kx = cx + dx, ky = cy + dy, kz = cz + dz;
          if (kx < 0 || ky < 0 || kz < 0 || kx >= nx || ky >= ny || kz >= nz)
            continue;
          for (std::uint32_t o : cells[(static_cast<std::size_t>(kz) * ny + ky) * nx + kx]) {
            const double s = r + rad[o];
            if (norm2(pos[o] - p) < s * s) {
              free = false;
              break;
            }
          }
        }
    if (!free)
      continue;
    cells[(static_cast<std::size_t>(cz) * ny + cy) * nx + cx].push_back(
        static_cast<std::uint32_t>(pos.size()));
    pos.push_back(p);
    rad.push_back(r);
    solid += 4.0 / 3.0 * M_PI * r * r * r;
  }
  for (std::size_t i = 0; i < pos.size(); ++i)
    sim.add_particle(pos[i], rad[i], q.density);
}

std::size_t add_box_walls(Simulation& sim, const Vec3& lo, const Vec3& hi, double stiffness,
                          double friction) {
  const std::size_t first = sim.walls().size();
  const Vec3 L = hi - lo;
  const Wall faces[6] = {
      Wall::plane(lo, {1, 0, 0}, L.y * L.z), Wall::plane(hi, {-1, 0, 0}, L.y * L.z),
      Wall::plane(lo, {0, 1, 0}, L.x * L.z), Wall::plane(hi, {0, -1, 0}, L.x * L.z),
      Wall::plane(lo, {0, 0, 1}, L.x * L.y), Wall::plane(hi, {0, 0, -1}, L.x * L.y)};
  for (Wall w : faces) {
    w.stiffness = stiffness;
    w.friction = friction;
    sim.walls().push_back(w);
  }
  return first;
}

ConsolidationResult consolidate_box(Simulation& sim, std::size_t first, const Vec3& target,
                                    double stress_tolerance, double force_tolerance,
                                    long max_steps) {
  std::vector<Wall>& walls = sim.walls();
  const double t[3] = {target.x, target.y, target.z};
  for (int k = 0; k < 6; ++k) {
    Wall& w = walls[first + static_cast<std::size_t>(k)];
    w.servo = true;
    w.target_stress = t[k / 2];
  }
  ConsolidationResult r;
  const long check_every = 100;
  for (long s = 0; s < max_steps; s += check_every) {
    // Areas follow the walls: each face spans the other two extents.
    const double ex = walls[first + 1].point.x - walls[first].point.x;
    const double ey = walls[first + 3].point.y - walls[first + 2].point.y;
    const double ez = walls[first + 5].point.z - walls[first + 4].point.z;
    walls[first].area = walls[first + 1].area = ey * ez;
    walls[first + 2].area = walls[first + 3].area = ex * ez;
    walls[first + 4].area = walls[first + 5].area = ex * ey;
    sim.step(check_every);
    r.steps = s + check_every;
    bool stresses_ok = true;
    for (int k = 0; k < 6; ++k) {
      r.wall_stress[static_cast<std::size_t>(k)] =
          walls[first + static_cast<std::size_t>(k)].stress();
      if (std::abs(r.wall_stress[static_cast<std::size_t>(k)] - t[k / 2]) >
          stress_tolerance * std::abs(t[k / 2]))
        stresses_ok = false;
    }
    r.unbalanced_force_ratio = sim.unbalanced_force_ratio();
    if (stresses_ok && r.unbalanced_force_ratio < force_tolerance) {
      r.converged = true;
      break;
    }
  }
  return r;
}

}  // namespace sandbridge::dem
