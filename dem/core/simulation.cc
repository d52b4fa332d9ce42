#include "dem/core/simulation.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "dem/contact/kernels.h"
#include "dem/contact/linear_pair_batch.h"
#include "dem/contact/parallel_bond_batch.h"
#include "dem/contact/rolling_resistance.h"
#include "dem/core/assert.h"
#include "dem/core/thread_forces.h"

namespace sandbridge::dem {

void IntegrationParameters::declare_parameters(ParameterSchema& s) {
  s.enter_subsection("Integration");
  s.declare_real("local damping", 0.7, 0.0, 1.0, "1",
                 "Local non-viscous damping coefficient: each force component is reduced by "
                 "this fraction of its magnitude against the velocity.");
  s.declare_real("time step", 0.0, 0.0, 1.0, "s",
                 "Time step; 0 means the safety factor times the critical time step.");
  s.declare_real("safety factor", 0.8, 0.0, 1.0, "1",
                 "Fraction of the critical time step used when the time step is 0.");
  s.declare_real("gravity x", 0.0, -1.0e3, 1.0e3, "m/s^2", "Gravity along x.");
  s.declare_real("gravity y", 0.0, -1.0e3, 1.0e3, "m/s^2", "Gravity along y.");
  s.declare_real("gravity z", 0.0, -1.0e3, 1.0e3, "m/s^2", "Gravity along z.");
  s.leave_subsection();
}

void IntegrationParameters::parse_parameters(const ParameterValues& v_in) {
  ParameterValues v = v_in;
  v.enter_subsection("Integration");
  local_damping = v.get_real("local damping");
  time_step = v.get_real("time step");
  safety_factor = v.get_real("safety factor");
  gravity = {v.get_real("gravity x"), v.get_real("gravity y"), v.get_real("gravity z")};
  if (!(local_damping >= 0.0 && local_damping < 1.0))
    throw InputError("Integration/local damping", dem::format_number(local_damping),
                     "0 <= alpha < 1");
  if (!(safety_factor > 0.0 && safety_factor <= 1.0))
    throw InputError("Integration/safety factor", dem::format_number(safety_factor), "0 < f <= 1");
  if (!(time_step >= 0.0))
    throw InputError("Integration/time step", dem::format_number(time_step), ">= 0 s");
}

Simulation::Simulation() {
  set_threads(1);
}

void Simulation::declare_parameters(ParameterSchema& s) {
  Domain::declare_parameters(s);
  ContactParameters::declare_parameters(s);
  IntegrationParameters::declare_parameters(s);
  NeighborList::declare_parameters(s);
}

void Simulation::parse_parameters(const ParameterValues& v) {
  domain_.parse_parameters(v);
  contact_.parse_parameters(v);
  integration_.parse_parameters(v);
  neighbors_.parse_parameters(v);
}

std::size_t Simulation::add_particle(const Vec3& position, double radius, double density,
                                     std::uint8_t material) {
  if (!(radius > 0.0))
    throw InputError("particle radius", dem::format_number(radius), "> 0 m");
  if (!(density > 0.0))
    throw InputError("particle density", dem::format_number(density), "> 0 kg/m^3");
  set_up_ = false;
  return particles_.add(position, radius, density,
                        particle_stiffness_from_modulus(radius, contact_.contact_modulus),
                        material);
}

void Simulation::add_constraint(std::shared_ptr<MotionConstraint> constraint) {
  if (!constraint)
    throw std::invalid_argument("Simulation::add_constraint: no constraint given");
  constraints_.push_back(std::move(constraint));
}

bool Simulation::remove_constraint(const std::shared_ptr<MotionConstraint>& constraint) {
  const auto it = std::find(constraints_.begin(), constraints_.end(), constraint);
  if (it == constraints_.end())
    return false;
  constraints_.erase(it);
  return true;
}

void Simulation::set_band(std::size_t i, bool in_band) {
  std::uint8_t& flags = particles_.flags.at(i);
  const std::uint8_t changed =
      in_band ? static_cast<std::uint8_t>(flags | flag_band)
              : static_cast<std::uint8_t>(flags & static_cast<std::uint8_t>(~flag_band));
  if (changed == flags)
    return;
  flags = changed;
  request_neighbor_rebuild();
}

void Simulation::set_band_pairs_excluded(bool excluded) {
  if (excluded == neighbors_.band_pairs_excluded())
    return;
  neighbors_.set_band_pairs_excluded(excluded);
  request_neighbor_rebuild();
}

std::vector<Vec3> Simulation::interaction_forces(const std::vector<std::size_t>& indices) const {
  std::vector<Vec3> forces;
  forces.reserve(indices.size());
  for (const std::size_t i : indices) {
    const auto it = std::lower_bound(band_indices_.begin(), band_indices_.end(), i);
    if (it == band_indices_.end() || *it != i)
      throw std::invalid_argument(
          "Simulation::interaction_forces: particle " + std::to_string(i) +
          " was not a band particle (flag_band) at the last force evaluation");
    SANDBRIDGE_ASSERT(band_interaction_forces_.size() == band_indices_.size(),
                      "one recorded band force per band particle");
    forces.push_back(
        band_interaction_forces_[static_cast<std::size_t>(it - band_indices_.begin())]);
  }
  return forces;
}

void Simulation::record_band_interaction_forces() {
  const ParticleSystem& p = particles_;
  const std::size_t n = p.size();
  if (band_indices_build_ != neighbors_.n_builds()) {
    band_indices_.clear();
    for (std::size_t i = 0; i < n; ++i)
      if (p.flags[i] & flag_band)
        band_indices_.push_back(static_cast<std::uint32_t>(i));
    band_indices_build_ = neighbors_.n_builds();
  }
  band_interaction_forces_.resize(band_indices_.size());
  // Thread 0's pair and bond forces are in the particles' arrays, the other threads' in their
  // buffers (summed into those arrays only in integrate(), after the walls have added theirs).
  for (std::size_t k = 0; k < band_indices_.size(); ++k) {
    const std::size_t i = band_indices_[k];
    Vec3 f{p.fx[i], p.fy[i], p.fz[i]};
    for (const auto& buffer : buffers_)
      f += Vec3{buffer[i], buffer[n + i], buffer[2 * n + i]};
    band_interaction_forces_[k] = f;
  }
}

void Simulation::renumber_band_record(const std::vector<std::uint32_t>& new_index) {
  std::vector<std::size_t> order(band_indices_.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return new_index[band_indices_[a]] < new_index[band_indices_[b]];
  });
  std::vector<std::uint32_t> indices(order.size());
  std::vector<Vec3> forces(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    indices[k] = new_index[band_indices_[order[k]]];
    forces[k] = band_interaction_forces_[order[k]];
  }
  band_indices_.swap(indices);
  band_interaction_forces_.swap(forces);
}

