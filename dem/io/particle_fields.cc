#include "dem/io/particle_fields.h"

#include <cmath>

#include "dem/core/simulation.h"
#include "dem/measure/measurement.h"

namespace sandbridge::dem {

PointFields particle_fields(const Simulation& sim) {
  const ParticleSystem& p = sim.particles();
  const std::size_t n = p.size();
  std::vector<double> force_sum(n, 0.0), moment_sum(9 * n, 0.0), bonded(n, 0.0);
  // arm = contact point - particle centre; f = force on the particle.
  for_each_contact_force(sim, [&](std::size_t a, const Vec3& arm, const Vec3& f, bool bond) {
    force_sum[a] += norm(f);
    const double r[3] = {arm.x, arm.y, arm.z}, fv[3] = {f.x, f.y, f.z};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        moment_sum[9 * a + static_cast<std::size_t>(3 * i + j)] += r[i] * fv[j];
    if (bond)
      bonded[a] += 1.0;
  });
  PointFields fields;
  std::vector<double>& stress = fields.tensors["stress"];
  std::vector<double>& mean = fields.scalars["mean stress"];
  stress.assign(9 * n, 0.0);
  mean.assign(n, 0.0);
  for (std::size_t a = 0; a < n; ++a) {
    const double volume = 4.0 / 3.0 * M_PI * p.radius[a] * p.radius[a] * p.radius[a];
    const double* m = &moment_sum[9 * a];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        stress[9 * a + static_cast<std::size_t>(3 * i + j)] =
            -0.5 * (m[3 * i + j] + m[3 * j + i]) / volume;
    mean[a] = (stress[9 * a] + stress[9 * a + 4] + stress[9 * a + 8]) / 3.0;
  }
  fields.scalars["contact force magnitude"] = std::move(force_sum);
  fields.scalars["bonded neighbours"] = std::move(bonded);
  return fields;
}

void write_broken_bonds(SnapshotSeries& series, const Simulation& sim, double time) {
  std::vector<double> xyz;
  PointFields fields;
  auto& when = fields.scalars["time"];
  auto& mode = fields.scalars["mode"];
  auto& id_i = fields.scalars["id i"];
  auto& id_j = fields.scalars["id j"];
  for (const BondBreak& b : sim.bonds().breaks) {
    xyz.insert(xyz.end(), {b.position.x, b.position.y, b.position.z});
    when.push_back(b.time);
    mode.push_back(static_cast<double>(b.mode));
    id_i.push_back(b.id_i);
    id_j.push_back(b.id_j);
  }
  series.write_points(xyz, time, fields);
}

}  // namespace sandbridge::dem
