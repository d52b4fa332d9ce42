#include "dem/packing/radius_expansion.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "dem/core/memory_estimate.h"
#include "dem/core/scoped_friction.h"
#include "dem/core/simulation.h"
#include "dem/measure/measurement.h"
#include "dem/packing/box_sample.h"

namespace sandbridge::dem {

namespace {

/// The walls of a simulation seen read-only (Simulation offers only the mutable accessor).
const std::vector<Wall>& walls_of(const Simulation& sim) {
  return const_cast<Simulation&>(sim).walls();
}

double sphere_volume(double r) {
  return 4.0 / 3.0 * M_PI * r * r * r;
}

/// A random centre for a sphere of radius r wholly inside the vessel.
Vec3 random_centre(const Vessel& v, double r, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (v.shape == VesselShape::box) {
    const Vec3 l = v.upper - v.lower;
    return {v.lower.x + r + (l.x - 2 * r) * u(rng), v.lower.y + r + (l.y - 2 * r) * u(rng),
            v.lower.z + r + (l.z - 2 * r) * u(rng)};
  }
  const double r_in = v.shape == VesselShape::hollow_cylinder ? v.inner_radius + r : 0.0;
  const double r_out = v.outer_radius - r;
  // Uniform in area: rho^2 uniform between the bounds.
  const double rho = std::sqrt(r_in * r_in + (r_out * r_out - r_in * r_in) * u(rng));
  const double theta = 2.0 * M_PI * u(rng);
  return {rho * std::cos(theta), rho * std::sin(theta), r + (v.height - 2 * r) * u(rng)};
}

VesselWalls add_vessel_walls(Simulation& sim, const Vessel& v, double stiffness) {
  VesselWalls w;
  w.shape = v.shape;
  w.first = sim.walls().size();
  if (v.shape == VesselShape::box) {
    add_box_walls(sim, v.lower, v.upper, stiffness, 0.0);
    w.bottom = w.first + 4;
    w.top = w.first + 5;
    w.outer = w.first;
    return w;
  }
  const double area = M_PI * (v.outer_radius * v.outer_radius - v.inner_radius * v.inner_radius);
  std::vector<Wall> walls = {Wall::plane({0, 0, 0}, {0, 0, 1}, area),
                             Wall::plane({0, 0, v.height}, {0, 0, -1}, area),
                             Wall::cylinder({0, 0, 0}, {0, 0, 1}, v.outer_radius, v.height, true)};
  walls[0].name = "bottom platen";
  walls[1].name = "top platen";
  walls[2].name = "outer cylinder";
  if (v.shape == VesselShape::hollow_cylinder) {
    walls.push_back(Wall::cylinder({0, 0, 0}, {0, 0, 1}, v.inner_radius, v.height, false));
    walls.back().name = "inner cylinder";
  }
  for (Wall& wall : walls) {
    wall.stiffness = stiffness;
    sim.walls().push_back(wall);
  }
  w.bottom = w.first;
  w.top = w.first + 1;
  w.outer = w.first + 2;
  if (v.shape == VesselShape::hollow_cylinder)
    w.inner = w.first + 3;
  return w;
}

/// Mean normal stress on the vessel's walls (Pa), area-weighted.
double mean_wall_stress(const Simulation& sim, const VesselWalls& w) {
  const auto& walls = walls_of(sim);
  const std::size_t n = w.shape == VesselShape::box ? 6 : (w.has_inner() ? 4 : 3);
  double force = 0.0, area = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const Wall& wall = walls[w.first + k];
    const double a =
        wall.shape == WallShape::plane ? wall.area : 2.0 * M_PI * wall.radius * wall.height;
    force += wall.normal_force;
    area += a;
  }
  return area > 0.0 ? force / area : 0.0;
}

/// Porosity counting each point of space once: the grains' volume less their pairwise lens
/// overlaps and the caps cut off by walls (triple overlaps, negligible at small overlaps, are
/// not subtracted back).
double porosity_without_overlaps(const Simulation& sim, const VesselWalls& w) {
  const ParticleSystem& p = sim.particles();
  double solid = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!p.is_removed(i))
      solid += sphere_volume(p.radius[i]);
  sim.for_each_contact([&](std::size_t i, std::size_t j, const Vec3&, const Vec3&) {
    solid -=
        sphere_intersection_volume(p.radius[i], p.radius[j], norm(p.position(j) - p.position(i)));
  });
  for (const Wall& wall : walls_of(sim))
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p.is_removed(i))
        continue;
      const double h = std::min(wall.contact(p.position(i), p.radius[i]).overlap, p.radius[i]);
      if (h > 0.0)
        solid -= M_PI * h * h * (3.0 * p.radius[i] - h) / 3.0;  // cap cut by the wall's plane
    }
  return 1.0 - solid / vessel_volume(sim, w);
}