void Simulation::set_threads(int n) {
  n_threads_ = std::max(1, n);
  omp_set_num_threads(n_threads_);
  sums_.assign(static_cast<std::size_t>(n_threads_), ThreadSums{});
  // Threads 1..T-1 add their forces into buffers of their own: sized now when the simulation
  // runs already (a thread count changed between steps), at setup() otherwise.
  buffers_.clear();
  buffers_dirty_from_ = particles_.size();
  if (set_up_)
    ensure_buffers();
}

void Simulation::set_friction(double mu) {
  if (!(mu >= 0.0 && std::isfinite(mu)))
    throw std::invalid_argument("Simulation::set_friction: friction coefficient " +
                                dem::format_number(mu) + " is not allowed: 0 <= mu < infinity");
  contact_.friction = mu;
}

void Simulation::enable_energy(bool on) {
  energy_on_ = on;
  energy_started_ = false;
  energy_ = EnergyBudget{};
}

void Simulation::add_external_work(double work) {
  if (energy_on_ && energy_started_)
    energy_.external_work += work;
}

void Simulation::ensure_buffers() {
  const std::size_t n = particles_.size();
  buffers_.resize(static_cast<std::size_t>(n_threads_ - 1));
  for (auto& b : buffers_)
    if (b.size() != 6 * n)
      b.assign(6 * n, 0.0);
  if (wall_shear_.size() != walls_.size())
    wall_shear_.resize(walls_.size());
  for (auto& w : wall_shear_)
    if (w.size() != n)
      w.assign(n, Vec3{});
  wall_rolling_.resize(contact_.rolling_resistance ? walls_.size() : 0);
  for (auto& w : wall_rolling_)
    if (w.size() != n)
      w.assign(n, Vec3{});
}

