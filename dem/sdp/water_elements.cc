#include "dem/sdp/water_elements.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "dem/contact/kernels.h"
#include "dem/sdp/water_element.h"

namespace sandbridge::dem::sdp {

WaterElements::WaterElements(Simulation& sim) : sim_(sim) {
  if (sim.contact().law != ContactLaw::linear)
    throw InputError("Contact/law", sim.contact().law_name,
                     "linear (the water elements add a linear normal stiffness, Eq. 4.25)");
  std::size_t n_ids = 0;
  for (std::uint32_t id : sim.particles().id)
    n_ids = std::max<std::size_t>(n_ids, id + 1);
  stiffness_.assign(n_ids, 0.0);
  sim_.set_contact_extension(this);
}

WaterElements::~WaterElements() {
  if (sim_.contact_extension() == this)
    sim_.set_contact_extension(nullptr);
}

std::size_t WaterElements::slot(std::size_t i) const {
  return sim_.particles().id[i];
}

void WaterElements::begin_undrained(double virtual_water_modulus) {
  const ExtensionEnergyChange work(sim_);
  const ParticleSystem& p = sim_.particles();
  for (std::uint32_t id : p.id)  // particles added since construction
    if (id >= stiffness_.size())
      stiffness_.resize(id + 1, 0.0);
  reference_position_.assign(stiffness_.size(), Vec3{});
  for (std::size_t i = 0; i < p.size(); ++i)
    reference_position_[slot(i)] = p.position(i);
  reference_wall_overlap_.assign(sim_.walls().size(), std::vector<double>(stiffness_.size(), 0.0));
  for (std::size_t w = 0; w < sim_.walls().size(); ++w)
    for (std::size_t i = 0; i < p.size(); ++i)
      reference_wall_overlap_[w][slot(i)] =
          std::max(0.0, sim_.walls()[w].contact(p.position(i), p.radius[i]).overlap);
  set_modulus_without_check(virtual_water_modulus);
  sim_.setup();  // the stiffer contacts lower the critical time step
}

void WaterElements::set_modulus_without_check(double virtual_water_modulus) {
  if (!(virtual_water_modulus >= 0.0) || !std::isfinite(virtual_water_modulus))
    throw InputError("virtual water modulus", format_number(virtual_water_modulus), ">= 0 Pa");
  modulus_ = virtual_water_modulus;
  const ParticleSystem& p = sim_.particles();
  for (std::size_t i = 0; i < p.size(); ++i)
    stiffness_[slot(i)] = particle_water_stiffness(p.radius[i], modulus_);  // Eq. 4.34
}

void WaterElements::set_virtual_modulus(double virtual_water_modulus) {
  const ExtensionEnergyChange work(sim_);
  set_modulus_without_check(virtual_water_modulus);
  sim_.setup();  // the stiffer contacts lower the critical time step
}

void WaterElements::begin_dissipation() {
  stiffness_at_dissipation_ = stiffness_;
}

void WaterElements::set_dissipation(const std::vector<double>& beta) {
  const ParticleSystem& p = sim_.particles();
  if (beta.size() != p.size())
    throw std::invalid_argument("water-element dissipation: " + std::to_string(beta.size()) +
                                " factors for " + std::to_string(p.size()) + " particles");
  if (stiffness_at_dissipation_.size() != stiffness_.size())
    throw std::logic_error("water-element dissipation: begin_dissipation() was not called");
  const ExtensionEnergyChange work(sim_);  // drainage takes the energy of the softened water
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!(beta[i] >= 0.0 && beta[i] <= 1.0))
      throw InputError("dissipation target", format_number(beta[i]),
                       "a pore pressure ratio in [0, 1]");
    stiffness_[slot(i)] =
        dissipated_water_stiffness(stiffness_at_dissipation_[slot(i)], p.stiffness[i], beta[i]);
  }
  sim_.setup();
}

double WaterElements::particle_stiffness(std::size_t i) const {
  return stiffness_[slot(i)];
}

double WaterElements::reference_overlap(std::size_t i, std::size_t j, const Vec3& shift) const {
  if (reference_position_.empty())
    return 0.0;
  const ParticleSystem& p = sim_.particles();
  const Vec3 d = reference_position_[slot(j)] + shift - reference_position_[slot(i)];
  return std::max(0.0, p.radius[i] + p.radius[j] - norm(d));
}

double WaterElements::reference_wall_overlap(std::size_t wall, std::size_t i) const {
  if (wall >= reference_wall_overlap_.size())
    return 0.0;
  return reference_wall_overlap_[wall][slot(i)];
}

double WaterElements::pair_stiffness(std::size_t i, std::size_t j) const {
  const double ki = stiffness_[slot(i)], kj = stiffness_[slot(j)];
  return ki > 0.0 && kj > 0.0 ? ki * kj / (ki + kj) : 0.0;  // Eq. 4.27, particle-particle
}

double WaterElements::pair_force(std::size_t i, std::size_t j, const Vec3& shift,
                                 double overlap) const {
  const double k = pair_stiffness(i, j);
  if (k == 0.0)
    return 0.0;
  return k * (overlap - reference_overlap(i, j, shift));
}

