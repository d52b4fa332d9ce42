#include "dem/spf/permeability.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "dem/measure/measurement.h"

namespace sandbridge::spf {

namespace {

constexpr double kDarcy = 9.869233e-13;

double relative_change(double now, double before) {
  const double scale = std::max(std::abs(before), 1e-300);
  return std::abs(now - before) / scale;
}

}  // namespace

double kozeny_carman_tortike(double k0, double phi0, double eps_v) {
  if (!(eps_v > -phi0))
    throw std::domain_error("kozeny_carman_tortike: volumetric strain " +
                            dem::format_number(eps_v) +
                            " closes the pore space (phi_0 = " + dem::format_number(phi0) + ")");
  const double a = 1.0 + eps_v / phi0;
  return k0 * a * a * a / (1.0 + eps_v);  // Eq. 3.19
}

double volumetric_strain_from_porosity(double phi0, double phi) {
  return (phi - phi0) / (1.0 - phi);
}

double sanding_permeability(double k0, double k_max, double phi_full, double phi1, double t) {
  const double f = std::clamp((phi1 - phi_full) / (t - phi_full), 0.0, 1.0);
  return k0 + (k_max - k0) * f;  // Eq. 3.22
}

double sanding_porosity(double n0, double n_max, double phi_full, double phi1, double t) {
  const double f = std::clamp((phi1 - phi_full) / (t - phi_full), 0.0, 1.0);
  return n0 + (n_max - n0) * f;  // Eq. 3.23
}

void PermeabilityParameters::declare_parameters(dem::ParameterSchema& s) {
  s.enter_subsection("SPF");
  s.enter_subsection("Permeability update");
  s.declare_real("measurement sphere size", 1.6, 0.0, 10.0, "1",
                 "Diameter of each block's measurement sphere over the block length (cube root "
                 "of the block volume).");
  s.declare_integer("minimum particles", 6, 1, 1000000,
                    "Fewest particle centres a block's measurement sphere may hold.");
  s.declare_real("sanded porosity", 0.85, 0.0, 1.0, "1",
                 "Porosity T above which a block is fully sanded (Eq. 3.22-3.23).");
  s.declare_real("sanded permeability", 100.0 * kDarcy, 0.0, 1.0, "m^2",
                 "Permeability of a fully sanded block (Eq. 3.22; thesis 100 D).");
  s.declare_real("sanded flow porosity", 0.95, 0.0, 1.0, "1",
                 "Flow porosity of a fully sanded block (Eq. 3.23).");
  s.declare_bool("clip to grid", true,
                 "Measure porosity over the part of each sphere inside the grid, not counting "
                 "the well and the space beyond the platens as pores.");
  s.leave_subsection();
  s.leave_subsection();
}

void PermeabilityParameters::parse_parameters(const dem::ParameterValues& v_in) {
  dem::ParameterValues v = v_in;
  v.enter_subsection("SPF");
  v.enter_subsection("Permeability update");
  sphere_size = v.get_real("measurement sphere size");
  min_particles = static_cast<int>(v.get_integer("minimum particles"));
  sanded_porosity = v.get_real("sanded porosity");
  max_permeability = v.get_real("sanded permeability");
  max_porosity = v.get_real("sanded flow porosity");
  clip_to_grid = v.get_bool("clip to grid");
  check();
}

void PermeabilityParameters::check() const {
  const std::string sec = "SPF/Permeability update/";
  if (!(sphere_size > 0.0))
    throw dem::InputError(sec + "measurement sphere size", dem::format_number(sphere_size), "> 0");
  if (min_particles < 1)
    throw dem::InputError(sec + "minimum particles", std::to_string(min_particles), ">= 1");
  if (!(sanded_porosity > 0.0 && sanded_porosity < 1.0))
    throw dem::InputError(sec + "sanded porosity", dem::format_number(sanded_porosity),
                          "0 < T < 1");
  if (!(max_permeability > 0.0))
    throw dem::InputError(sec + "sanded permeability", dem::format_number(max_permeability),
                          "> 0 m^2");
  if (!(max_porosity > 0.0 && max_porosity <= 1.0))
    throw dem::InputError(sec + "sanded flow porosity", dem::format_number(max_porosity),
                          "0 < n <= 1");
}

double measurement_radius(const CylindricalGrid& grid, std::size_t b, double sphere_size) {
  return 0.5 * sphere_size * std::cbrt(grid.block_volume(b));
}

double measurement_inside_fraction(const CylindricalGrid& grid, std::size_t b, double sphere_size,
                                   int n) {
  const dem::Vec3 c = grid.block_centre(b);
  const double rm = measurement_radius(grid, b, sphere_size);
  const GridParameters& g = grid.parameters();
  const double h = 2.0 * rm / n;
  long in_sphere = 0, inside = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const dem::Vec3 d{-rm + (i + 0.5) * h, -rm + (j + 0.5) * h, -rm + (k + 0.5) * h};
        if (norm2(d) > rm * rm)
          continue;
        ++in_sphere;
        const dem::Vec3 x = c + d;
        const double r = std::hypot(x.x - g.centre_x, x.y - g.centre_y);
        if (r >= g.inner_radius && r <= g.outer_radius && x.z >= g.bottom &&
            x.z <= g.bottom + g.height)
          ++inside;
      }
  return static_cast<double>(inside) / static_cast<double>(std::max(in_sphere, 1L));
}