/// Cycles in chunks until the unbalanced force ratio is below the tolerance; returns the steps.
long cycle_to_equilibrium(Simulation& sim, double tolerance, long max_steps) {
  const long chunk = 100;
  long steps = 0;
  while (steps < max_steps) {
    sim.step(chunk);
    steps += chunk;
    if (sim.unbalanced_force_ratio() < tolerance)
      break;
  }
  return steps;
}

}  // namespace

double Vessel::volume() const {
  if (shape == VesselShape::box) {
    const Vec3 l = upper - lower;
    return l.x * l.y * l.z;
  }
  const double r_in = shape == VesselShape::hollow_cylinder ? inner_radius : 0.0;
  return M_PI * (outer_radius * outer_radius - r_in * r_in) * height;
}

void Vessel::check(double r_max) const {
  const double d = 2.0 * r_max;
  if (shape == VesselShape::box) {
    const Vec3 l = upper - lower;
    if (!(l.x > d && l.y > d && l.z > d))
      throw InputError("Packing/box size", format_number(std::min({l.x, l.y, l.z})),
                       "larger than the largest grain diameter " + format_number(d) + " m");
    return;
  }
  if (!(height > d))
    throw InputError("Packing/height", format_number(height),
                     "larger than the largest grain diameter " + format_number(d) + " m");
  if (shape == VesselShape::hollow_cylinder && !(inner_radius > 0.0))
    throw InputError("Packing/inner radius", format_number(inner_radius),
                     "> 0 m for a hollow cylinder");
  const double r_in = shape == VesselShape::hollow_cylinder ? inner_radius : 0.0;
  if (!(outer_radius - r_in > d))
    throw InputError("Packing/outer radius", format_number(outer_radius),
                     "larger than the inner radius (" + format_number(r_in) +
                         " m) plus the largest grain diameter " + format_number(d) + " m");
}

void RadiusExpansionParameters::declare_parameters(ParameterSchema& s) {
  s.enter_subsection("Packing");
  s.declare_selection("vessel", "cylinder", {"cylinder", "hollow cylinder", "box"},
                      "Shape of the vessel the grains are packed in; cylinders stand on the z "
                      "axis between two platens.");
  s.declare_real("outer radius", 10.0e-3, 1e-6, 100.0, "m", "Outer radius of a cylinder.");
  s.declare_real("inner radius", 0.0, 0.0, 100.0, "m",
                 "Inner radius of a hollow cylinder (ignored for a full cylinder).");
  s.declare_real("height", 20.0e-3, 1e-6, 100.0, "m", "Height of a cylinder (platen distance).");
  s.declare_real("box size x", 10.0e-3, 1e-6, 100.0, "m", "Box length along x.");
  s.declare_real("box size y", 10.0e-3, 1e-6, 100.0, "m", "Box length along y.");
  s.declare_real("box size z", 10.0e-3, 1e-6, 100.0, "m", "Box length along z.");
  SizeDistribution::declare_parameters(s);
  s.declare_real("density", 2650.0, 1.0, 1e5, "kg/m^3", "Grain density.");
  s.declare_real("target porosity", 0.4, 0.0, 0.99, "1",
                 "Porosity 1 - sum V_p / V the grains are drawn for and expanded to.");
  s.declare_integer("seed", 1, 0, 2147483647, "Seed of the grain sizes and positions.");
  s.declare_real("initial size fraction", 0.5, 0.01, 1.0, "1",
                 "Grains are placed at this fraction of their radius, then expanded.");
  s.declare_integer("expansion stages", 10, 1, 10000, "Growth stages to the full size.");
  s.declare_integer("steps per stage", 500, 1, 100000000, "Cycles after each growth stage.");
  s.declare_real("packing friction", 0.0, 0.0, 10.0, "1",
                 "Grain friction while packing (a low value packs densely) and, in the "
                 "calibration, while consolidating before bonding; the contact friction is "
                 "restored afterwards.");
  s.declare_real("wall stiffness", 0.0, 0.0, 1.0e15, "N/m",
                 "Normal stiffness of the vessel walls, in series with the grain's (Eq. 4.9); 0 "
                 "means rigid.");
  s.declare_real("unbalanced force tolerance", 0.01, 1e-6, 1.0, "1",
                 "Mean unbalanced force over mean contact force at equilibrium (1 % as the "
                 "thesis).");
  s.declare_integer("max equilibrium steps", 20000, 1, 1000000000,
                    "Steps allowed to reach equilibrium after the expansion.");
  s.leave_subsection();
}