void Simulation::setup() {
  contact_.check();
  zeta_ = damping_ratio_from_restitution(contact_.restitution);
  neighbors_.set_rolling_history(contact_.rolling_resistance);
  neighbors_.build(particles_, domain_);
  max_displacement2_ = -1.0;
  const double dt_crit = critical_time_step();
  critical_dt_ = dt_crit;
  if (integration_.time_step > 0.0) {
    if (integration_.time_step > dt_crit)
      throw InputError("Integration/time step", dem::format_number(integration_.time_step),
                       "at most the critical time step " + dem::format_number(dt_crit) +
                           " s (sqrt(m/k), thesis Eq. 3.21)");
    dt_ = integration_.time_step;
  } else {
    dt_ = integration_.safety_factor * dt_crit;
  }
  ensure_buffers();
  set_up_ = true;
}

void Simulation::step(long n) {
  if (!set_up_)
    setup();
  for (long s = 0; s < n; ++s) {
    find_contacts();
    compute_forces();
    integrate();
    if (n_steps_ % kMotionCheckInterval == 0) {
      check_motion_is_bounded();
      // The critical step of a state the watch found bounded: a list rebuilt while a grain
      // runs away sees overlaps the instability made, and a critical step that says nothing.
      bounded_critical_dt_ = critical_dt_;
    }
  }
  if (step_observer_)
    step_observer_(n_steps_);
}

void Simulation::check_motion_is_bounded() const {
  const ParticleSystem& p = particles_;
  const double limit2 = kMaxStepFraction * kMaxStepFraction;
  const double dt2 = dt_ * dt_;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.is_removed(i))
      continue;
    const double v2 = p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i];
    const double w2 = p.wx[i] * p.wx[i] + p.wy[i] * p.wy[i] + p.wz[i] * p.wz[i];
    // One sum holds every operand: a NaN or an infinity in any of them makes it non-finite.
    if (!std::isfinite(p.x[i] + p.y[i] + p.z[i] + v2 + w2))
      throw UnstableMotionError(unstable_motion_message(i, false, 0.0));
    if (p.is_fixed(i) || !watch_step_length_)
      continue;  // prescribed motion: a constraint may move a particle by any amount
    const double r = p.radius[i];
    // Displacement of the centre, v dt, and of the surface by the spin, |w| R dt, over R.
    const double step2 = dt2 * std::max(v2, w2 * r * r) / (r * r);
    if (step2 > limit2)
      throw UnstableMotionError(unstable_motion_message(i, true, std::sqrt(step2)));
  }
}

