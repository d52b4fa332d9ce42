// The explicit integration of Simulation: central differences with PFC local damping
// (thesis Eq. 3.4-3.6), motion constraints, the walls' servo and motion, and the energy terms
// of the budget when it is kept.

#include <omp.h>

#include <algorithm>
#include <cmath>

#include "dem/core/simulation.h"

namespace sandbridge::dem {

namespace {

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

}  // namespace sandbridge::dem
