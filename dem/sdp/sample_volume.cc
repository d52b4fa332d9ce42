#include "dem/sdp/sample_volume.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "dem/core/simulation.h"
#include "dem/measure/measurement.h"
#include "dem/sdp/water_element.h"

namespace sandbridge::dem::sdp {

namespace {

/// Solid volume of the grains inside `walls`: spheres less their lenses and wall caps (Eq. 4.69).
double solid_volume(const Simulation& sim, const std::vector<std::size_t>& walls) {
  const std::vector<Wall>& w = sim.walls();
  const ParticleSystem& p = sim.particles();
  double spheres = 0.0, lenses = 0.0, caps = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.is_removed(i))
      continue;
    spheres += 4.0 / 3.0 * M_PI * std::pow(p.radius[i], 3);  // Eq. 4.70
    for (std::size_t k : walls) {
      const double h = std::min(w[k].contact(p.position(i), p.radius[i]).overlap, p.radius[i]);
      if (h > 0.0)
        caps += M_PI * h * h / 3.0 * (3.0 * p.radius[i] - h);  // Eq. 4.73
    }
  }
  // Each lens once per pair (Eq. 4.71 gives each particle half of it).
  sim.neighbors().for_each_pair([&](std::uint32_t i, std::uint32_t j, std::uint8_t s, const Vec3&) {
    const double d = norm(p.position(j) + sim.domain().shift_vector(s) - p.position(i));
    if (d < p.radius[i] + p.radius[j])
      lenses += sphere_intersection_volume(p.radius[i], p.radius[j], d);  // Eq. 4.11, 4.72
  });
  return spheres - lenses - caps;
}

}  // namespace

SampleVolumes box_sample_volumes(const Simulation& sim, std::size_t first) {
  const std::vector<Wall>& w = sim.walls();
  if (first + 6 > w.size())
    throw std::invalid_argument("box_sample_volumes: the six box walls are missing");
  SampleVolumes v;
  v.total = (w[first + 1].point.x - w[first].point.x) *
            (w[first + 3].point.y - w[first + 2].point.y) *
            (w[first + 5].point.z - w[first + 4].point.z);  // Eq. 4.68
  v.solid = solid_volume(sim, {first, first + 1, first + 2, first + 3, first + 4, first + 5});
  return v;
}

SampleVolumes vessel_sample_volumes(const Simulation& sim, const VesselWalls& walls) {
  if (walls.shape == VesselShape::box)
    return box_sample_volumes(sim, walls.first);
  std::vector<std::size_t> faces{walls.bottom, walls.top, walls.outer};
  if (walls.has_inner())
    faces.push_back(walls.inner);
  SampleVolumes v;
  v.total = vessel_volume(sim, walls);  // Eq. 4.68 for the cylinder
  v.solid = solid_volume(sim, faces);
  return v;
}

VoidChangePressure pore_pressure_from_volumes(const SampleVolumes& before,
                                              const SampleVolumes& after, double c_w) {
  VoidChangePressure u;
  u.linear = pore_pressure_from_void_change(
      void_volume_reduction(before.total, before.porosity(), after.total, after.porosity()), c_w,
      before.porosity(), before.total);
  u.exact = pore_pressure_exact(1.0 / c_w, before.voids(), after.voids());
  return u;
}

}  // namespace sandbridge::dem::sdp