std::string Simulation::unstable_motion_message(std::size_t i, bool finite,
                                                double step_fraction) const {
  const ParticleSystem& p = particles_;
  const auto num = [](double v) { return dem::format_number(v); };
  std::string what = "DEM integration unstable at step " + std::to_string(n_steps_) +
                     " (t = " + num(time_) + " s): particle " + std::to_string(i) + " (id " +
                     std::to_string(p.id[i]) + ", radius " + num(p.radius[i]) + " m) ";
  if (!finite)
    what += "has a position, velocity or spin that is not finite.";
  else
    what += "moves " + num(step_fraction) + " of its radius in one time step (velocity " +
            num(norm(p.velocity(i))) + " m/s, spin " + num(norm(p.spin(i))) +
            " rad/s), beyond the " + num(kMaxStepFraction) +
            " a stable explicit integration allows.";
  what += " Time step " + num(dt_) + " s";
  const bool bounded_known = bounded_critical_dt_ > 0.0;
  const double critical = bounded_known ? bounded_critical_dt_ : critical_dt_;
  if (critical > 0.0)
    what += ", " + num(dt_ / critical) + " times the critical time step " + num(critical) +
            " s (sqrt(m / k_sum), thesis Eq. 3.21) " +
            (bounded_known ? "when the motion was last found bounded"
                           : "at the last neighbour-list rebuild");
  what +=
      ". Likely causes: a time step beyond the critical one (lower Integration/time step, or "
      "Integration/safety factor when the time step is automatic), a stiffness the time "
      "step does not follow (";
  what += contact_.law == ContactLaw::linear ? "Contact/contact modulus" : "Contact/young modulus";
  what +=
      ", the walls' stiffness, bonds or a contact extension changed after the time step "
      "was fixed)";
  if (contact_.restitution < 1.0)
    what += ", or strong viscous damping (Contact/restitution " + num(contact_.restitution) +
            ": dashpots of damping ratio zeta shorten the stable step by sqrt(1 + zeta^2) - "
            "zeta)";
  what += "; local damping (Integration/local damping " + num(integration_.local_damping) +
          ") does not make an unstable time step stable.";
  return what;
}

void Simulation::reorder_spatially() {
  ParticleSystem& p = particles_;
  const std::size_t n = p.size();
  if (n < 2)
    return;
  // Cell keys on a grid of about one largest diameter.
  double r_max = 0.0;
  Vec3 lo{1e300, 1e300, 1e300};
  for (std::size_t i = 0; i < n; ++i) {
    r_max = std::max(r_max, p.radius[i]);
    lo = {std::min(lo.x, p.x[i]), std::min(lo.y, p.y[i]), std::min(lo.z, p.z[i])};
  }
  const double cell = 2.0 * r_max;
  std::vector<std::uint64_t> key(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = [&](double v, double l) {
      return static_cast<std::uint64_t>(std::max(0.0, std::floor((v - l) / cell)));
    };
    key[i] = (c(p.z[i], lo.z) << 42) | (c(p.y[i], lo.y) << 21) | c(p.x[i], lo.x);
  }
  std::vector<std::uint32_t> order(n);
  for (std::size_t i = 0; i < n; ++i)
    order[i] = static_cast<std::uint32_t>(i);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::uint32_t a, std::uint32_t b) { return key[a] < key[b]; });
  std::vector<std::uint32_t> new_index(n);
  for (std::size_t k = 0; k < n; ++k)
    new_index[order[k]] = static_cast<std::uint32_t>(k);
  // Histories by new index; the history of (j, i) is minus that of (i, j).
  struct Saved {
    std::uint32_t i, j;
    Vec3 shear;
  };
  std::vector<Saved> saved, saved_rolling;
  neighbors_.for_each_pair([&](std::uint32_t i, std::uint32_t j, std::uint8_t, const Vec3& h) {
    if (h.x == 0.0 && h.y == 0.0 && h.z == 0.0)
      return;
    const std::uint32_t a = new_index[i], b = new_index[j];
    saved.push_back(a < b ? Saved{a, b, h} : Saved{b, a, -h});
  });
  neighbors_.for_each_rolling([&](std::uint32_t i, std::uint32_t j, const Vec3& m) {
    if (m.x == 0.0 && m.y == 0.0 && m.z == 0.0)
      return;
    const std::uint32_t a = new_index[i], b = new_index[j];
    saved_rolling.push_back(a < b ? Saved{a, b, m} : Saved{b, a, -m});
  });
  p.permute(order);
  renumber_band_record(new_index);
  for (std::size_t b = 0; b < bonds_.size(); ++b) {
    // Bond state is kept from i's side: swapping the ends negates it.
    std::uint32_t i = new_index[bonds_.i[b]], j = new_index[bonds_.j[b]];
    if (i > j) {
      std::swap(i, j);
      BondState& s = bonds_.state[b];
      s.fs = -s.fs;
      s.ms = -s.ms;
      s.mn = -s.mn;
    }
    bonds_.i[b] = i;
    bonds_.j[b] = j;
  }
  for (auto* histories : {&wall_shear_, &wall_rolling_})
    for (auto& w : *histories) {
      if (w.size() != n)
        continue;
      std::vector<Vec3> v(n);
      for (std::size_t k = 0; k < n; ++k)
        v[k] = w[order[k]];
      w.swap(v);
    }
  neighbors_.clear();
  neighbors_.build(p, domain_);
  for (const Saved& s : saved)
    if (Vec3* h = neighbors_.find(s.i, s.j))
      *h = s.shear;
  for (const Saved& s : saved_rolling)
    if (Vec3* m = neighbors_.find_rolling(s.i, s.j))
      *m = s.shear;
  ensure_buffers();
  max_displacement2_ = -1.0;
}

