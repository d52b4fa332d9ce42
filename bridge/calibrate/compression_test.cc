#include "bridge/calibrate/compression_test.h"

#include <algorithm>
#include <cmath>

#include "dem/measure/measurement.h"

namespace sandbridge::bridge {

namespace {

/// Lateral strain of the grains in the middle half of the sample (away from the platens),
/// compression positive: -(du_x/dx + du_y/dy) / 2 of the best-fit displacement gradient.
double grain_lateral_strain(const dem::Simulation& sim, const std::vector<dem::Vec3>& start,
                            double z_lo, double z_hi) {
  const dem::ParticleSystem& p = sim.particles();
  std::vector<dem::Vec3> points, displacements;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.is_removed(i) || start[i].z < z_lo || start[i].z > z_hi)
      continue;
    points.push_back(start[i]);
    displacements.push_back(p.position(i) - start[i]);
  }
  const dem::GradientFit fit = dem::fit_gradient(points, displacements);
  return fit.defined ? -0.5 * (fit.gradient[0] + fit.gradient[4]) : 0.0;
}

}  // namespace

CompressionTestRecord run_compression_test(dem::Simulation& sim, const dem::VesselWalls& w,
                                           const CompressionTestSettings& s,
                                           const std::function<void(double)>& progress) {
  const dem::EquilibriumParameters& equilibrium = s.equilibrium;
  CompressionTestRecord rec;
  rec.curve.confining_stress = s.confining_stress;
  auto& walls = sim.walls();
  const bool confined = s.confining_stress > 0.0;
  const double r0 = walls[w.outer].radius;
  for (std::size_t k : {w.bottom, w.top, w.outer})
    walls[k].servo_max_velocity = equilibrium.servo_max_velocity;

  // Confinement stage: hydrostatic sigma_3, or the lateral wall taken away.
  if (confined) {
    const dem::CylinderConsolidationResult c = dem::consolidate_cylinder(
        sim, w, s.confining_stress, s.confining_stress, equilibrium.stress_tolerance,
        equilibrium.unbalanced_force_tolerance, equilibrium.max_steps);
    rec.confinement_converged = c.converged;
    rec.confinement_steps = c.steps;
  } else {
    dem::Wall& lateral = walls[w.outer];
    lateral.servo = false;
    lateral.radial_velocity = 0.0;
    lateral.radius = 100.0 * r0;  // far from every grain
    for (std::size_t k : {w.bottom, w.top}) {
      walls[k].servo = false;
      walls[k].velocity = {0, 0, 0};
    }
    const long chunk = 100;
    bool converged = false;
    while (rec.confinement_steps < equilibrium.max_steps && !converged) {
      sim.step(chunk);
      rec.confinement_steps += chunk;
      converged = sim.unbalanced_force_ratio() < equilibrium.unbalanced_force_tolerance;
    }
    rec.confinement_converged = converged;
  }

  // Loading: the platens approach each other at the strain rate; the lateral wall keeps
  // sigma_3 under servo control.
  const double h0 = walls[w.top].point.z - walls[w.bottom].point.z;
  const double z_bottom0 = walls[w.bottom].point.z;
  const double radius_start = confined ? walls[w.outer].radius : r0;
  const double v = 0.5 * s.strain_rate * h0;
  for (std::size_t k : {w.bottom, w.top})
    walls[k].servo = false;
  walls[w.bottom].velocity = {0, 0, v};
  walls[w.top].velocity = {0, 0, -v};
  const dem::ParticleSystem& p = sim.particles();
  std::vector<dem::Vec3> start(p.size());
  for (std::size_t i = 0; i < p.size(); ++i)
    start[i] = p.position(i);

  const auto record = [&] {
    const double h = walls[w.top].point.z - walls[w.bottom].point.z;
    const double radius = confined ? walls[w.outer].radius : r0;
    const double area = M_PI * radius * radius;
    const double axial = 0.5 * (walls[w.bottom].normal_force + walls[w.top].normal_force) / area;
    rec.curve.axial_strain.push_back((h0 - h) / h0);
    rec.curve.axial_stress.push_back(axial);
    rec.curve.lateral_strain.push_back(
        grain_lateral_strain(sim, start, z_bottom0 + 0.25 * h0, z_bottom0 + 0.75 * h0));
    rec.radial_wall_strain.push_back(confined ? -(radius - radius_start) / radius_start : 0.0);
    rec.lateral_stress.push_back(confined ? walls[w.outer].stress() : 0.0);
    rec.broken_bonds.push_back(static_cast<double>(sim.bonds().breaks.size()));
    rec.unbalanced_force_ratio.push_back(sim.unbalanced_force_ratio());
    rec.step.push_back(static_cast<double>(rec.loading_steps));
  };
  if (confined)
    dem::update_vessel_wall_areas(sim, w);
  record();
  double peak = rec.curve.axial_stress.front();
  const double start_stress = peak;
  for (;;) {
    if (confined)
      dem::update_vessel_wall_areas(sim, w);  // the lateral wall's height follows the platens
    sim.step(s.record_interval);
    rec.loading_steps += s.record_interval;
    record();
    const double now = rec.curve.axial_stress.back();
    peak = std::max(peak, now);
    if (progress)
      progress(rec.curve.axial_strain.back());
    // Past the peak once the deviator has fallen back (a few records in, so that the first
    // settling of the platens does not count).
    if (rec.curve.axial_stress.size() > 5 && peak > start_stress &&
        now - start_stress < s.post_peak_fraction * (peak - start_stress)) {
      rec.stop_reason = "past the peak";
      break;
    }
    if (rec.curve.axial_strain.back() >= s.max_axial_strain) {
      rec.stop_reason = "maximum axial strain";
      break;
    }
  }
  for (std::size_t k : {w.bottom, w.top})
    walls[k].velocity = {0, 0, 0};
  return rec;
}

}  // namespace sandbridge::bridge
