#include "dem/core/simulation.h"

#include "dem/core/assert.h"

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

namespace sandbridge::dem {

namespace {

#if defined(SANDBRIDGE_LINEAR_PAIR_BATCH)
/// Asks for the list's entries kListPrefetch ahead of entry k: tangential histories, partners,
/// image shifts and (bond_of non-null) the bond of each entry. The histories stream through
/// the pair loop twelve times as fast as any particle array (24 bytes an entry, about four
/// entries a particle), faster than the hardware prefetcher runs ahead of them: without this
/// the loop waits on their loads once the list is larger than the cache (README, "Speed of the
/// DEM").
constexpr std::uint32_t kListPrefetch = 32;  // entries: four batches of eight

// Both always inlined: a function that only prefetches has no effect gcc would keep, and a call
// to it is dropped.
[[gnu::always_inline]] inline void prefetch_at(const void* base, std::size_t bytes) {
  // Integer arithmetic: the address may lie past the array's end, which a prefetch tolerates.
  _mm_prefetch(reinterpret_cast<const char*>(reinterpret_cast<std::uintptr_t>(base) + bytes),
               _MM_HINT_T0);
}

[[gnu::always_inline]] inline void prefetch_list_ahead(const NeighborBlock& blk, std::uint32_t k,
                                                       const std::uint32_t* bond_of) {
  const std::size_t ahead = k + kListPrefetch;
  // A batch of eight histories spans three cache lines.
  for (std::size_t line = 0; line < 3; ++line)
    prefetch_at(blk.shear.data(), ahead * sizeof(Vec3) + 64 * line);
  prefetch_at(blk.partner.data(), ahead * sizeof(std::uint32_t));
  prefetch_at(blk.shift.data(), ahead);
  if (bond_of != nullptr)
    prefetch_at(bond_of, ahead * sizeof(std::uint32_t));
}
#endif

/// Where one thread adds forces and torques: six arrays indexed by particle.
struct ForceSink {
  double *fx, *fy, *fz, *tx, *ty, *tz;
  void add(std::size_t i, const Vec3& f, const Vec3& t) const {
    fx[i] += f.x;
    fy[i] += f.y;
    fz[i] += f.z;
    tx[i] += t.x;
    ty[i] += t.y;
    tz[i] += t.z;
  }
};

/// Thread t's sink: thread 0 adds to the particles' own force and torque arrays, thread t > 0 to
/// buffers[t - 1] (six arrays of one entry a particle, in that order), which are summed into the
/// particles' arrays after the loop.
ForceSink thread_sink(int t, ParticleSystem& p, std::vector<ParticleArray<double>>& buffers) {
  if (t == 0)
    return {p.fx.data(), p.fy.data(), p.fz.data(), p.tx.data(), p.ty.data(), p.tz.data()};
  const std::size_t n = p.size();
  double* b = buffers[static_cast<std::size_t>(t - 1)].data();
  return {b, b + n, b + 2 * n, b + 3 * n, b + 4 * n, b + 5 * n};
}

/// Work of the pair loops for thread t of T: a contiguous run of the list's blocks (the
/// partition of schedule(static)), and the particles whose force and torque the thread zeroes
/// before it starts: those of its own blocks (thread 0 also any beyond the blocks). A thread
/// writes at partners in later threads' blocks too (in a periodic box the first blocks' partners
/// include the last ones), so the loops wait for all zeroing to finish before they start;
/// zeroing by thread 0 up to the farthest partner would leave it most of the arrays.
struct PairLoopShare {
  std::size_t first_block = 0, end_block = 0;
  std::size_t zero_begin = 0, zero_end = 0;
  /// The lowest particle the thread's sink writes at: its first block's first particle
  /// (partners j > i), none without blocks.
  std::size_t lowest_written = static_cast<std::size_t>(-1);
};

PairLoopShare pair_loop_share(const std::vector<NeighborBlock>& blocks, std::size_t n, int t,
                              int n_threads) {
  const std::size_t nb = blocks.size(), nt = static_cast<std::size_t>(n_threads);
  const auto first_block = [nb, nt](std::size_t k) {
    const std::size_t q = nb / nt, r = nb % nt;
    return k < r ? k * (q + 1) : k * q + r;
  };
  const std::size_t tt = static_cast<std::size_t>(t);
  PairLoopShare s{first_block(tt), first_block(tt + 1), 0, 0};
  if (s.first_block < s.end_block) {
    s.lowest_written = blocks[s.first_block].begin;
    s.zero_begin = blocks[s.first_block].begin;
    s.zero_end = blocks[s.end_block - 1].end;
  }
  if (tt == 0) {
    s.zero_begin = 0;
    s.zero_end = nb > 0 && nt > 1 ? s.zero_end : n;
  }
  return s;
}

void zero_forces(ParticleSystem& p, std::size_t begin, std::size_t end) {
  for (auto* a : {&p.fx, &p.fy, &p.fz, &p.tx, &p.ty, &p.tz})
    std::fill(a->begin() + static_cast<long>(begin), a->begin() + static_cast<long>(end), 0.0);
}

/// Work a wall does on the particles at this step (J): its contact forces of the step (-force
/// is the wall's force on the particles; a cylinder's radial motion works against its normal
/// force) times the mean of the displacement it made in the last step and the one it makes in
/// this step, the rule the integrator applies to the particles' own forces (their mid-step
/// velocities). For a linear spring that rule gives the change of its energy exactly.
double boundary_work(const Wall& w, const Vec3& velocity, double radial_velocity, double dt) {
  double work = -dot(w.force, velocity) * dt;
  if (w.shape != WallShape::plane)
    work += (w.shape == WallShape::cylinder_inside ? -1.0 : 1.0) * w.normal_force *
            radial_velocity * dt;
  return work;
}

inline double sign(double v) {
  return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0);
}

/// The arrays the integrator's fast path reads and writes, each its own allocation.
struct UpdateArrays {
  double *x, *y, *z, *vx, *vy, *vz, *wx, *wy, *wz, *fx, *fy, *fz, *tx, *ty, *tz;
  const double *mass, *inv_mass, *inv_inertia, *efx, *efy, *efz;
  const std::uint8_t* flags;
};

/// Eq. 3.4-3.6 with local damping for particles lo..hi-1, without the energy terms: free
/// particles are integrated, fixed ones keep their velocity and spin and move with it, removed
/// ones stay; the force arrays keep the resultant of the free particles and the contact force of
/// the others. A function of its own over restrict-qualified copies of the pointers, written
/// without branches, so that the compiler puts it in vector lanes (inside a lambda that captures
/// by reference it reloads every pointer at each particle and stays scalar). Returns the largest
/// squared displacement of a free particle since the last list build (kTrack).
template <bool kTrack, bool kExternal>
double update_particles(const UpdateArrays& a, std::size_t lo, std::size_t hi, double dt,
                        double alpha, Vec3 g, NeighborList::BuildPositions built) {
  double* __restrict px = a.x;
  double* __restrict py = a.y;
  double* __restrict pz = a.z;
  double* __restrict vx = a.vx;
  double* __restrict vy = a.vy;
  double* __restrict vz = a.vz;
  double* __restrict wx = a.wx;
  double* __restrict wy = a.wy;
  double* __restrict wz = a.wz;
  double* __restrict fx = a.fx;
  double* __restrict fy = a.fy;
  double* __restrict fz = a.fz;
  const double* __restrict tx = a.tx;
  const double* __restrict ty = a.ty;
  const double* __restrict tz = a.tz;
  const double* __restrict mass = a.mass;
  const double* __restrict im = a.inv_mass;
  const double* __restrict ii = a.inv_inertia;
  const double* __restrict efx = a.efx;
  const double* __restrict efy = a.efy;
  const double* __restrict efz = a.efz;
  const std::uint8_t* __restrict flags = a.flags;
  const float* __restrict x0 = built.x0;
  const float* __restrict y0 = built.y0;
  const float* __restrict z0 = built.z0;
  const double ox = built.origin.x, oy = built.origin.y, oz = built.origin.z;
  const auto damped = [alpha, dt](double v, double f, double inv_m) {
    // Local damping (PFC): F_d = F - alpha |F| sign(v); then Eq. 3.4-3.5. sign() selects
    // between constants, which gcc 12 vectorises (the integer form (v > 0) - (v < 0) it did not).
    return v + (f - alpha * std::abs(f) * sign(v)) * inv_m * dt;
  };
  double largest = 0.0;
#pragma omp simd reduction(max : largest)
  for (std::size_t i = lo; i < hi; ++i) {
    // Every operand is loaded whatever the flags, so that the selections below are blends and
    // not branches (a load under a condition keeps the loop scalar).
    const std::uint8_t fl = flags[i];
    const bool removed = (fl & flag_removed) != 0;
    const bool free = (fl & (flag_removed | flag_fixed)) == 0;
    const double m = mass[i], inv_m = im[i], inv_i = ii[i];
    const double v0 = vx[i], v1 = vy[i], v2 = vz[i];
    const double w0 = wx[i], w1 = wy[i], w2 = wz[i];
    const double c0 = fx[i], c1 = fy[i], c2 = fz[i];
    double f0 = c0 + m * g.x;  // Eq. 3.6: contact + external (fluid) + gravity
    double f1 = c1 + m * g.y;
    double f2 = c2 + m * g.z;
    if constexpr (kExternal) {
      f0 += efx[i];
      f1 += efy[i];
      f2 += efz[i];
    }
    const double ux = free ? damped(v0, f0, inv_m) : v0;
    const double uy = free ? damped(v1, f1, inv_m) : v1;
    const double uz = free ? damped(v2, f2, inv_m) : v2;
    wx[i] = free ? damped(w0, tx[i], inv_i) : w0;
    wy[i] = free ? damped(w1, ty[i], inv_i) : w1;
    wz[i] = free ? damped(w2, tz[i], inv_i) : w2;
    vx[i] = ux;
    vy[i] = uy;
    vz[i] = uz;
    const double x = px[i], y = py[i], z = pz[i];
    const double qx = removed ? x : x + ux * dt;
    const double qy = removed ? y : y + uy * dt;
    const double qz = removed ? z : z + uz * dt;
    px[i] = qx;
    py[i] = qy;
    pz[i] = qz;
    if constexpr (kTrack) {
      // NeighborList::displacement_squared, for the free particles.
      const double dx = qx - ox - x0[i];
      const double dy = qy - oy - y0[i];
      const double dz = qz - oz - z0[i];
      // Zero for the others by a factor, not a selection: gcc 12 keeps a selection between
      // values converted from single precision scalar here.
      const double keep = free ? 1.0 : 0.0;
      largest = std::max(largest, (dx * dx + dy * dy + dz * dz) * keep);
    }
    fx[i] = free ? f0 : c0;
    fy[i] = free ? f1 : c1;
    fz[i] = free ? f2 : c2;
  }
  return largest;
}

}  // namespace