void Simulation::find_contacts() {
  const bool requested = rebuild_requested_at_build_ == neighbors_.n_builds();
  const bool rebuild =
      requested || (max_displacement2_ >= 0.0 && neighbors_.built_for(particles_.size())
                        ? max_displacement2_ > 0.25 * neighbors_.skin() * neighbors_.skin()
                        : neighbors_.needs_rebuild(particles_));
  if (!rebuild)
    return;
  const long every = neighbors_.reorder_interval();
  if (every > 0 && ++builds_since_reorder_ >= every) {
    builds_since_reorder_ = 0;
    reorder_spatially();  // rebuilds the list
    ensure_buffers();
    max_displacement2_ = 0.0;
    revise_time_step();
  } else {
    rebuild_neighbor_list();
  }
}

void Simulation::rebuild_neighbor_list() {
  neighbors_.build(particles_, domain_);
  ensure_buffers();
  max_displacement2_ = 0.0;
  revise_time_step();
}

void Simulation::revise_time_step() {
  critical_dt_ = critical_time_step();
  // An automatic time step follows the stiffness as contacts form and break; a given one is
  // kept, and the blow-up watch reports it against critical_dt_ when it has become too long.
  if (integration_.time_step <= 0.0)
    dt_ = integration_.safety_factor * critical_dt_;
}

void Simulation::remove_particle(std::size_t i) {
  ParticleSystem& p = particles_;
  p.flags[i] |= flag_removed;
  p.set_velocity(i, {0, 0, 0});
  p.set_spin(i, {0, 0, 0});
  for (auto* a : {&p.fx, &p.fy, &p.fz, &p.tx, &p.ty, &p.tz})
    (*a)[i] = 0.0;
}

void Simulation::finish_removals() {
  if (set_up_)
    rebuild_neighbor_list();
}

void Simulation::compute_forces() {
  ParticleSystem& p = particles_;
  for (ForceCoupling* c : couplings_) {
    p.enable_external_force();
    c->apply(p, time_, dt_);
  }
  // The force and torque arrays are zeroed in the pair loops (pair_loop_share).
  for (auto& s : sums_)
    s = ThreadSums{};
  if (bonds_.broken.empty()) {
    bond_map_valid_ = false;
    listed_bonds_ = 0;
    unlisted_bonds_.clear();
  } else if (!bond_map_valid_ || bond_map_builds_ != neighbors_.n_builds() ||
             bond_map_size_ != bonds_.size()) {
    map_bonds_to_pairs();
  }
  bond_failures_.resize(static_cast<std::size_t>(n_threads_));
  for (auto& f : bond_failures_)
    f.clear();
  if (energy_on_) {
    compute_pair_forces<true>();
    compute_bond_forces<true>();
  } else {
    compute_pair_forces<false>();
    compute_bond_forces<false>();
  }
  // Between the bonds and the walls: the walls add their forces to the same arrays.
  record_band_interaction_forces();
  if (energy_on_)
    compute_wall_forces<true>();
  else
    compute_wall_forces<false>();
  for (std::size_t t = 1; t < sums_.size(); ++t)
    buffers_dirty_from_ = std::min(buffers_dirty_from_, sums_[t].lowest_written);
  record_bond_breaks();
}