std::vector<BlockSample> measure_blocks(const CylindricalGrid& grid, const dem::ParticleSystem& ps,
                                        double sphere_size,
                                        const std::vector<double>& inside_fraction) {
  const std::size_t nb = grid.n_blocks();
  std::vector<BlockSample> out(nb);
  for (std::size_t b = 0; b < nb; ++b) {
    const dem::Vec3 c = grid.block_centre(b);
    const double rm = measurement_radius(grid, b, sphere_size);
    std::size_t count = 0;
    double solid = 0.0;
    for (std::size_t i = 0; i < ps.size(); ++i) {
      if (ps.is_removed(i))
        continue;
      const double d = norm(ps.position(i) - c);
      const double r = ps.radius[i];
      if (d >= rm + r)
        continue;
      if (d < rm)
        ++count;
      solid += dem::sphere_intersection_volume(rm, r, d);
    }
    out[b].n_particles = count;
    const double fraction = inside_fraction.empty() ? 1.0 : inside_fraction[b];
    out[b].porosity = 1.0 - solid / (fraction * 4.0 / 3.0 * M_PI * rm * rm * rm);
  }
  return out;
}

double UpdateChange::max() const {
  return std::max({particles, permeability, porosity});
}

const char* UpdateChange::name(Quantity q) {
  switch (q) {
    case Quantity::particles:
      return "particle count";
    case Quantity::permeability:
      return "permeability";
    case Quantity::porosity:
      return "porosity";
    case Quantity::none:
      break;
  }
  return "none";
}

void UpdateChange::add(std::size_t b, double particles_change, double permeability_change,
                       double porosity_change) {
  const std::pair<double, Quantity> candidates[] = {{particles_change, Quantity::particles},
                                                    {permeability_change, Quantity::permeability},
                                                    {porosity_change, Quantity::porosity}};
  for (const auto& [value, quantity] : candidates)
    if (value > max() || (largest == Quantity::none && value > 0.0)) {
      largest = quantity;
      block = b;
    }
  particles = std::max(particles, particles_change);
  permeability = std::max(permeability, permeability_change);
  porosity = std::max(porosity, porosity_change);
}

PermeabilityUpdate::PermeabilityUpdate(const PermeabilityParameters& p, const CylindricalGrid& grid)
    : p_(p), grid_(grid) {
  p_.check();
  if (p_.clip_to_grid)
    for (std::size_t b = 0; b < grid_.n_blocks(); ++b)
      inside_.push_back(measurement_inside_fraction(grid_, b, p_.sphere_size));
}

void PermeabilityUpdate::initialise(const dem::ParticleSystem& ps, double k0) {
  if (!(k0 > 0.0))
    throw dem::InputError("SPF/Darcy flow/permeability", dem::format_number(k0), "> 0 m^2");
  last_ = measure_blocks(grid_, ps, p_.sphere_size, inside_);
  const std::size_t nb = grid_.n_blocks();
  std::size_t fewest = last_.empty() ? 0 : last_[0].n_particles, worst = 0;
  for (std::size_t b = 0; b < nb; ++b)
    if (last_[b].n_particles < fewest) {
      fewest = last_[b].n_particles;
      worst = b;
    }
  if (fewest < static_cast<std::size_t>(p_.min_particles)) {
    const auto ijk = grid_.block_ijk(worst);
    throw dem::InputError(
        "SPF/Permeability update/minimum particles", std::to_string(p_.min_particles),
        "the measurement sphere of block (" + std::to_string(ijk[0]) + ", " +
            std::to_string(ijk[1]) + ", " + std::to_string(ijk[2]) + ") holds " +
            std::to_string(fewest) +
            " particle(s); use a coarser flow grid (fewer blocks r/theta/z) or a larger "
            "measurement sphere size");
  }
  k0_.assign(nb, k0);
  k_ = k0_;
  phi0_.resize(nb);
  n_.resize(nb);
  for (std::size_t b = 0; b < nb; ++b)
    phi0_[b] = n_[b] = last_[b].porosity;
  phi_full_.assign(nb, 0.0);
  k_onset_.assign(nb, k0);
  n_onset_ = n_;
  sanding_.assign(nb, 0);
  full_.assign(nb, 0);
}

