#pragma once
// How the threads of the force loops share their work and their sums: each thread's force sink
// (thread 0 the particles' own arrays, the others a buffer each, summed after the loop) and its
// run of neighbour-list blocks. Internal to the force loops (dem/contact/pair_loops.cc and
// Simulation), not an interface.

#include <algorithm>
#include <cstddef>
#include <vector>

#include "dem/core/particles.h"
#include "dem/core/vec3.h"
#include "dem/neighbor/neighbor_list.h"

namespace sandbridge::dem {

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
inline ForceSink thread_sink(int t, ParticleSystem& p,
                             std::vector<ParticleArray<double>>& buffers) {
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

inline PairLoopShare pair_loop_share(const std::vector<NeighborBlock>& blocks, std::size_t n, int t,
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

inline void zero_forces(ParticleSystem& p, std::size_t begin, std::size_t end) {
  for (auto* a : {&p.fx, &p.fy, &p.fz, &p.tx, &p.ty, &p.tz})
    std::fill(a->begin() + static_cast<long>(begin), a->begin() + static_cast<long>(end), 0.0);
}

}  // namespace sandbridge::dem