std::size_t Simulation::bond_contacts(const BondParameters& bp, std::uint64_t seed) {
  bp.check();
  if (!set_up_)
    setup();
  neighbors_.build(particles_, domain_);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const ParticleSystem& p = particles_;
  const auto bondable = [&](std::uint32_t i, std::uint32_t j, std::uint8_t s) {
    if (p.is_removed(i) || p.is_removed(j))
      return false;
    const Vec3 d = p.position(j) + domain_.shift_vector(s) - p.position(i);
    return norm(d) - p.radius[i] - p.radius[j] <= bp.gap_tolerance;
  };
  // Room for the expected number of bonds and five standard deviations, so that the bond arrays
  // are not grown by doubling (which can leave half of them unused).
  std::size_t candidates = 0;
  neighbors_.for_each_pair([&](std::uint32_t i, std::uint32_t j, std::uint8_t s, const Vec3&) {
    candidates += bondable(i, j, s) ? 1 : 0;
  });
  const double expected = static_cast<double>(candidates) * bp.degree_of_bonding;
  bonds_.reserve(
      bonds_.size() +
      std::min(candidates, static_cast<std::size_t>(expected + 5.0 * std::sqrt(expected) + 16.0)));
  std::size_t created = 0;
  neighbors_.for_each_pair([&](std::uint32_t i, std::uint32_t j, std::uint8_t s, const Vec3&) {
    if (!bondable(i, j, s))
      return;
    if (bp.degree_of_bonding < 1.0 && u(rng) >= bp.degree_of_bonding)
      return;
    bonds_.add(i, j, bp.properties(p.radius[i], p.radius[j], rng));
    ++created;
  });
  // Bond stiffness lowers the critical time step.
  const double dt_crit = critical_time_step();
  critical_dt_ = dt_crit;
  if (dt_ > dt_crit) {
    if (integration_.time_step > 0.0)
      throw InputError(
          "Integration/time step", dem::format_number(integration_.time_step),
          "at most the critical time step with bonds " + dem::format_number(dt_crit) + " s");
    dt_ = integration_.safety_factor * dt_crit;
  }
  return created;
}

ContactStatistics Simulation::statistics() const {
  ContactStatistics s;
  for (const auto& t : sums_)
    s.n_contacts += t.contacts;
  for (const auto& w : walls_)
    s.n_wall_contacts += static_cast<std::size_t>(w.n_contacts);
  s.n_bonds = bonds_.n_intact();
  return s;
}

void Simulation::for_each_contact(
    const std::function<void(std::size_t, std::size_t, const Vec3&, const Vec3&)>& f) const {
  const ParticleSystem& p = particles_;
  const double e_star = hertz_effective_modulus(contact_.young_modulus, contact_.poisson_ratio,
                                                contact_.young_modulus, contact_.poisson_ratio);
  const double g_star =
      hertz_effective_shear_modulus(contact_.young_modulus, contact_.poisson_ratio,
                                    contact_.young_modulus, contact_.poisson_ratio);
  if (!neighbors_.built_for(p.size()))
    return;
  neighbors_.for_each_pair(
      [&](std::uint32_t i, std::uint32_t j, std::uint8_t s, const Vec3& shear) {
        const Vec3 d = p.position(j) + domain_.shift_vector(s) - p.position(i);
        const double dist = norm(d);
        const double overlap = p.radius[i] + p.radius[j] - dist;
        if (!(overlap > 0.0))
          return;
        const Vec3 nrm = (1.0 / dist) * d;
        double fn, ks;
        if (contact_.law == ContactLaw::linear) {
          const double kn = series_stiffness(p.stiffness[i], p.stiffness[j]);
          fn = kn * overlap;
          ks = contact_.shear_normal_ratio * kn;
        } else {
          const double r_star = p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]);
          fn = hertz_normal_force(e_star, r_star, overlap);
          ks = 8.0 * g_star * std::sqrt(r_star * overlap);
        }
        if (contact_extension_)
          fn += contact_extension_->pair_force(i, j, domain_.shift_vector(s), overlap);
        const Vec3 force = -ks * shear - fn * nrm;
        const Vec3 point = p.position(i) + (p.radius[i] - 0.5 * overlap) * nrm;
        f(i, j, point, force);
      });
}