void RadiusExpansionParameters::parse_parameters(const ParameterValues& v_in) {
  ParameterValues v = v_in;
  v.enter_subsection("Packing");
  const std::string shape = v.get_text("vessel");
  vessel.shape = shape == "box"               ? VesselShape::box
                 : shape == "hollow cylinder" ? VesselShape::hollow_cylinder
                                              : VesselShape::cylinder;
  vessel.outer_radius = v.get_real("outer radius");
  vessel.inner_radius = v.get_real("inner radius");
  vessel.height = v.get_real("height");
  vessel.lower = {0, 0, 0};
  vessel.upper = {v.get_real("box size x"), v.get_real("box size y"), v.get_real("box size z")};
  sizes.parse_parameters(v);
  density = v.get_real("density");
  target_porosity = v.get_real("target porosity");
  seed = static_cast<std::uint64_t>(v.get_integer("seed"));
  initial_size_fraction = v.get_real("initial size fraction");
  expansion_stages = static_cast<int>(v.get_integer("expansion stages"));
  steps_per_stage = v.get_integer("steps per stage");
  friction = v.get_real("packing friction");
  wall_stiffness = v.get_real("wall stiffness");
  force_tolerance = v.get_real("unbalanced force tolerance");
  max_equilibrium_steps = v.get_integer("max equilibrium steps");
  vessel.check(sizes.largest_radius());
  if (!(target_porosity > 0.0 && target_porosity < 1.0))
    throw InputError("Packing/target porosity", format_number(target_porosity), "in (0, 1)");
  sizes.check("Packing/");
  // The vessel's size is what sets the count (through the porosity and the grain sizes).
  const bool box = vessel.shape == VesselShape::box;
  require_memory_for_particles(box ? "Packing/box size x" : "Packing/outer radius",
                               format_number(box ? vessel.upper.x : vessel.outer_radius),
                               expected_particle_count());
}

double RadiusExpansionParameters::expected_particle_count() const {
  return (1.0 - target_porosity) * vessel.volume() / sizes.mean_grain_volume();
}

void scale_radii(Simulation& sim, double factor) {
  ParticleSystem& p = sim.particles();
  const double f2 = factor * factor, f3 = f2 * factor;
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.radius[i] *= factor;
    p.mass[i] *= f3;
    p.inv_mass[i] /= f3;
    p.inv_inertia[i] /= f3 * f2;  // I = 2/5 m R^2
    p.stiffness[i] *= factor;     // k = 4 R E_c (Eq. 4.31)
  }
  sim.setup();  // the neighbour cutoff and the critical time step follow the radii
}

double vessel_volume(const Simulation& sim, const VesselWalls& w) {
  const auto& walls = walls_of(sim);
  if (w.shape == VesselShape::box) {
    const Wall* f = &walls[w.first];
    return (f[1].point.x - f[0].point.x) * (f[3].point.y - f[2].point.y) *
           (f[5].point.z - f[4].point.z);
  }
  const double r_out = walls[w.outer].radius;
  const double r_in = w.has_inner() ? walls[w.inner].radius : 0.0;
  return M_PI * (r_out * r_out - r_in * r_in) * (walls[w.top].point.z - walls[w.bottom].point.z);
}

double vessel_porosity(const Simulation& sim, const VesselWalls& w) {
  const ParticleSystem& p = sim.particles();
  double solid = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!p.is_removed(i))
      solid += sphere_volume(p.radius[i]);
  return 1.0 - solid / vessel_volume(sim, w);
}

PackingResult pack_by_radius_expansion(Simulation& sim, const RadiusExpansionParameters& q) {
  q.sizes.check("Packing/");
  q.vessel.check(q.sizes.largest_radius());
  std::mt19937_64 rng(q.seed);
  // Grain sizes first, until their volume is the solid volume of the target porosity.
  const double solid_target = (1.0 - q.target_porosity) * q.vessel.volume();
  std::vector<double> radii;
  for (double solid = 0.0; solid < solid_target;) {
    radii.push_back(q.sizes.sample_radius(rng));
    solid += sphere_volume(radii.back());
  }
  const double s0 = q.initial_size_fraction;
  for (double r : radii)
    sim.add_particle(random_centre(q.vessel, s0 * r, rng), s0 * r, q.density);
  PackingResult out;
  out.n_particles = radii.size();
  out.target_porosity = q.target_porosity;
  out.walls = add_vessel_walls(sim, q.vessel, q.wall_stiffness);

  {
    const ScopedFriction expansion_friction(sim, q.friction);
    sim.setup();
    // Growth in equal ratios from s0 to 1, cycling after each stage. The grains a stage pushes
    // apart may fly faster than any loading moves them: the blow-up watch checks finiteness only.
    const ScopedStepLengthWatch growth(sim, false);
    const double ratio = std::pow(1.0 / s0, 1.0 / q.expansion_stages);
    for (int stage = 0; stage < q.expansion_stages; ++stage) {
      scale_radii(sim, stage + 1 == q.expansion_stages
                           ? 1.0 / (s0 * std::pow(ratio, q.expansion_stages - 1))
                           : ratio);
      sim.step(q.steps_per_stage);
      out.steps += q.steps_per_stage;
    }
    out.steps += cycle_to_equilibrium(sim, q.force_tolerance, q.max_equilibrium_steps);
  }
  out.unbalanced_force_ratio = sim.unbalanced_force_ratio();
  out.mean_wall_stress = mean_wall_stress(sim, out.walls);
  // The grains fill the vessel at the nominal target porosity by construction; whether the
  // packing really reaches it shows in the overlaps it needs: the porosity counting each point
  // once must agree with the nominal one.
  out.porosity = porosity_without_overlaps(sim, out.walls);
  const double porosity_tolerance = 0.005;
  out.target_reached = std::abs(out.porosity - q.target_porosity) <= porosity_tolerance;
  if (!out.target_reached)
    out.message = "target porosity " + format_number(q.target_porosity) +
                  " not reached: the grains overlap so much that the porosity counting each "
                  "point once is " +
                  format_number(out.porosity) + " (mean wall stress " +
                  format_number(out.mean_wall_stress) + " Pa)";
  return out;
}