double WaterElements::wall_stiffness(std::size_t wall, std::size_t i) const {
  const double kw = stiffness_[slot(i)];
  if (kw == 0.0)
    return 0.0;
  return series_stiffness(kw, sim_.walls()[wall].stiffness);  // Eq. 4.27, particle-wall
}

double WaterElements::wall_force(std::size_t wall, std::size_t i, double overlap) const {
  const double k = wall_stiffness(wall, i);
  if (k == 0.0)
    return 0.0;
  return k * (overlap - reference_wall_overlap(wall, i));
}

// ---- Checkpoints ------------------------------------------------------------------------------

namespace {

std::vector<double> flatten(const std::vector<Vec3>& v) {
  std::vector<double> out;
  out.reserve(3 * v.size());
  for (const Vec3& x : v)
    out.insert(out.end(), {x.x, x.y, x.z});
  return out;
}

}  // namespace

void WaterElements::save_checkpoint(SectionWriter& out) const {
  out.write_real("virtual modulus", modulus_);
  out.write_reals("stiffness", stiffness_);
  out.write_reals("stiffness at dissipation", stiffness_at_dissipation_);
  out.write_reals("reference position", flatten(reference_position_));
  out.write_integer("walls", static_cast<std::int64_t>(reference_wall_overlap_.size()));
  for (std::size_t w = 0; w < reference_wall_overlap_.size(); ++w)
    out.write_reals("reference wall overlap " + std::to_string(w), reference_wall_overlap_[w]);
}

void WaterElements::load_checkpoint(const SectionReader& in) {
  // Every particle of the restored Simulation needs its slot; ids never shrink.
  std::size_t n_ids = 0;
  for (std::uint32_t id : sim_.particles().id)
    n_ids = std::max<std::size_t>(n_ids, id + 1);
  auto stiffness = in.read_reals("stiffness");
  if (stiffness.size() < n_ids)
    throw CheckpointError(in.where() + "/stiffness holds " + std::to_string(stiffness.size()) +
                          " water elements, the restored DEM has particle ids up to " +
                          std::to_string(n_ids - 1));
  const std::size_t n = stiffness.size();
  auto at_dissipation = in.read_reals("stiffness at dissipation");
  if (!at_dissipation.empty() && at_dissipation.size() != n)
    throw CheckpointError(in.where() + "/stiffness at dissipation holds " +
                          std::to_string(at_dissipation.size()) + " values where 0 or " +
                          std::to_string(n) + " were expected");
  const auto positions = in.read_reals("reference position");
  if (!positions.empty() && positions.size() != 3 * n)
    throw CheckpointError(in.where() + "/reference position holds " +
                          std::to_string(positions.size()) + " values where 0 or " +
                          std::to_string(3 * n) + " were expected");
  const auto n_walls = static_cast<std::size_t>(in.read_integer("walls"));
  if (n_walls != 0 && n_walls != sim_.walls().size())
    throw CheckpointError(in.where() + ": reference overlaps of " + std::to_string(n_walls) +
                          " walls, the restored DEM has " + std::to_string(sim_.walls().size()));
  std::vector<std::vector<double>> wall_overlaps;
  for (std::size_t w = 0; w < n_walls; ++w)
    wall_overlaps.push_back(in.read_reals("reference wall overlap " + std::to_string(w), n));
  modulus_ = in.read_real("virtual modulus");
  stiffness_ = std::move(stiffness);
  stiffness_at_dissipation_ = std::move(at_dissipation);
  reference_position_.clear();
  for (std::size_t k = 0; k < positions.size(); k += 3)
    reference_position_.push_back({positions[k], positions[k + 1], positions[k + 2]});
  reference_wall_overlap_ = std::move(wall_overlaps);
}

// ---- Measurement ------------------------------------------------------------------------------

double ParticleStresses::pore_pressure(std::size_t i) const {
  return (water[i][0] + water[i][1] + water[i][2]) / 3.0;  // Eq. 5.1
}

double ParticleStresses::effective(std::size_t i, int axis) const {
  return total[i][static_cast<std::size_t>(axis)] - pore_pressure(i);  // Eq. 5.3
}

namespace {

/// Adds -(x_c - x_p)_a F_a, the diagonal of Eq. 4.23 with compression positive.
void add_diagonal(std::array<double, 3>& s, const Vec3& branch, const Vec3& force) {
  s[0] -= branch.x * force.x;
  s[1] -= branch.y * force.y;
  s[2] -= branch.z * force.z;
}

}  // namespace