UpdateChange PermeabilityUpdate::update(const dem::ParticleSystem& ps) {
  if (last_.size() != grid_.n_blocks())
    throw std::logic_error("PermeabilityUpdate::update before initialise");
  const std::vector<BlockSample> now = measure_blocks(grid_, ps, p_.sphere_size, inside_);
  UpdateChange change;
  for (std::size_t b = 0; b < now.size(); ++b) {
    const double k_before = k_[b], n_before = n_[b];
    const bool was_full = full_[b] != 0;
    const std::size_t n_start = last_[b].n_particles;
    if (!sanding_[b] && now[b].n_particles < n_start) {
      // Onset of sanding: remember the state before it (phi_full, k_0 and n_0 of Eq. 3.22-3.23).
      sanding_[b] = 1;
      phi_full_[b] = last_[b].porosity;
      k_onset_[b] = k_[b];
      n_onset_[b] = n_[b];
    }
    const double phi1 = now[b].porosity;
    if (sanding_[b]) {
      if (phi1 >= p_.sanded_porosity) {
        full_[b] = 1;
        k_[b] = p_.max_permeability;
        n_[b] = p_.max_porosity;
      } else {
        k_[b] = sanding_permeability(k_onset_[b], p_.max_permeability, phi_full_[b], phi1,
                                     p_.sanded_porosity);
        n_[b] =
            sanding_porosity(n_onset_[b], p_.max_porosity, phi_full_[b], phi1, p_.sanded_porosity);
      }
    } else {
      const double eps_v = volumetric_strain_from_porosity(phi0_[b], phi1);
      k_[b] = kozeny_carman_tortike(k0_[b], phi0_[b], eps_v);  // Eq. 3.19
      n_[b] = phi1;
    }
    // At the upper bounds before and after: the grains in the sphere are no input of the flow.
    const bool stays_full =
        was_full && last_[b].porosity >= p_.sanded_porosity && phi1 >= p_.sanded_porosity;
    const double count_change =
        stays_full ? 0.0
                   : relative_change(static_cast<double>(now[b].n_particles),
                                     static_cast<double>(std::max<std::size_t>(n_start, 1)));
    change.add(b, count_change, relative_change(k_[b], k_before), relative_change(n_[b], n_before));
  }
  last_ = now;
  return change;
}

namespace {

std::vector<std::int64_t> as_integers(const std::vector<char>& flags) {
  return {flags.begin(), flags.end()};
}

std::vector<char> as_flags(const std::vector<std::int64_t>& values) {
  std::vector<char> flags(values.size());
  for (std::size_t b = 0; b < values.size(); ++b)
    flags[b] = values[b] != 0 ? 1 : 0;
  return flags;
}

}  // namespace

void PermeabilityUpdate::save_checkpoint(dem::SectionWriter& out) const {
  std::vector<std::int64_t> counts;
  std::vector<double> porosities;
  for (const BlockSample& s : last_) {
    counts.push_back(static_cast<std::int64_t>(s.n_particles));
    porosities.push_back(s.porosity);
  }
  out.write_integer("blocks", static_cast<std::int64_t>(grid_.n_blocks()));
  out.write_integers("last counts", counts);
  out.write_reals("last porosities", porosities);
  out.write_reals("initial permeability", k0_);
  out.write_reals("initial porosity", phi0_);
  out.write_reals("permeability", k_);
  out.write_reals("porosity", n_);
  out.write_reals("porosity at sanding onset", phi_full_);
  out.write_reals("permeability at sanding onset", k_onset_);
  out.write_reals("flow porosity at sanding onset", n_onset_);
  out.write_integers("sanding", as_integers(sanding_));
  out.write_integers("fully sanded", as_integers(full_));
}

void PermeabilityUpdate::load_checkpoint(const dem::SectionReader& in) {
  const std::size_t nb = grid_.n_blocks();
  const std::int64_t saved = in.read_integer("blocks");
  if (saved != static_cast<std::int64_t>(nb))
    throw dem::CheckpointError(in.where() + ": the checkpoint measures " + std::to_string(saved) +
                               " blocks, this case's flow grid has " + std::to_string(nb));
  // Before initialise() every field is empty; a checkpoint of that state restores it.
  const auto counts = in.read_integers("last counts");
  const std::size_t n = counts.size();
  if (n != 0 && n != nb)
    throw dem::CheckpointError(in.where() + "/last counts holds " + std::to_string(n) +
                               " values where 0 or " + std::to_string(nb) + " were expected");
  const auto porosities = in.read_reals("last porosities", n);
  last_.resize(n);
  for (std::size_t b = 0; b < n; ++b)
    last_[b] = {static_cast<std::size_t>(counts[b]), porosities[b]};
  k0_ = in.read_reals("initial permeability", n);
  phi0_ = in.read_reals("initial porosity", n);
  k_ = in.read_reals("permeability", n);
  n_ = in.read_reals("porosity", n);
  phi_full_ = in.read_reals("porosity at sanding onset", n);
  k_onset_ = in.read_reals("permeability at sanding onset", n);
  n_onset_ = in.read_reals("flow porosity at sanding onset", n);
  sanding_ = as_flags(in.read_integers("sanding", n));
  full_ = as_flags(in.read_integers("fully sanded", n));
}

}  // namespace sandbridge::spf
