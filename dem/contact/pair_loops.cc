// The contact force loops of Simulation: the pairs of the neighbour list under each contact law
// (scalar, and the eight-lane batch of the linear law), the parallel bonds, and the bonds'
// breaks. Next to the laws they evaluate (kernels.h, linear_pair_batch.h, parallel_bond*.h).

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <string>
#include <type_traits>

#include "dem/contact/kernels.h"
#include "dem/contact/linear_pair_batch.h"
#include "dem/contact/parallel_bond_batch.h"
#include "dem/contact/rolling_resistance.h"
#include "dem/core/assert.h"
#include "dem/core/simulation.h"
#include "dem/core/thread_forces.h"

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

}  // namespace

bool Simulation::vector_pair_loop_built() {
#if defined(SANDBRIDGE_LINEAR_PAIR_BATCH)
  return true;
#else
  return false;
#endif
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

template void Simulation::compute_pair_forces<false>();
template void Simulation::compute_pair_forces<true>();
template void Simulation::compute_bond_forces<false>();
template void Simulation::compute_bond_forces<true>();

}  // namespace sandbridge::dem