ParticleStresses measure_particle_stresses(const Simulation& sim, const WaterElements& water,
                                           double n_avg) {
  const ParticleSystem& p = sim.particles();
  const std::size_t n = p.size();
  ParticleStresses out;
  out.water.assign(n, {0.0, 0.0, 0.0});
  out.total.assign(n, {0.0, 0.0, 0.0});
  // Water part, normal forces only (the water element has no shear stiffness).
  sim.neighbors().for_each_pair([&](std::uint32_t i, std::uint32_t j, std::uint8_t s, const Vec3&) {
    const Vec3 shift = sim.domain().shift_vector(s);
    const Vec3 d = p.position(j) + shift - p.position(i);
    const double dist = norm(d);
    const double overlap = p.radius[i] + p.radius[j] - dist;
    if (!(overlap > 0.0))
      return;
    const Vec3 nrm = (1.0 / dist) * d;
    const Vec3 force_on_i = -water.pair_force(i, j, shift, overlap) * nrm;
    add_diagonal(out.water[i], (p.radius[i] - 0.5 * overlap) * nrm, force_on_i);
    add_diagonal(out.water[j], -(p.radius[j] - 0.5 * overlap) * nrm, -force_on_i);
  });
  for (std::size_t w = 0; w < sim.walls().size(); ++w)
    for (std::size_t i = 0; i < n; ++i) {
      if (p.is_removed(i))
        continue;
      const WallContactGeometry g = sim.walls()[w].contact(p.position(i), p.radius[i]);
      if (!(g.overlap > 0.0))
        continue;
      add_diagonal(out.water[i], (p.radius[i] - 0.5 * g.overlap) * g.normal,
                   -water.wall_force(w, i, g.overlap) * g.normal);
    }
  // Total: every elastic contact force, solid and water, normal and shear.
  sim.for_each_contact([&](std::size_t i, std::size_t j, const Vec3& point, const Vec3& force) {
    const Vec3 branch_i = point - p.position(i);
    const double a_i = norm(branch_i);
    const Vec3 nrm = (1.0 / a_i) * branch_i;
    const double overlap = 2.0 * (p.radius[i] - a_i);
    add_diagonal(out.total[i], branch_i, force);
    add_diagonal(out.total[j], -(p.radius[j] - 0.5 * overlap) * nrm, -force);
  });
  sim.for_each_wall_contact([&](std::size_t i, const Vec3& point, const Vec3& force) {
    add_diagonal(out.total[i], point - p.position(i), force);
  });
  // The particle's share of the sample volume: V_m / (1 - n_avg) (Eq. 4.47, 5.2).
  for (std::size_t i = 0; i < n; ++i) {
    const double share = (1.0 - n_avg) / (4.0 / 3.0 * M_PI * std::pow(p.radius[i], 3));
    for (int a = 0; a < 3; ++a) {
      out.water[i][static_cast<std::size_t>(a)] *= share;
      out.total[i][static_cast<std::size_t>(a)] *= share;
    }
  }
  return out;
}

SampleStresses average_stresses(const ParticleStresses& s,
                                const std::function<bool(std::size_t)>& include) {
  SampleStresses out;
  for (std::size_t i = 0; i < s.water.size(); ++i) {
    if (include && !include(i))
      continue;
    ++out.n_particles;
    out.pore_pressure += s.pore_pressure(i);
    for (int a = 0; a < 3; ++a) {
      out.water_stress[static_cast<std::size_t>(a)] += s.water[i][static_cast<std::size_t>(a)];
      out.effective_stress[static_cast<std::size_t>(a)] += s.effective(i, a);
    }
  }
  if (out.n_particles > 0) {
    const double inv = 1.0 / static_cast<double>(out.n_particles);
    out.pore_pressure *= inv;  // Eq. 5.5
    for (int a = 0; a < 3; ++a) {
      out.water_stress[static_cast<std::size_t>(a)] *= inv;
      out.effective_stress[static_cast<std::size_t>(a)] *= inv;  // Eq. 5.6
    }
  }
  return out;
}

double calibrate_virtual_modulus(WaterElements& water, double target, double n_avg,
                                 const std::array<double, 3>& weights) {
  if (!(target > 0.0))
    throw InputError("target pore pressure for the water stiffness", format_number(target),
                     "> 0 Pa (the drained increment must compress the sample)");
  const ExtensionEnergyChange work(water.sim_);
  const auto pressure = [&](double modulus) {
    water.set_modulus_without_check(modulus);
    const SampleStresses s = average_stresses(measure_particle_stresses(water.sim_, water, n_avg));
    return weights[0] * s.water_stress[0] + weights[1] * s.water_stress[1] +
           weights[2] * s.water_stress[2];
  };
  // Pair contacts are linear in E_w; wall contacts (series with the wall) bend the line a
  // little. Start from a unit modulus and rescale until the pressure is the target.
  double modulus = 1.0e9;
  for (int it = 0; it < 100; ++it) {
    const double u = pressure(modulus);
    if (!(u > 0.0))
      throw InputError("water contact sum", format_number(u),
                       "> 0 (no contact was compressed since the reference, Eq. 4.30)");
    const double next = modulus * target / u;
    if (std::abs(next - modulus) <= 1e-12 * next) {
      water.set_modulus_without_check(next);
      return next;
    }
    modulus = next;
  }
  throw std::runtime_error("water stiffness calibration (Eq. 4.30) did not converge");
}

}  // namespace sandbridge::dem::sdp