double EnergyBudget::balance_error() const {
  const double now = kinetic + strain + contact_damping + friction + local_damping;
  const double scale = std::max(initial + std::abs(external_work), 1.0e-300);
  return (now - initial - external_work) / scale;
}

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

bool Simulation::vector_pair_loop_built() {
#if defined(SANDBRIDGE_LINEAR_PAIR_BATCH)
  return true;
#else
  return false;
#endif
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

namespace {

/// Normal and tangential stiffness (N/m) of a contact for the time step.
struct ContactStiffness {
  double normal = 0.0, tangential = 0.0;
};

/// Hertz-Mindlin stiffnesses at overlap d, from the law's own coefficients
/// (hertz_mindlin_coefficients): the normal tangent stiffness dF/dd = 2 E* sqrt(R* d) (the
/// derivative of F = 4/3 E* sqrt(R*) d^(3/2), which is what a small oscillation about the current
/// overlap sees) and the Mindlin tangential stiffness 8 G* sqrt(R* d). Zero when not in overlap.
ContactStiffness hertz_mindlin_stiffness(double e_star, double g_star, double r_star,
                                         double overlap) {
  if (!(overlap > 0.0))
    return {};
  const ContactCoefficients c =
      hertz_mindlin_coefficients(e_star, g_star, r_star, overlap, 0.0, 0.0, 0.0);
  return {1.5 * c.kn, c.ks};
}

/// Rayleigh time step of a Hertz-Mindlin sphere, pi R sqrt(rho / G) / (0.1631 nu + 0.8766): the
/// time a Rayleigh wave takes to cross it.
double rayleigh_time_step(double radius, double mass, double shear_modulus, double nu) {
  const double rho = mass / (4.0 / 3.0 * M_PI * radius * radius * radius);
  return M_PI * radius * std::sqrt(rho / shear_modulus) / (0.1631 * nu + 0.8766);
}

}  // namespace

double single_grain_time_step(const ContactParameters& contact, double radius, double density) {
  const double mass = density * 4.0 / 3.0 * M_PI * radius * radius * radius;
  if (contact.law == ContactLaw::linear)
    return std::sqrt(mass / particle_stiffness_from_modulus(radius, contact.contact_modulus));
  const double nu = contact.poisson_ratio;
  return rayleigh_time_step(radius, mass, contact.young_modulus / (2.0 * (1.0 + nu)), nu);
}

void check_time_step_for_grains(const IntegrationParameters& integration,
                                const ContactParameters& contact, double smallest_radius,
                                double density) {
  if (!(integration.time_step > 0.0))
    return;
  const double bound = single_grain_time_step(contact, smallest_radius, density);
  if (integration.time_step > bound)
    throw InputError("Integration/time step", dem::format_number(integration.time_step),
                     "at most the critical time step, which for the smallest grain (radius " +
                         dem::format_number(smallest_radius) + " m) alone is already " +
                         dem::format_number(bound) +
                         " s (sqrt(m/k), thesis Eq. 3.21); 0 takes the safety factor of it");
}

double Simulation::critical_time_step() const {
  // Sum of the stiffnesses acting on each particle (contacts in overlap or just touching, walls,
  // bonds; the larger of kn and ks per contact), or, under the linear law, its own stiffness
  // when it touches nothing. Touching pairs count: a lattice of touching spheres loads them at
  // its first step, and the time step is only revised when the neighbour list is rebuilt.
  // dt = min sqrt(m / k_sum) (thesis Eq. 3.21, as PFC). The tangential mode of a sphere has
  // omega^2 <= 3.5 ks/m, stable for dt < 1.07 sqrt(m / ks), so it adds no tighter bound; bond
  // bending adds sqrt(I / (kn_bar I_bond)) and rolling resistance sqrt(I / k_r) with the
  // rolling stiffnesses k_r of the particle's contacts summed as the bending ones.
  //
  // Why every law sums its contacts, walls included: the central-difference update of a mass
  // on springs, x_{n+1} - 2 x_n + x_{n-1} = -(k_sum / m) dt^2 x_n, is stable only for
  // omega dt <= 2 with omega^2 = k_sum / m, and a wall presses on a grain as one more spring in
  // that sum (linear: k_w in series with the grain's, Eq. 4.9; Hertz-Mindlin: a Hertz contact
  // with R* = R and the wall's E). Under Hertz-Mindlin the stiffness is the tangent one at the
  // current overlap, k_n = dF/dd = 2 E* sqrt(R* d) (with F = 4/3 E* sqrt(R*) d^(3/2)), and
  // k_s = 8 G* sqrt(R* d). The Rayleigh time step pi R sqrt(rho / G) / (0.1631 nu + 0.8766)
  // bounds stiff grains at small overlaps only: k_n grows with sqrt(d), and soft grains under
  // confinement overlap so far that sqrt(m / k_sum) is the smaller one (E = 1e8 Pa,
  // R = 0.45 mm at 0.2 MPa: d ~ 6 % of R, k_n ~ 8.5e3 N/m, sqrt(m / k_sum) ~ 4.5 us against a
  // Rayleigh step of 12.5 us). Both bounds are taken, the smaller wins.
  const ParticleSystem& p = particles_;
  const std::size_t n = p.size();
  std::vector<double> k_sum(n, 0.0), k_rotation(n, 0.0);
  const bool linear = contact_.law == ContactLaw::linear;
  const bool rolling = contact_.rolling_resistance;
  const double mu_r = contact_.rolling_friction;
  const double e_young = contact_.young_modulus, nu = contact_.poisson_ratio;
  const double e_star = linear ? 0.0 : hertz_effective_modulus(e_young, nu, e_young, nu);
  const double g_star = linear ? 0.0 : hertz_effective_shear_modulus(e_young, nu, e_young, nu);
  if (neighbors_.built_for(n)) {
    neighbors_.for_each_pair([&](std::uint32_t i, std::uint32_t j, std::uint8_t s, const Vec3&) {
      const Vec3 d = p.position(j) + domain_.shift_vector(s) - p.position(i);
      const double reach = p.radius[i] + p.radius[j];
      const double distance2 = norm2(d);
      if (distance2 > reach * reach)
        return;
      ContactStiffness c;
      if (linear) {
        c.normal = series_stiffness(p.stiffness[i], p.stiffness[j]);
        c.tangential = contact_.shear_normal_ratio * c.normal;
      } else {
        c = hertz_mindlin_stiffness(e_star, g_star, p.radius[i] * p.radius[j] / reach,
                                    reach - std::sqrt(distance2));
      }
      // The extension stiffens the normal spring only (water elements, Eq. 5.4).
      const double k_extra = contact_extension_ ? contact_extension_->pair_stiffness(i, j) : 0.0;
      const double k = std::max(c.tangential, c.normal + k_extra);
      k_sum[i] += k;
      k_sum[j] += k;
      if (rolling) {
        const double k_r =
            rolling_stiffness(c.normal, mu_r, rolling_radius(p.radius[i], p.radius[j]));
        k_rotation[i] += k_r;
        k_rotation[j] += k_r;
      }
    });
  }
  for (std::size_t b = 0; b < bonds_.size(); ++b) {
    if (bonds_.broken[b])
      continue;
    const auto& pr = bonds_.properties[b];
    for (std::uint32_t m : {bonds_.i[b], bonds_.j[b]}) {
      k_sum[m] += std::max(pr.normal_stiffness, pr.shear_stiffness) * pr.area();
      k_rotation[m] += pr.normal_stiffness * pr.inertia();
    }
  }
  // Hertz-Mindlin moduli of each wall's contacts, as compute_wall_forces takes them.
  std::vector<double> wall_e_star(walls_.size(), 0.0), wall_g_star(walls_.size(), 0.0);
  if (!linear)
    for (std::size_t wi = 0; wi < walls_.size(); ++wi) {
      const Wall& w = walls_[wi];
      wall_e_star[wi] = hertz_effective_modulus(e_young, nu, w.young_modulus, w.poisson_ratio);
      wall_g_star[wi] =
          hertz_effective_shear_modulus(e_young, nu, w.young_modulus, w.poisson_ratio);
    }
  double dt = 1.0e300;
  const double g = e_young / (2.0 * (1.0 + nu));
  for (std::size_t i = 0; i < n; ++i) {
    if (p.is_removed(i))
      continue;
    double k = k_sum[i];
    for (std::size_t wi = 0; wi < walls_.size(); ++wi) {
      const Wall& w = walls_[wi];
      const WallContactGeometry geo = w.contact(p.position(i), p.radius[i]);
      if (!(geo.overlap >= 0.0))
        continue;
      ContactStiffness c;
      if (linear) {
        c.normal = series_stiffness(p.stiffness[i], w.stiffness);
        c.tangential = w.shear_normal_ratio * c.normal;
      } else {
        c = hertz_mindlin_stiffness(wall_e_star[wi], wall_g_star[wi], p.radius[i], geo.overlap);
      }
      const double k_extra = contact_extension_ ? contact_extension_->wall_stiffness(wi, i) : 0.0;
      k += std::max(c.tangential, c.normal + k_extra);
      if (rolling)
        k_rotation[i] += rolling_stiffness(c.normal, mu_r, rolling_radius(p.radius[i], 0.0));
    }
    if (linear)
      k = std::max(k, p.stiffness[i]);
    if (k > 0.0)
      dt = std::min(dt, std::sqrt(p.mass[i] / k));
    if (k_rotation[i] > 0.0)
      dt = std::min(dt, std::sqrt(1.0 / (p.inv_inertia[i] * k_rotation[i])));
    if (!linear)
      dt = std::min(dt, rayleigh_time_step(p.radius[i], p.mass[i], g, nu));
  }
  return dt;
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

void Simulation::map_bonds_to_pairs() {
  const std::vector<NeighborBlock>& blocks = neighbors_.blocks();
  bond_of_entry_.resize(blocks.size());
  for (std::size_t b = 0; b < blocks.size(); ++b)
    bond_of_entry_[b].assign(blocks[b].partner.size(), kNoBond);
  unlisted_bonds_.clear();
  listed_bonds_ = 0;
  const bool band_excluded = neighbors_.band_pairs_excluded();
  const std::uint8_t* flags = particles_.flags.data();
  for (std::size_t b = 0; b < bonds_.size(); ++b) {
    if (bonds_.broken[b])
      continue;
    const std::uint32_t i = bonds_.i[b], j = bonds_.j[b];
    // A bond between two band particles is in neither loop: no force, no break.
    if (band_excluded && (flags[i] & flags[j] & flag_band) != 0)
      continue;
    std::size_t block = 0;
    std::uint32_t entry = 0;
    // The list holds (i, j) in i's segment for i < j, the orientation of the bond state.
    if (i < j && neighbors_.locate(i, j, block, entry)) {
      bond_of_entry_[block][entry] = static_cast<std::uint32_t>(b);
      ++listed_bonds_;
    } else {
      unlisted_bonds_.push_back(static_cast<std::uint32_t>(b));
    }
  }
  bond_map_valid_ = true;
  bond_map_builds_ = neighbors_.n_builds();
  bond_map_size_ = bonds_.size();
}

template <bool kEnergy>
void Simulation::compute_pair_forces() {
  // Rolling resistance and bonds are template parameters too, so that the default loop carries
  // none of them.
  const bool linear = contact_.law == ContactLaw::linear;
  if (!kEnergy && contact_.vector_pair_loop && linear && !contact_.rolling_resistance &&
      contact_extension_ == nullptr &&
      (listed_bonds_ > 0 && bond_map_valid_ ? batched_pair_force_loop<true>()
                                            : batched_pair_force_loop<false>()))
    return;
  if (contact_.rolling_resistance) {
    if (linear)
      dispatch_pair_force_loop<ContactLaw::linear, kEnergy, true>();
    else
      dispatch_pair_force_loop<ContactLaw::hertz_mindlin, kEnergy, true>();
  } else {
    if (linear)
      dispatch_pair_force_loop<ContactLaw::linear, kEnergy, false>();
    else
      dispatch_pair_force_loop<ContactLaw::hertz_mindlin, kEnergy, false>();
  }
}

template <ContactLaw L, bool kEnergy, bool kRolling>
void Simulation::dispatch_pair_force_loop() {
  if (listed_bonds_ > 0 && bond_map_valid_)
    pair_force_loop<L, kEnergy, kRolling, true>();
  else
    pair_force_loop<L, kEnergy, kRolling, false>();
}

template <ContactLaw L, bool kEnergy, bool kRolling, bool kBonded>
void Simulation::pair_force_loop() {
  ParticleSystem& p = particles_;
  std::vector<NeighborBlock>& blocks = neighbors_.blocks();
  const double dt = dt_;
  const double zeta = zeta_;
  const double mu = contact_.friction;
  const double ratio = contact_.shear_normal_ratio;
  const double sqrt_ratio = std::sqrt(ratio);
  const double e_star =
      L == ContactLaw::hertz_mindlin
          ? hertz_effective_modulus(contact_.young_modulus, contact_.poisson_ratio,
                                    contact_.young_modulus, contact_.poisson_ratio)
          : 0.0;
  const double g_star =
      L == ContactLaw::hertz_mindlin
          ? hertz_effective_shear_modulus(contact_.young_modulus, contact_.poisson_ratio,
                                          contact_.young_modulus, contact_.poisson_ratio)
          : 0.0;
  const double* x = p.x.data();
  const double* y = p.y.data();
  const double* z = p.z.data();
  const double* vx = p.vx.data();
  const double* vy = p.vy.data();
  const double* vz = p.vz.data();
  const double* wx = p.wx.data();
  const double* wy = p.wy.data();
  const double* wz = p.wz.data();
  const double* rad = p.radius.data();
  const double* mass = p.mass.data();
  const double* kp = p.stiffness.data();
  const double* inv_inertia = p.inv_inertia.data();
  const Domain& domain = domain_;
  const ContactNormalExtension* extension = contact_extension_;
  const double mu_r = contact_.rolling_friction;
  const double eta_r = contact_.rolling_damping;
  std::uint8_t* bond_broken = bonds_.broken.data();
  BondState* bond_state = bonds_.state.data();
  const BondProperties* bond_properties = bonds_.properties.data();

#pragma omp parallel num_threads(n_threads_)
  {
    const int t = omp_get_thread_num();
    const ForceSink sink = thread_sink(t, p, buffers_);
    ThreadSums local;
    auto& failures = bond_failures_[static_cast<std::size_t>(t)];
    const PairLoopShare share = pair_loop_share(blocks, p.size(), t, omp_get_num_threads());
    zero_forces(p, share.zero_begin, share.zero_end);
#pragma omp barrier
    for (std::size_t b = share.first_block; b < share.end_block; ++b) {
      NeighborBlock& blk = blocks[b];
      const std::uint32_t* start = blk.start.data();  // by particle index - blk.begin
      const std::uint32_t* partner = blk.partner.data();
      const std::uint8_t* shift = blk.shift.data();
      Vec3* shear = blk.shear.data();
      // Rolling histories exist once the list was built with rolling resistance on (setup()).
      const bool roll_block = kRolling && !blk.rolling.empty();
      Vec3* rolling = blk.rolling.data();
      const std::uint32_t* bond_of = kBonded ? bond_of_entry_[b].data() : nullptr;
      for (std::size_t li = 0; li < blk.end - blk.begin; ++li) {
        const std::size_t i = blk.begin + li;
        const double xi = x[i], yi = y[i], zi = z[i], ri = rad[i], ki = kp[i], mi = mass[i];
        const Vec3 vi{vx[i], vy[i], vz[i]}, wi{wx[i], wy[i], wz[i]};
        Vec3 fi{0, 0, 0}, ti{0, 0, 0};
        for (std::uint32_t k = start[li]; k < start[li + 1]; ++k) {
          const std::uint32_t j = partner[k];
          const Vec3& sv = domain.shift_vector(shift[k]);
          const Vec3 d{x[j] + sv.x - xi, y[j] + sv.y - yi, z[j] + sv.z - zi};
          const double rsum = ri + rad[j];
          const double d2 = norm2(d);
          const std::uint32_t bond = kBonded ? bond_of[k] : kNoBond;
          const bool touching = d2 < rsum * rsum;
          if (!touching) {
            if (shear[k].x != 0.0 || shear[k].y != 0.0 || shear[k].z != 0.0)
              shear[k] = Vec3{};
            if (roll_block)
              rolling[k] = Vec3{};
            // A bond holds its grains also apart from each other.
            if (!kBonded || bond == kNoBond)
              continue;
          }
          const double dist = std::sqrt(d2);
          const Vec3 nrm = (1.0 / dist) * d;
          const double overlap = rsum - dist;
          const double ai = ri - 0.5 * overlap, aj = rad[j] - 0.5 * overlap;
          const Vec3 vj{vx[j], vy[j], vz[j]}, wj{wx[j], wy[j], wz[j]};
          // Velocity of i's contact point relative to j's.
          const Vec3 v_rel = vi - vj + cross(ai * wi + aj * wj, nrm);
          // Everything the pair applies is summed first, so that j is written once and the
          // torque of the force about each centre takes one cross product: the force on i,
          // f_pair, acts at the contact point; m_pair is a pure moment on i (-m_pair on j).
          Vec3 f_pair{0.0, 0.0, 0.0}, m_pair{0.0, 0.0, 0.0};
          if constexpr (kBonded) {
            if (bond != kNoBond && !bond_broken[bond]) {
              BondState& st = bond_state[bond];
              const BondProperties& pr = bond_properties[bond];
              const BondFailure mode = parallel_bond_update(pr, nrm, v_rel, wi - wj, dt, st);
              if (mode != BondFailure::none) {
                bond_broken[bond] = 1;
                failures.emplace_back(bond, mode);
              } else {
                f_pair = parallel_bond_force(st, nrm);
                m_pair = parallel_bond_moment(st, nrm);
                if constexpr (kEnergy)
                  local.strain += parallel_bond_strain_energy(pr, st);
              }
            }
            if (!touching) {
              const Vec3 nxf = cross(nrm, f_pair);
              fi += f_pair;
              ti += ai * nxf + m_pair;
              sink.add(j, -f_pair, aj * nxf - m_pair);
              continue;
            }
          }
          ContactEnergy e;
          Vec3 f;
          const double fn_extra = extension ? extension->pair_force(i, j, sv, overlap) : 0.0;
          double kn_tangent, fn_elastic;  // for the rolling spring
          if constexpr (L == ContactLaw::linear) {
            // Series stiffness (Eq. 4.9) and dashpots for the restitution.
            const ContactCoefficients c =
                linear_pair_coefficients(ki, kp[j], mi, mass[j], ratio, sqrt_ratio, zeta, mu);
            kn_tangent = c.kn;
            fn_elastic = linear_normal_force(c.kn, overlap);
            f = spring_dashpot_force<kEnergy>(c, fn_elastic, nrm, v_rel, dt, shear[k], &e,
                                              fn_extra);
            if constexpr (kEnergy)
              e.strain += 0.5 * c.kn * overlap * overlap +
                          (extension ? extension->pair_energy(i, j, sv, overlap) : 0.0);
          } else {
            const double m_eff = effective_mass(mi, mass[j]);
            const double r_star = ri * rad[j] / rsum;
            const ContactCoefficients c =
                hertz_mindlin_coefficients(e_star, g_star, r_star, overlap, zeta, m_eff, mu);
            kn_tangent = 1.5 * c.kn;  // 2 E* a
            fn_elastic = hertz_normal_force(e_star, r_star, overlap);
            f = spring_dashpot_force<kEnergy>(c, fn_elastic, nrm, v_rel, dt, shear[k], &e,
                                              fn_extra);
            if constexpr (kEnergy)
              e.strain += hertz_strain_energy(e_star, r_star, overlap) +
                          (extension ? extension->pair_energy(i, j, sv, overlap) : 0.0);
          }
          if (roll_block) {
            const double r_r = rolling_radius(ri, rad[j]);
            RollingCoefficients rc;
            rc.stiffness = rolling_stiffness(kn_tangent, mu_r, r_r);
            rc.limit = rolling_limit(mu_r, r_r, fn_elastic);
            rc.damping = rolling_damping(eta_r,
                                         rolling_inertia(1.0 / inv_inertia[i], mi, ri,
                                                         1.0 / inv_inertia[j], mass[j], rad[j]),
                                         rc.stiffness);
            m_pair += rolling_resistance_moment<kEnergy>(rc, nrm, wi - wj, dt, rolling[k], &e);
          }
          if constexpr (kBonded)
            f_pair += f;
          else
            f_pair = f;
          const Vec3 nxf = cross(nrm, f_pair);
          fi += f_pair;
          if (kBonded || roll_block) {
            ti += ai * nxf + m_pair;
            sink.add(j, -f_pair, aj * nxf - m_pair);
          } else {
            ti += ai * nxf;
            sink.add(j, -f_pair, aj * nxf);
          }
          ++local.contacts;
          if constexpr (kEnergy) {
            local.strain += e.strain;
            local.damping += e.damping;
            local.friction += e.friction;
          }
        }
        sink.add(i, fi, ti);
      }
    }
    ThreadSums& s = sums_[static_cast<std::size_t>(t)];
    s.lowest_written = std::min(s.lowest_written, share.lowest_written);
    s.contacts += local.contacts;
    s.strain += local.strain;
    s.damping += local.damping;
    s.friction += local.friction;
  }
}

template <bool kBonded>
bool Simulation::batched_pair_force_loop() {
#if defined(SANDBRIDGE_LINEAR_PAIR_BATCH)
  ParticleSystem& p = particles_;
  std::vector<NeighborBlock>& blocks = neighbors_.blocks();
  LinearPairState state{p.x.data(),
                        p.y.data(),
                        p.z.data(),
                        p.vx.data(),
                        p.vy.data(),
                        p.vz.data(),
                        p.wx.data(),
                        p.wy.data(),
                        p.wz.data(),
                        p.radius.data(),
                        p.stiffness.data(),
                        p.mass.data(),
                        &domain_.shift_vector(0).x,
                        p.size(),
                        dt_,
                        zeta_,
                        contact_.friction,
                        contact_.shear_normal_ratio,
                        std::sqrt(contact_.shear_normal_ratio)};
  const double dt = dt_;
  std::uint8_t* bond_broken = bonds_.broken.data();
  BondState* bond_state = bonds_.state.data();
  const BondProperties* bond_properties = bonds_.properties.data();
#pragma omp parallel num_threads(n_threads_)
  {
    const int t = omp_get_thread_num();
    const ForceSink sink = thread_sink(t, p, buffers_);
    auto& failures = bond_failures_[static_cast<std::size_t>(t)];
    std::size_t contacts = 0;
    LinearPairLoads loads;
    const PairLoopShare share = pair_loop_share(blocks, p.size(), t, omp_get_num_threads());
    zero_forces(p, share.zero_begin, share.zero_end);
#pragma omp barrier
    // The thread's blocks from the last to the first, each block's entries in order. Partners
    // j > i lie mostly in the next cell layers, that is in the next block or two: walked
    // backwards, their state was read (and their force written) by the block before, as its
    // own particles, and is still in cache. (Walking the entries backwards too was slower:
    // the owners' arrays are then read from high addresses to low.)
    for (std::size_t b = share.end_block; b-- > share.first_block;) {
      NeighborBlock& blk = blocks[b];
      const std::uint32_t* bond_of = kBonded ? bond_of_entry_[b].data() : nullptr;
      const std::uint32_t count = static_cast<std::uint32_t>(blk.end - blk.begin);
      const std::uint32_t first = blk.start[0], end = blk.start[count];
      std::uint32_t cursor = 0;  // owner of the batch's first entry (entry_owners)
      std::size_t current = blk.begin;
      // The force on i is summed over its consecutive entries and added once.
      Vec3 fi{0, 0, 0}, ti{0, 0, 0};
      alignas(32) std::uint32_t owner[8];
      for (std::uint32_t k = first; k < end; k += 8) {
        const int lanes = static_cast<int>(std::min<std::uint32_t>(8, end - k));
        prefetch_list_ahead(blk, k, bond_of);
        const __m256i owners = entry_owners(blk.start.data(), count, k, lanes, cursor);
        _mm256_store_si256(reinterpret_cast<__m256i*>(owner), owners);
        __mmask8 bonded = 0;
        const std::uint32_t* bond_of_lane = kBonded ? bond_of + k : nullptr;
        if constexpr (kBonded)
          for (int l = 0; l < lanes; ++l) {
            const std::uint32_t bond = bond_of_lane[l];
            if (bond != kNoBond && !bond_broken[bond])
              bonded = static_cast<__mmask8>(bonded | (1u << l));
          }
        // Entries are sorted by owner: the first lane's is the lowest, the last lane's (now the
        // cursor) the highest.
        linear_pair_batch<kBonded>(state, static_cast<std::uint32_t>(blk.begin), owners, owner[0],
                                   cursor, &blk.partner[k], &blk.shift[k], &blk.shear[k], lanes,
                                   loads, bonded);
        if constexpr (kBonded) {
          // The parallel bonds of the batch, as the scalar loop's parallel_bond_update.
          const BondLaneFailures broke =
              parallel_bond_batch(bond_properties, bond_state, bond_of_lane, bonded, dt, loads);
          for (unsigned m = broke.tension | broke.shear; m != 0; m &= m - 1) {
            const int l = __builtin_ctz(m);
            bond_broken[bond_of_lane[l]] = 1;
            failures.emplace_back(bond_of_lane[l], (broke.tension >> l) & 1u ? BondFailure::tension
                                                                             : BondFailure::shear);
          }
        }
        for (unsigned m = loads.active; m != 0; m &= m - 1) {
          const int l = __builtin_ctz(m);
          const std::size_t i = blk.begin + owner[l];
          if (i != current) {
            sink.add(current, fi, ti);
            current = i;
            fi = ti = Vec3{0, 0, 0};
          }
          const Vec3 f{loads.fx[l], loads.fy[l], loads.fz[l]};
          const Vec3 t_j{loads.tjx[l], loads.tjy[l], loads.tjz[l]};
          fi += f;
          ti += Vec3{loads.tix[l], loads.tiy[l], loads.tiz[l]};
          sink.add(blk.partner[k + static_cast<std::uint32_t>(l)], -f, t_j);
        }
        contacts += static_cast<std::size_t>(__builtin_popcount(loads.touching));
      }
      if (end > first)
        sink.add(current, fi, ti);
    }
    ThreadSums& s = sums_[static_cast<std::size_t>(t)];
    s.lowest_written = std::min(s.lowest_written, share.lowest_written);
    s.contacts += contacts;
  }
  return true;
#else
  return false;
#endif
}

template <bool kEnergy>
void Simulation::compute_bond_forces() {
  // Bonds whose pair is in the neighbour list were updated in the pair loop.
  const std::size_t nb = unlisted_bonds_.size();
  if (nb == 0)
    return;
  ParticleSystem& p = particles_;
  const double dt = dt_;
#pragma omp parallel num_threads(n_threads_)
  {
    const int t = omp_get_thread_num();
    const ForceSink sink = thread_sink(t, p, buffers_);
    auto& failures = bond_failures_[static_cast<std::size_t>(t)];
    double strain = 0.0;
#pragma omp for schedule(static)
    for (std::size_t u = 0; u < nb; ++u) {
      const std::size_t b = unlisted_bonds_[u];
      if (bonds_.broken[b])
        continue;
      const std::uint32_t i = bonds_.i[b], j = bonds_.j[b];
      const Vec3 d = domain_.minimum_image(p.position(j) - p.position(i));
      const double dist = std::sqrt(norm2(d));
      const Vec3 nrm = (1.0 / dist) * d;
      const double overlap = p.radius[i] + p.radius[j] - dist;
      const double ai = p.radius[i] - 0.5 * overlap, aj = p.radius[j] - 0.5 * overlap;
      const Vec3 wi = p.spin(i), wj = p.spin(j);
      const Vec3 v_rel = p.velocity(i) - p.velocity(j) + cross(ai * wi + aj * wj, nrm);
      BondState& s = bonds_.state[b];
      const BondProperties& pr = bonds_.properties[b];
      const BondFailure mode = parallel_bond_update(pr, nrm, v_rel, wi - wj, dt, s);
      if (mode != BondFailure::none) {
        bonds_.broken[b] = 1;
        failures.emplace_back(b, mode);
        continue;
      }
      const BondLoad load = parallel_bond_load(s, nrm, ai, aj);
      sink.add(i, load.force_i, load.torque_i);
      sink.add(j, -load.force_i, load.torque_j);
      if constexpr (kEnergy)
        strain += parallel_bond_strain_energy(pr, s);
    }
    ThreadSums& s = sums_[static_cast<std::size_t>(t)];
    s.strain += strain;
    s.lowest_written = 0;  // a bond's ends lie anywhere
  }
}

void Simulation::record_bond_breaks() {
  // Breaks in bond order, whatever the thread count.
  std::vector<std::pair<std::size_t, BondFailure>> all;
  for (auto& f : bond_failures_)
    all.insert(all.end(), f.begin(), f.end());
  if (all.empty())
    return;
  std::sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  const ParticleSystem& p = particles_;
  for (const auto& [b, mode] : all) {
    const std::uint32_t i = bonds_.i[b], j = bonds_.j[b];
    const Vec3 d = domain_.minimum_image(p.position(j) - p.position(i));
    const double f = p.radius[i] / (p.radius[i] + p.radius[j]);
    BondBreak br;
    br.time = time_;
    br.position = p.position(i) + f * d;
    br.mode = mode;
    br.id_i = p.id[i];
    br.id_j = p.id[j];
    bonds_.breaks.push_back(br);
  }
}

template <bool kEnergy>
void Simulation::compute_wall_forces() {
  if (walls_.empty())
    return;
  ParticleSystem& p = particles_;
  const std::size_t n = p.size();
  const double dt = dt_;
  const double zeta = zeta_;
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    Wall& wall = walls_[w];
    Vec3* shear = wall_shear_[w].data();
    Vec3* rolling =
        contact_.rolling_resistance && w < wall_rolling_.size() ? wall_rolling_[w].data() : nullptr;
    const double e_star = hertz_effective_modulus(contact_.young_modulus, contact_.poisson_ratio,
                                                  wall.young_modulus, wall.poisson_ratio);
    const double g_star = hertz_effective_shear_modulus(
        contact_.young_modulus, contact_.poisson_ratio, wall.young_modulus, wall.poisson_ratio);
    const int nt = n_threads_;
    std::vector<Vec3> force(static_cast<std::size_t>(nt));
    std::vector<double> fn_sum(static_cast<std::size_t>(nt), 0.0),
        k_sum(static_cast<std::size_t>(nt), 0.0);
    std::vector<long> count(static_cast<std::size_t>(nt), 0);
#pragma omp parallel num_threads(n_threads_)
    {
      const std::size_t t = static_cast<std::size_t>(omp_get_thread_num());
      double strain = 0.0, damping = 0.0, friction = 0.0;
#pragma omp for schedule(static)
      for (std::size_t i = 0; i < n; ++i) {
        if (p.is_removed(i))
          continue;
        const WallContactGeometry g = wall.contact(p.position(i), p.radius[i]);
        if (!(g.overlap > 0.0)) {
          shear[i] = Vec3{};
          if (rolling)
            rolling[i] = Vec3{};
          continue;
        }
        const double a = p.radius[i] - 0.5 * g.overlap;
        const Vec3 v_rel = p.velocity(i) + cross(a * p.spin(i), g.normal) - g.wall_velocity;
        ContactEnergy e;
        Vec3 f;
        double kn, fn_elastic;
        const double fn_extra =
            contact_extension_ ? contact_extension_->wall_force(w, i, g.overlap) : 0.0;
        if (contact_.law == ContactLaw::linear) {
          kn = series_stiffness(p.stiffness[i], wall.stiffness);  // Eq. 4.9
          const ContactCoefficients c =
              linear_coefficients(kn, wall.shear_normal_ratio, zeta, p.mass[i], wall.friction);
          fn_elastic = linear_normal_force(kn, g.overlap);
          f = spring_dashpot_force<kEnergy>(c, fn_elastic, g.normal, v_rel, dt, shear[i], &e,
                                            fn_extra);
          if constexpr (kEnergy)
            e.strain += 0.5 * kn * g.overlap * g.overlap;
        } else {
          const double r_star = p.radius[i];
          const ContactCoefficients c = hertz_mindlin_coefficients(
              e_star, g_star, r_star, g.overlap, zeta, p.mass[i], wall.friction);
          kn = 1.5 * c.kn;  // tangent stiffness 2 E* a
          fn_elastic = hertz_normal_force(e_star, r_star, g.overlap);
          f = spring_dashpot_force<kEnergy>(c, fn_elastic, g.normal, v_rel, dt, shear[i], &e,
                                            fn_extra);
          if constexpr (kEnergy)
            e.strain += hertz_strain_energy(e_star, r_star, g.overlap);
        }
        if constexpr (kEnergy)
          if (contact_extension_)
            e.strain += contact_extension_->wall_energy(w, i, g.overlap);
        Vec3 tq = a * cross(g.normal, f);
        if (rolling) {
          // A wall does not turn: the rolling radius and inertia are the sphere's own.
          const double r_r = p.radius[i];
          RollingCoefficients rc;
          rc.stiffness = rolling_stiffness(kn, contact_.rolling_friction, r_r);
          rc.limit = rolling_limit(contact_.rolling_friction, r_r, fn_elastic);
          rc.damping = rolling_damping(
              contact_.rolling_damping,
              rolling_inertia(1.0 / p.inv_inertia[i], p.mass[i], r_r, 0.0, 0.0, 0.0), rc.stiffness);
          tq += rolling_resistance_moment<kEnergy>(rc, g.normal, p.spin(i), dt, rolling[i], &e);
        }
        p.fx[i] += f.x;
        p.fy[i] += f.y;
        p.fz[i] += f.z;
        p.tx[i] += tq.x;
        p.ty[i] += tq.y;
        p.tz[i] += tq.z;
        force[t] -= f;
        fn_sum[t] -= dot(f, g.normal);
        // The servo gain follows the whole normal stiffness, the extension's included.
        k_sum[t] += kn + (contact_extension_ ? contact_extension_->wall_stiffness(w, i) : 0.0);
        ++count[t];
        if constexpr (kEnergy) {
          strain += e.strain;
          damping += e.damping;
          friction += e.friction;
        }
      }
      sums_[t].strain += strain;
      sums_[t].damping += damping;
      sums_[t].friction += friction;
    }
    wall.force = Vec3{};
    wall.normal_force = 0.0;
    wall.stiffness_sum = 0.0;
    wall.n_contacts = 0;
    for (std::size_t t = 0; t < static_cast<std::size_t>(nt); ++t) {
      wall.force += force[t];
      wall.normal_force += fn_sum[t];
      wall.stiffness_sum += k_sum[t];
      wall.n_contacts += count[t];
    }
  }
}

void Simulation::integrate() {
  for (const auto& constraint : constraints_)
    constraint->apply(particles_, time_, dt_);
  if (energy_on_)
    integrate_impl<true>();
  else
    integrate_impl<false>();
  for (auto& w : walls_) {
    const Vec3 v_before = w.velocity;
    const double vr_before = w.radial_velocity;
    w.update_servo(dt_);
    if (energy_on_)
      energy_.external_work += boundary_work(w, 0.5 * (v_before + w.velocity),
                                             0.5 * (vr_before + w.radial_velocity), dt_);
    w.advance(dt_);
  }
  time_ += dt_;
  ++n_steps_;
}

template <bool kEnergy>
void Simulation::integrate_impl() {
  ParticleSystem& p = particles_;
  const std::size_t n = p.size();
  const double dt = dt_;
  const double alpha = integration_.local_damping;
  const Vec3 g = integration_.gravity;
  const bool ext = p.has_external_force();
  const std::size_t nb = buffers_.size();
  if constexpr (!kEnergy) {
    // Fast path: the same update as below without the energy terms (update_particles).
    const UpdateArrays arrays{p.x.data(),
                              p.y.data(),
                              p.z.data(),
                              p.vx.data(),
                              p.vy.data(),
                              p.vz.data(),
                              p.wx.data(),
                              p.wy.data(),
                              p.wz.data(),
                              p.fx.data(),
                              p.fy.data(),
                              p.fz.data(),
                              p.tx.data(),
                              p.ty.data(),
                              p.tz.data(),
                              p.mass.data(),
                              p.inv_mass.data(),
                              p.inv_inertia.data(),
                              ext ? p.efx.data() : nullptr,
                              ext ? p.efy.data() : nullptr,
                              ext ? p.efz.data() : nullptr,
                              p.flags.data()};
    const NeighborList& nl = neighbors_;
    const bool track = nl.built_for(n);
    double disp2 = 0.0;
    const NeighborList::BuildPositions built = nl.build_positions();
    const std::size_t dirty_from = nb > 0 ? std::min(buffers_dirty_from_, n) : n;
    buffers_dirty_from_ = n;
    const auto update = [&](auto track_case, auto external_case) {
      constexpr bool kTrack = decltype(track_case)::value;
      constexpr bool kExternal = decltype(external_case)::value;
      double largest = 0.0;
#pragma omp parallel num_threads(n_threads_) reduction(max : largest)
      {
        // Each thread adds the other threads' contact sums into its own share of the particles
        // first, so that the update below is one loop without branches in vector lanes.
        // Shares of whole cache lines: ceil(n / T) rounded up to a multiple of 8.
        const std::size_t nt = static_cast<std::size_t>(omp_get_num_threads());
        const std::size_t share = ((n + nt - 1) / nt + 7) / 8 * 8;
        const std::size_t lo = std::min(n, share * static_cast<std::size_t>(omp_get_thread_num()));
        const std::size_t hi = std::min(n, lo + share);
        double* __restrict fx = arrays.fx;
        double* __restrict fy = arrays.fy;
        double* __restrict fz = arrays.fz;
        double* __restrict tx = arrays.tx;
        double* __restrict ty = arrays.ty;
        double* __restrict tz = arrays.tz;
        for (std::size_t b = 0; b < nb; ++b) {
          double* __restrict buf = buffers_[b].data();
#pragma omp simd
          for (std::size_t i = std::max(lo, dirty_from); i < hi; ++i) {
            fx[i] += buf[i];
            fy[i] += buf[n + i];
            fz[i] += buf[2 * n + i];
            tx[i] += buf[3 * n + i];
            ty[i] += buf[4 * n + i];
            tz[i] += buf[5 * n + i];
            buf[i] = buf[n + i] = buf[2 * n + i] = 0.0;
            buf[3 * n + i] = buf[4 * n + i] = buf[5 * n + i] = 0.0;
          }
        }
        largest = update_particles<kTrack, kExternal>(arrays, lo, hi, dt, alpha, g, built);
      }
      return largest;
    };
    using yes = std::true_type;
    using no = std::false_type;
    if (track)
      disp2 = ext ? update(yes{}, yes{}) : update(yes{}, no{});
    else
      disp2 = ext ? update(no{}, yes{}) : update(no{}, no{});
    // Fixed particles move too; they are few, checked here.
    for (std::size_t i = 0; i < n && track; ++i)
      if (p.flags[i] & flag_fixed)
        disp2 = std::max(disp2, nl.displacement_squared(i, p.x[i], p.y[i], p.z[i]));
    max_displacement2_ = track ? disp2 : -1.0;
    return;
  }
  const std::size_t dirty_from = buffers_dirty_from_;
  buffers_dirty_from_ = n;
#pragma omp parallel num_threads(n_threads_)
  {
    const std::size_t t = static_cast<std::size_t>(omp_get_thread_num());
    double kinetic = 0.0, local = 0.0, external = 0.0;
#pragma omp for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      double f[3] = {p.fx[i], p.fy[i], p.fz[i]};
      double m[3] = {p.tx[i], p.ty[i], p.tz[i]};
      for (std::size_t b = 0; b < nb && i >= dirty_from; ++b) {
        double* buf = buffers_[b].data();
        for (std::size_t c = 0; c < 3; ++c) {
          f[c] += buf[c * n + i];
          m[c] += buf[(c + 3) * n + i];
          buf[c * n + i] = 0.0;
          buf[(c + 3) * n + i] = 0.0;
        }
      }
      if (p.is_removed(i))
        continue;
      double* v[3] = {&p.vx[i], &p.vy[i], &p.vz[i]};
      double* w[3] = {&p.wx[i], &p.wy[i], &p.wz[i]};
      if (p.is_fixed(i)) {
        p.x[i] += *v[0] * dt;
        p.y[i] += *v[1] * dt;
        p.z[i] += *v[2] * dt;
        p.fx[i] = f[0];
        p.fy[i] = f[1];
        p.fz[i] = f[2];
        continue;
      }
      const double mi = p.mass[i], im = p.inv_mass[i], ii = p.inv_inertia[i];
      double fe[3] = {mi * g.x, mi * g.y, mi * g.z};
      if (ext) {
        fe[0] += p.efx[i];
        fe[1] += p.efy[i];
        fe[2] += p.efz[i];
      }
      for (std::size_t c = 0; c < 3; ++c) {
        const double fr = f[c] + fe[c];  // Eq. 3.6: contact + fluid/external + gravity
        const double fd = fr - alpha * std::abs(fr) * sign(*v[c]);
        const double v_old = *v[c];
        const double v_new = v_old + fd * im * dt;  // Eq. 3.4
        *v[c] = v_new;
        f[c] = fr;
        const double md = m[c] - alpha * std::abs(m[c]) * sign(*w[c]);
        const double w_old = *w[c];
        const double w_new = w_old + md * ii * dt;  // Eq. 3.5
        *w[c] = w_new;
        if constexpr (kEnergy) {
          kinetic += 0.5 * mi * v_old * v_new + 0.5 / ii * w_old * w_new;
          const double v_mid = 0.5 * (v_old + v_new), w_mid = 0.5 * (w_old + w_new);
          local += (fr - fd) * v_mid * dt + (m[c] - md) * w_mid * dt;
          external += fe[c] * v_mid * dt;
        }
      }
      p.x[i] += p.vx[i] * dt;
      p.y[i] += p.vy[i] * dt;
      p.z[i] += p.vz[i] * dt;
      p.fx[i] = f[0];
      p.fy[i] = f[1];
      p.fz[i] = f[2];
      p.tx[i] = m[0];
      p.ty[i] = m[1];
      p.tz[i] = m[2];
    }
    if constexpr (kEnergy) {
      sums_[t].kinetic += kinetic;
      sums_[t].local += local;
      sums_[t].external += external;
    }
  }
  max_displacement2_ = -1.0;  // the energy path does not track displacements
  if constexpr (kEnergy) {
    EnergyBudget& e = energy_;
    double kinetic = 0.0, strain = 0.0;
    for (const auto& s : sums_) {
      kinetic += s.kinetic;
      strain += s.strain;
      e.contact_damping += s.damping;
      e.friction += s.friction;
      e.local_damping += s.local;
      e.external_work += s.external;
    }
    e.kinetic = kinetic;
    e.strain = strain;
    if (!energy_started_)
      e.initial = kinetic + strain;
    energy_started_ = true;
  }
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
