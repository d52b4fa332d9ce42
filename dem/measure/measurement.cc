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
  measure_inside(sim, inside, v_inside, m);
  return m;
}

void for_each_contact_force(
    const Simulation& sim,
    const std::function<void(std::size_t, const Vec3&, const Vec3&, bool)>& f) {
  const ParticleSystem& p = sim.particles();
  const Domain& domain = sim.domain();
  sim.for_each_contact(
      [&](std::size_t i, std::size_t j, const Vec3& point, const Vec3& force_on_i) {
        f(i, domain.minimum_image(point - p.position(i)), force_on_i, false);
        f(j, domain.minimum_image(point - p.position(j)), -force_on_i, false);
      });
  sim.for_each_wall_contact([&](std::size_t i, const Vec3& point, const Vec3& force_on_i) {
    f(i, point - p.position(i), force_on_i, false);
  });
  const BondSet& bonds = sim.bonds();
  for (std::size_t b = 0; b < bonds.size(); ++b) {
    if (bonds.broken[b])
      continue;
    const std::uint32_t i = bonds.i[b], j = bonds.j[b];
    const Vec3 d = domain.minimum_image(p.position(j) - p.position(i));
    const double dist = norm(d);
    const Vec3 n = (1.0 / dist) * d;
    const double overlap = p.radius[i] + p.radius[j] - dist;
    const Vec3 force_on_i = bonds.state[b].fs - bonds.state[b].fn * n;
    f(i, (p.radius[i] - 0.5 * overlap) * n, force_on_i, true);
    f(j, -(p.radius[j] - 0.5 * overlap) * n, -force_on_i, true);
  }
}

void measure_inside(const Simulation& sim, const std::vector<char>& inside, double v_inside,
                    Measurement& m) {
  const ParticleSystem& p = sim.particles();
  const Domain& domain = sim.domain();
  std::array<double, 9> sum{};
  std::size_t contacts = 0;
  // Parallel bonds carry force too (Eq. 4.24 counts them; their moments are left out), but a
  // bond is not a contact for the coordination number.
  for_each_contact_force(sim, [&](std::size_t a, const Vec3& arm, const Vec3& f, bool bond) {
    if (!inside[a])
      return;
    if (!bond)
      ++contacts;
    const double r[3] = {arm.x, arm.y, arm.z}, fv[3] = {f.x, f.y, f.z};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        sum[static_cast<std::size_t>(3 * i + j)] += r[i] * fv[j];
  });
  if (m.n_particles > 0) {
    m.coordination = static_cast<double>(contacts) / static_cast<double>(m.n_particles);
    const double scale = -(1.0 - m.porosity) / v_inside;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        m.stress[static_cast<std::size_t>(3 * i + j)] =
            0.5 * scale *
            (sum[static_cast<std::size_t>(3 * i + j)] + sum[static_cast<std::size_t>(3 * j + i)]);
  }
  // Positions as seen from the first particle inside, so that periodic images stay together.
  std::vector<Vec3> points, velocities;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (inside[i]) {
      const Vec3 ref = points.empty() ? p.position(i) : points.front();
      points.push_back(ref + domain.minimum_image(p.position(i) - ref));
      velocities.push_back(p.velocity(i));
    }
  const GradientFit fit = fit_gradient(points, velocities);
  if (fit.defined)
    m.strain_rate = fit.symmetric();
}

std::array<double, 9> GradientFit::symmetric() const {
  std::array<double, 9> s{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      s[static_cast<std::size_t>(3 * i + j)] =
          0.5 * (gradient[static_cast<std::size_t>(3 * i + j)] +
                 gradient[static_cast<std::size_t>(3 * j + i)]);
  return s;
}

std::array<double, 9> GradientFit::skew() const {
  std::array<double, 9> s{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      s[static_cast<std::size_t>(3 * i + j)] =
          0.5 * (gradient[static_cast<std::size_t>(3 * i + j)] -
                 gradient[static_cast<std::size_t>(3 * j + i)]);
  return s;
}

GradientFit fit_gradient(const std::vector<Vec3>& points, const std::vector<Vec3>& values) {
  GradientFit fit;
  const std::size_t n = points.size();
  if (n < 4 || values.size() != n)
    return fit;
  Vec3 x_mean, v_mean;
  for (std::size_t k = 0; k < n; ++k) {
    x_mean += points[k];
    v_mean += values[k];
  }
  x_mean = (1.0 / static_cast<double>(n)) * x_mean;
  v_mean = (1.0 / static_cast<double>(n)) * v_mean;
  // Normal equations of min sum |v_p - v_mean - G (x_p - x_mean)|^2: G M = B with
  // M = sum dx dx^T, B = sum dv dx^T.
  double m[3][3] = {}, b[3][3] = {};
  for (std::size_t k = 0; k < n; ++k) {
    const Vec3 dx = points[k] - x_mean, dv = values[k] - v_mean;
    const double x[3] = {dx.x, dx.y, dx.z}, v[3] = {dv.x, dv.y, dv.z};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        m[i][j] += x[i] * x[j];
        b[i][j] += v[i] * x[j];
      }
  }
  // M^-1 from its adjugate. Points in one plane (or line) leave M singular: no gradient across.
  double adj[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const int i1 = (j + 1) % 3, i2 = (j + 2) % 3, j1 = (i + 1) % 3, j2 = (i + 2) % 3;
      adj[i][j] = m[i1][j1] * m[i2][j2] - m[i1][j2] * m[i2][j1];
    }
  const double det = m[0][0] * adj[0][0] + m[0][1] * adj[1][0] + m[0][2] * adj[2][0];
  const double scale = (m[0][0] + m[1][1] + m[2][2]) / 3.0;
  if (!(scale > 0.0) || !(det > 1.0e-12 * scale * scale * scale))
    return fit;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double g = 0.0;
      for (int k = 0; k < 3; ++k)
        g += b[i][k] * adj[k][j];
      fit.gradient[static_cast<std::size_t>(3 * i + j)] = g / det;
    }
  fit.defined = true;
  return fit;
}

}  // namespace sandbridge::dem