void Simulation::for_each_wall_contact(
    const std::function<void(std::size_t, const Vec3&, const Vec3&)>& f) const {
  const ParticleSystem& p = particles_;
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    const Wall& wall = walls_[w];
    const bool have_shear = w < wall_shear_.size() && wall_shear_[w].size() == p.size();
    const double e_star = hertz_effective_modulus(contact_.young_modulus, contact_.poisson_ratio,
                                                  wall.young_modulus, wall.poisson_ratio);
    const double g_star = hertz_effective_shear_modulus(
        contact_.young_modulus, contact_.poisson_ratio, wall.young_modulus, wall.poisson_ratio);
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p.is_removed(i))
        continue;
      const WallContactGeometry g = wall.contact(p.position(i), p.radius[i]);
      if (!(g.overlap > 0.0))
        continue;
      double fn, ks;
      if (contact_.law == ContactLaw::linear) {
        const double kn = series_stiffness(p.stiffness[i], wall.stiffness);
        fn = kn * g.overlap;
        ks = wall.shear_normal_ratio * kn;
      } else {
        fn = hertz_normal_force(e_star, p.radius[i], g.overlap);
        ks = 8.0 * g_star * std::sqrt(p.radius[i] * g.overlap);
      }
      if (contact_extension_)
        fn += contact_extension_->wall_force(w, i, g.overlap);
      const Vec3 shear = have_shear ? wall_shear_[w][i] : Vec3{};
      const Vec3 force = -ks * shear - fn * g.normal;
      f(i, p.position(i) + (p.radius[i] - 0.5 * g.overlap) * g.normal, force);
    }
  }
}

double Simulation::extension_energy() const {
  if (!contact_extension_ || !neighbors_.built_for(particles_.size()))
    return 0.0;
  const ParticleSystem& p = particles_;
  double energy = 0.0;
  neighbors_.for_each_pair([&](std::uint32_t i, std::uint32_t j, std::uint8_t s, const Vec3&) {
    const Vec3& shift = domain_.shift_vector(s);
    const double overlap = p.radius[i] + p.radius[j] - norm(p.position(j) + shift - p.position(i));
    if (overlap > 0.0)
      energy += contact_extension_->pair_energy(i, j, shift, overlap);
  });
  for (std::size_t w = 0; w < walls_.size(); ++w)
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p.is_removed(i))
        continue;
      const WallContactGeometry g = walls_[w].contact(p.position(i), p.radius[i]);
      if (!(g.overlap > 0.0))
        continue;
      energy += contact_extension_->wall_energy(w, i, g.overlap);
    }
  return energy;
}

double Simulation::unbalanced_force_ratio() const {
  double contact_sum = 0.0;
  std::size_t n_c = 0;
  for_each_contact([&](std::size_t, std::size_t, const Vec3&, const Vec3& force) {
    contact_sum += norm(force);
    ++n_c;
  });
  const ParticleSystem& p = particles_;
  double res_sum = 0.0, position_sum = 0.0;
  std::size_t n_p = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.is_removed(i) || p.is_fixed(i))
      continue;
    res_sum += norm(p.force(i));
    // Positions and velocities too: a NaN position makes no force, as it makes no contact.
    position_sum += p.x[i] + p.y[i] + p.z[i] + p.vx[i] + p.vy[i] + p.vz[i];
    ++n_p;
  }
  // A state that is not finite has no contacts left in overlap (every test on NaN fails): its
  // ratio is NaN, which no tolerance accepts, not the 0 of a sample without contacts.
  if (!std::isfinite(res_sum) || !std::isfinite(contact_sum) || !std::isfinite(position_sum))
    return std::numeric_limits<double>::quiet_NaN();
  if (n_c == 0 || n_p == 0)
    return 0.0;
  return (res_sum / static_cast<double>(n_p)) / (contact_sum / static_cast<double>(n_c));
}

}  // namespace sandbridge::dem
