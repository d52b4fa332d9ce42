#include "dem/measure/measurement.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "dem/core/simulation.h"

namespace sandbridge::dem {

double sphere_intersection_volume(double r1, double r2, double d) {
  if (d >= r1 + r2)
    return 0.0;
  const double rmin = std::min(r1, r2);
  if (d <= std::abs(r1 - r2))
    return 4.0 / 3.0 * M_PI * rmin * rmin * rmin;
  // Two spherical caps: pi (r1 + r2 - d)^2 (d^2 + 2 d (r1 + r2) - 3 (r1 - r2)^2) / (12 d).
  const double h = r1 + r2 - d;
  return M_PI * h * h * (d * d + 2.0 * d * (r1 + r2) - 3.0 * (r1 - r2) * (r1 - r2)) / (12.0 * d);
}

Measurement measure(const Simulation& sim, const MeasurementSphere& region) {
  const ParticleSystem& p = sim.particles();
  const Domain& domain = sim.domain();
  Measurement m;
  const double v_region = 4.0 / 3.0 * M_PI * std::pow(region.radius, 3);
  double solid = 0.0, v_inside = 0.0;
  std::vector<char> inside(p.size(), 0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.is_removed(i))
      continue;
    const double d = norm(domain.minimum_image(p.position(i) - region.centre));
    solid += sphere_intersection_volume(region.radius, p.radius[i], d);
    if (d < region.radius) {
      inside[i] = 1;
      ++m.n_particles;
      v_inside += 4.0 / 3.0 * M_PI * std::pow(p.radius[i], 3);
    }
  }
  m.porosity = 1.0 - solid / v_region;
  std::array<double, 9> sum{};
  std::size_t contacts = 0;
  auto add = [&](std::size_t a, const Vec3& arm, const Vec3& f) {
    if (!inside[a])
      return;
    ++contacts;
    const double r[3] = {arm.x, arm.y, arm.z}, fv[3] = {f.x, f.y, f.z};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        sum[static_cast<std::size_t>(3 * i + j)] += r[i] * fv[j];
  };
  sim.for_each_contact(
      [&](std::size_t i, std::size_t j, const Vec3& point, const Vec3& force_on_i) {
        add(i, domain.minimum_image(point - p.position(i)), force_on_i);
        add(j, domain.minimum_image(point - p.position(j)), -force_on_i);
      });
  sim.for_each_wall_contact([&](std::size_t i, const Vec3& point, const Vec3& force_on_i) {
    add(i, point - p.position(i), force_on_i);
  });
  // Parallel bonds carry force too (Eq. 4.24 counts them; their moments are left out).
  const BondSet& bonds = sim.bonds();
  for (std::size_t b = 0; b < bonds.size(); ++b) {
    if (bonds.broken[b])
      continue;
    const std::uint32_t i = bonds.i[b], j = bonds.j[b];
    const Vec3 d = domain.minimum_image(p.position(j) - p.position(i));
    const double dist = norm(d);
    const Vec3 n = (1.0 / dist) * d;
    const double overlap = p.radius[i] + p.radius[j] - dist;
    const Vec3 f = bonds.state[b].fs - bonds.state[b].fn * n;
    const double ai = p.radius[i] - 0.5 * overlap, aj = p.radius[j] - 0.5 * overlap;
    if (inside[i])
      --contacts;  // a bond is not a contact for the coordination number
    if (inside[j])
      --contacts;
    add(i, ai * n, f);
    add(j, -aj * n, -f);
  }
  if (m.n_particles > 0) {
    m.coordination = static_cast<double>(contacts) / static_cast<double>(m.n_particles);
    const double scale = -(1.0 - m.porosity) / v_inside;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        m.stress[static_cast<std::size_t>(3 * i + j)] =
            0.5 * scale *
            (sum[static_cast<std::size_t>(3 * i + j)] + sum[static_cast<std::size_t>(3 * j + i)]);
  }
  return m;
}

}  // namespace sandbridge::dem