void update_vessel_wall_areas(Simulation& sim, const VesselWalls& w) {
  auto& walls = sim.walls();
  if (w.shape == VesselShape::box)
    return;  // consolidate_box keeps its own areas
  const double h = walls[w.top].point.z - walls[w.bottom].point.z;
  const double r_out = walls[w.outer].radius;
  const double r_in = w.has_inner() ? walls[w.inner].radius : 0.0;
  walls[w.bottom].area = walls[w.top].area = M_PI * (r_out * r_out - r_in * r_in);
  walls[w.outer].height = h;
  if (w.has_inner())
    walls[w.inner].height = h;
}

namespace {

/// Cycles with the walls in `servo` driven to their target stresses (Pa) until each is within
/// stress_tolerance of it and the unbalanced force ratio is below force_tolerance, or max_steps.
CylinderConsolidationResult servo_cylinder_walls(
    Simulation& sim, const VesselWalls& w, const std::vector<std::pair<std::size_t, double>>& servo,
    double stress_tolerance, double force_tolerance, long max_steps) {
  auto& walls = sim.walls();
  for (const auto& [k, target] : servo) {
    walls[k].servo = true;
    walls[k].target_stress = target;
  }
  const auto within = [&](double value, double target) {
    return std::abs(value - target) <= stress_tolerance * std::max(std::abs(target), 1.0);
  };
  CylinderConsolidationResult r;
  const long check_every = 100;
  for (long s = 0; s < max_steps; s += check_every) {
    update_vessel_wall_areas(sim, w);
    sim.step(check_every);
    r.steps = s + check_every;
    r.axial_stress = 0.5 * (walls[w.bottom].stress() + walls[w.top].stress());
    r.radial_stress = walls[w.outer].stress();
    r.inner_stress = w.has_inner() ? walls[w.inner].stress() : 0.0;
    bool ok = true;
    for (const auto& [k, target] : servo)
      ok = ok && within(walls[k].stress(), target);
    r.unbalanced_force_ratio = sim.unbalanced_force_ratio();
    if (ok && r.unbalanced_force_ratio < force_tolerance) {
      r.converged = true;
      break;
    }
  }
  update_vessel_wall_areas(sim, w);
  return r;
}

}  // namespace

CylinderConsolidationResult consolidate_cylinder(Simulation& sim, const VesselWalls& w,
                                                 double radial_stress, double axial_stress,
                                                 double stress_tolerance, double force_tolerance,
                                                 long max_steps) {
  std::vector<std::pair<std::size_t, double>> servo = {
      {w.bottom, axial_stress}, {w.top, axial_stress}, {w.outer, radial_stress}};
  if (w.has_inner())
    servo.emplace_back(w.inner, radial_stress);
  return servo_cylinder_walls(sim, w, servo, stress_tolerance, force_tolerance, max_steps);
}

CylinderConsolidationResult compress_cylinder_axially(Simulation& sim, const VesselWalls& w,
                                                      double axial_stress, double stress_tolerance,
                                                      double force_tolerance, long max_steps) {
  for (std::size_t k : {w.outer, w.inner}) {
    if (k >= sim.walls().size())
      continue;
    sim.walls()[k].servo = false;
    sim.walls()[k].radial_velocity = 0.0;
  }
  return servo_cylinder_walls(sim, w, {{w.bottom, axial_stress}, {w.top, axial_stress}},
                              stress_tolerance, force_tolerance, max_steps);
}

}  // namespace sandbridge::dem
