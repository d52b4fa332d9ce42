#pragma once
// The linear contact law (kernels.h: linear_pair_coefficients, spring_dashpot_force) for eight
// neighbour-list entries at once, in AVX-512 lanes. The same equations as the scalar kernels
// (Eq. 4.9 series stiffness, Eq. 3.1-3.3 spring, dashpot and Coulomb slip, the tangential
// history rotated into the contact plane with its length kept), evaluated for every lane and
// selected by masks: the lanes cannot skip the history rotation's correction or the Coulomb
// scaling as the scalar loop does, but eight contacts share each instruction, and the loads of
// the partners' state are gathers. Covered: the linear law with or without parallel bonds (their
// update, parallel_bond_batch.h, takes the geometry the lanes give), no
// rolling resistance, no contact extension, no energy terms; the caller falls back to the
// scalar loop otherwise. The results agree with the scalar loop to round-off (the order of the
// floating-point operations differs).

#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "dem/core/vec3.h"

#if defined(__AVX512F__)
#define SANDBRIDGE_LINEAR_PAIR_BATCH 1
// gcc 12's AVX-512 intrinsics pass _mm512_undefined_pd() as the merge source of the unmasked
// forms, which -Wmaybe-uninitialized reports wherever they are inlined (fixed in gcc 13).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>
#pragma GCC diagnostic pop
#endif

namespace sandbridge::dem {

/// Read-only particle state and law constants of the batch kernel.
struct LinearPairState {
  const double *x, *y, *z, *vx, *vy, *vz, *wx, *wy, *wz, *radius, *stiffness, *mass;
  const double* shifts;  ///< 27 periodic shift vectors, x y z each (Domain::shift_vector)
  std::size_t n;         ///< number of particles (length of the arrays above)
  double dt, zeta, friction, shear_normal_ratio, sqrt_ratio;
};

/// The contact force on i and its torques about both centres of up to eight entries; lanes
/// whose spheres do not touch have touching's bit clear and nothing else defined. For bonded
/// lanes (the kernel's `bonded` mask) the loads are zero where the spheres do not touch, and the
/// geometry and relative motion the bond update needs are given as well.
struct alignas(64) LinearPairLoads {
  double fx[8], fy[8], fz[8];     ///< on i (j receives the negative)
  double tix[8], tiy[8], tiz[8];  ///< on i
  double tjx[8], tjy[8], tjz[8];  ///< on j
  unsigned touching = 0;          ///< bit l: lane l is a contact
  unsigned active = 0;            ///< touching or bonded
  // Bonded lanes only: unit normal from i to j, contact-point velocity of i relative to j,
  // spin of i relative to j, distances of the contact point from both centres.
  double nx[8], ny[8], nz[8];
  double vx[8], vy[8], vz[8];
  double wx[8], wy[8], wz[8];
  double ai[8], aj[8];
};

#if defined(SANDBRIDGE_LINEAR_PAIR_BATCH)

namespace linear_pair_batch_detail {

constexpr int kNoShift = 13;  ///< Domain::shift_index(0, 0, 0)

struct V3 {
  __m512d x, y, z;
};

inline __m512d dot(const V3& a, const V3& b) {
  return _mm512_fmadd_pd(a.x, b.x, _mm512_fmadd_pd(a.y, b.y, _mm512_mul_pd(a.z, b.z)));
}

inline V3 cross(const V3& a, const V3& b) {
  return {_mm512_fmsub_pd(a.y, b.z, _mm512_mul_pd(a.z, b.y)),
          _mm512_fmsub_pd(a.z, b.x, _mm512_mul_pd(a.x, b.z)),
          _mm512_fmsub_pd(a.x, b.y, _mm512_mul_pd(a.y, b.x))};
}

inline V3 scale(__m512d s, const V3& a) {
  return {_mm512_mul_pd(s, a.x), _mm512_mul_pd(s, a.y), _mm512_mul_pd(s, a.z)};
}

/// base[index] in every lane (the masked form: gcc 12's unmasked one reads an uninitialised
/// source operand).
inline __m512d gather(__m256i index, const double* base) {
  return _mm512_mask_i32gather_pd(_mm512_setzero_pd(), 0xff, index, base, 8);
}

inline V3 gather3(__m256i index, const double* x, const double* y, const double* z) {
  return {gather(index, x), gather(index, y), gather(index, z)};
}

/// rotate_into_plane (parallel_bond.h) in the lanes of `lanes`: u without its component along
/// the unit normal n, scaled back to its length; other lanes are returned unchanged.
inline V3 rotate_into_plane_lanes(V3 u, const V3& n, __mmask8 lanes) {
  const __m512d one = _mm512_set1_pd(1.0);
  const __m512d half = _mm512_set1_pd(0.5);
  const __m512d q = dot(u, n);
  const __mmask8 turned = _mm512_mask_cmp_pd_mask(lanes, q, _mm512_setzero_pd(), _CMP_NEQ_OQ);
  if (turned == 0)
    return u;
  const __m512d before = dot(u, u);
  u = {_mm512_mask_mov_pd(u.x, turned, _mm512_fnmadd_pd(q, n.x, u.x)),
       _mm512_mask_mov_pd(u.y, turned, _mm512_fnmadd_pd(q, n.y, u.y)),
       _mm512_mask_mov_pd(u.z, turned, _mm512_fnmadd_pd(q, n.z, u.z))};
  const __m256 eps_f = _mm256_div_ps(_mm512_cvtpd_ps(_mm512_mul_pd(q, q)),
                                     _mm512_cvtpd_ps(_mm512_mask_mov_pd(one, turned, before)));
  const __m512d eps = _mm512_cvtps_pd(eps_f);
  // 1 + eps/2 + 3 eps^2/8 for eps < 1e-4, else sqrt(before / after).
  __m512d factor = _mm512_fmadd_pd(eps, _mm512_fmadd_pd(_mm512_set1_pd(0.375), eps, half), one);
  // As the scalar kernel, a ratio that is not below 1e-4 (also NaN: q^2 and |u|^2 both
  // underflow in single precision) takes the exact rescaling.
  const __mmask8 small = _mm512_mask_cmp_ps_mask(turned, _mm512_castps256_ps512(eps_f),
                                                 _mm512_set1_ps(1.0e-4f), _CMP_LT_OQ);
  const __mmask8 large = turned & static_cast<__mmask8>(~small);
  if (large != 0) {
    const __m512d after = dot(u, u);
    const __mmask8 positive =
        _mm512_mask_cmp_pd_mask(large, after, _mm512_setzero_pd(), _CMP_GT_OQ);
    factor = _mm512_mask_mov_pd(factor, large, one);
    factor = _mm512_mask_sqrt_pd(factor, positive,
                                 _mm512_div_pd(before, _mm512_mask_mov_pd(one, positive, after)));
  }
  factor = _mm512_mask_mov_pd(one, turned, factor);
  return scale(factor, u);
}

/// The state of the entries' own particles i. Entries are sorted by i, so the eight i of a
/// batch usually lie within eight consecutive particles: one contiguous load and a permute
/// replace the gather then.
class OwnerLoads {
 public:
  OwnerLoads(__m256i ii, std::uint32_t lowest, std::uint32_t highest, std::size_t n)
      : ii_(ii), base_(lowest) {
    near_ = highest - lowest < 8;
    if (near_) {
      const std::size_t left = n - lowest;
      in_range_ = static_cast<__mmask8>(left >= 8 ? 0xffu : (1u << left) - 1u);
      lane_ =
          _mm512_cvtepu32_epi64(_mm256_sub_epi32(ii, _mm256_set1_epi32(static_cast<int>(lowest))));
    }
  }
  __m512d operator()(const double* a) const {
    if (!near_)
      return gather(ii_, a);
    return _mm512_permutexvar_pd(lane_, _mm512_maskz_loadu_pd(in_range_, a + base_));
  }
  V3 operator()(const double* x, const double* y, const double* z) const {
    return {(*this)(x), (*this)(y), (*this)(z)};
  }

 private:
  __m256i ii_;
  std::uint32_t base_;
  bool near_ = false;
  __mmask8 in_range_ = 0;
  __m512i lane_ = _mm512_setzero_si512();
};

/// Masks of the first `count` (0..24) of 24 consecutive doubles, split into three vectors.
inline void thirds(int count, __mmask8& a, __mmask8& b, __mmask8& c) {
  const auto first = [](int k) {
    return static_cast<__mmask8>(k <= 0 ? 0u : k >= 8 ? 0xffu : (1u << k) - 1u);
  };
  a = first(count);
  b = first(count - 8);
  c = first(count - 16);
}

/// Eight consecutive Vec3 (24 doubles) into x, y and z lanes: contiguous loads and permutes,
/// cheaper than three strided gathers.
inline V3 load_vec3s(const double* v, int lanes) {
  __mmask8 ma, mb, mc;
  thirds(3 * lanes, ma, mb, mc);
  const __m512d a = _mm512_maskz_loadu_pd(ma, v);
  const __m512d b = _mm512_maskz_loadu_pd(mb, v + 8);
  const __m512d c = _mm512_maskz_loadu_pd(mc, v + 16);
  // Element e of the 24 is lane e / 3 of component e % 3; indices >= 8 pick the second operand.
  const __m512d xab = _mm512_permutex2var_pd(a, _mm512_setr_epi64(0, 3, 6, 9, 12, 15, 0, 0), b);
  const __m512d yab = _mm512_permutex2var_pd(a, _mm512_setr_epi64(1, 4, 7, 10, 13, 0, 0, 0), b);
  const __m512d zab = _mm512_permutex2var_pd(a, _mm512_setr_epi64(2, 5, 8, 11, 14, 0, 0, 0), b);
  return {_mm512_permutex2var_pd(xab, _mm512_setr_epi64(0, 1, 2, 3, 4, 5, 10, 13), c),
          _mm512_permutex2var_pd(yab, _mm512_setr_epi64(0, 1, 2, 3, 4, 8, 11, 14), c),
          _mm512_permutex2var_pd(zab, _mm512_setr_epi64(0, 1, 2, 3, 4, 9, 12, 15), c)};
}

/// The inverse of load_vec3s: x, y and z lanes stored as `lanes` consecutive Vec3.
inline void store_vec3s(double* v, const V3& u, int lanes) {
  __mmask8 ma, mb, mc;
  thirds(3 * lanes, ma, mb, mc);
  // a = x0 y0 z0 x1 y1 z1 x2 y2, b = z2 x3 y3 z3 x4 y4 z4 x5, c = y5 z5 x6 y6 z6 x7 y7 z7.
  const __m512d xy_a = _mm512_permutex2var_pd(u.x, _mm512_setr_epi64(0, 8, 0, 1, 9, 0, 2, 10), u.y);
  const __m512d a = _mm512_permutex2var_pd(xy_a, _mm512_setr_epi64(0, 1, 8, 3, 4, 9, 6, 7), u.z);
  const __m512d xy_b =
      _mm512_permutex2var_pd(u.x, _mm512_setr_epi64(0, 3, 11, 0, 4, 12, 0, 5), u.y);
  const __m512d b = _mm512_permutex2var_pd(xy_b, _mm512_setr_epi64(10, 1, 2, 11, 4, 5, 12, 7), u.z);
  const __m512d xy_c =
      _mm512_permutex2var_pd(u.x, _mm512_setr_epi64(13, 0, 6, 14, 0, 7, 15, 0), u.y);
  const __m512d c = _mm512_permutex2var_pd(xy_c, _mm512_setr_epi64(0, 13, 2, 3, 14, 5, 6, 15), u.z);
  _mm512_mask_storeu_pd(v, ma, a);
  _mm512_mask_storeu_pd(v + 8, mb, b);
  _mm512_mask_storeu_pd(v + 16, mc, c);
}

}  // namespace linear_pair_batch_detail

/// The particles (offsets within their block) that own list entries k .. k + 7, from the
/// block's entry offsets `start` (particle m owns entries start[m] .. start[m + 1] - 1, `count`
/// particles). `cursor` is the owner of entry k on entry and the owner of the last lane on
/// return; the entries are visited in order.
[[gnu::always_inline]] inline __m256i entry_owners(const std::uint32_t* start, std::uint32_t count,
                                                   std::uint32_t k, int lanes,
                                                   std::uint32_t& cursor) {
  while (start[cursor + 1] <= k)
    ++cursor;
  const __m256i entry = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(k)),
                                         _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
  // The owner of an entry is the cursor plus the number of later particles that start at or
  // before it: eight broadcasts and compares cover owners up to seven particles on.
  __m256i owner = _mm256_set1_epi32(static_cast<int>(cursor));
  const std::uint32_t reach = std::min<std::uint32_t>(8, count - cursor);
  for (std::uint32_t m = 1; m < reach; ++m) {
    const __mmask8 started =
        _mm256_cmple_epu32_mask(_mm256_set1_epi32(static_cast<int>(start[cursor + m])), entry);
    owner = _mm256_mask_add_epi32(owner, started, owner, _mm256_set1_epi32(1));
  }
  alignas(32) std::uint32_t lane_owner[8];
  _mm256_store_si256(reinterpret_cast<__m256i*>(lane_owner), owner);
  std::uint32_t last = lane_owner[lanes - 1];
  if (last == cursor + 7 && last + 1 < count &&
      start[last + 1] <= k + static_cast<std::uint32_t>(lanes - 1)) {
    // Particles without entries in between: walk the offsets.
    std::uint32_t m = cursor;
    for (int l = 0; l < lanes; ++l) {
      while (start[m + 1] <= k + static_cast<std::uint32_t>(l))
        ++m;
      lane_owner[l] = m;
    }
    owner = _mm256_load_si256(reinterpret_cast<const __m256i*>(lane_owner));
    last = lane_owner[lanes - 1];
  }
  cursor = last;
  return owner;
}

/// Entries `lanes` (1..8) of the list: particle `first + owner[l]` (owner from entry_owners)
/// with `partner[l]` across the periodic shift `shift[l]`, and their tangential histories
/// `shear` (updated in place: rotated, incremented, cut back at slip, zero where the spheres
/// have parted).
/// With kBonded, the lanes of `bonded` have an intact parallel bond: their geometry is computed
/// also where the spheres do not touch, for the caller's bond update.
template <bool kBonded = false>
[[gnu::always_inline]] inline void linear_pair_batch(
    const LinearPairState& s, std::uint32_t first, __m256i owner, std::uint32_t lowest,
    std::uint32_t highest, const std::uint32_t* partner, const std::uint8_t* shift, Vec3* shear,
    int lanes, LinearPairLoads& out, __mmask8 bonded = 0) {
  using namespace linear_pair_batch_detail;
  const __mmask8 valid = static_cast<__mmask8>((1u << lanes) - 1u);
  const __m256i ii = _mm256_add_epi32(owner, _mm256_set1_epi32(static_cast<int>(first)));
  const __m256i jj = _mm256_maskz_loadu_epi32(valid, partner);
  // Shift index 13 is no periodic shift (Domain::shift_index): most batches need no gather.
  const __m256i shift_index = _mm256_cvtepu8_epi32(_mm_maskz_loadu_epi8(valid, shift));
  const __mmask8 shifted =
      _mm256_mask_cmpneq_epi32_mask(valid, shift_index, _mm256_set1_epi32(kNoShift));

  // Geometry.
  const OwnerLoads own(ii, first + lowest, first + highest, s.n);
  const V3 xi = own(s.x, s.y, s.z), xj = gather3(jj, s.x, s.y, s.z);
  V3 d{_mm512_sub_pd(xj.x, xi.x), _mm512_sub_pd(xj.y, xi.y), _mm512_sub_pd(xj.z, xi.z)};
  if (shifted != 0) {
    // (x_j + shift) - x_i, the scalar loop's order of operations.
    const __m256i ss = _mm256_mullo_epi32(shift_index, _mm256_set1_epi32(3));
    const V3 sv = gather3(ss, s.shifts, s.shifts + 1, s.shifts + 2);
    d = {_mm512_sub_pd(_mm512_add_pd(xj.x, sv.x), xi.x),
         _mm512_sub_pd(_mm512_add_pd(xj.y, sv.y), xi.y),
         _mm512_sub_pd(_mm512_add_pd(xj.z, sv.z), xi.z)};
  }
  const __m512d ri = own(s.radius);
  const __m512d rj = gather(jj, s.radius);
  const __m512d rsum = _mm512_add_pd(ri, rj);
  const __m512d d2 = dot(d, d);
  const __mmask8 touching =
      _mm512_mask_cmp_pd_mask(valid, d2, _mm512_mul_pd(rsum, rsum), _CMP_LT_OQ);
  out.touching = touching;
  const __mmask8 active = kBonded ? static_cast<__mmask8>(touching | bonded) : touching;
  out.active = active;

  double* shear0 = &shear[0].x;
  if (active == 0) {
    // No contact: every history of the batch is zero (the scalar loop writes only nonzero ones).
    const __m512d zero = _mm512_setzero_pd();
    store_vec3s(shear0, {zero, zero, zero}, lanes);
    return;
  }
  const __m512d one = _mm512_set1_pd(1.0);
  const __m512d half = _mm512_set1_pd(0.5);
  // Lanes that do not touch are given a safe distance so that nothing below divides by zero.
  const __m512d d2_safe = _mm512_mask_mov_pd(one, active, d2);
  const __m512d dist = _mm512_sqrt_pd(d2_safe);
  const __m512d inv_dist = _mm512_div_pd(one, dist);
  const V3 n = scale(inv_dist, d);
  const __m512d overlap = _mm512_sub_pd(rsum, dist);
  const __m512d ai = _mm512_fnmadd_pd(half, overlap, ri);
  const __m512d aj = _mm512_fnmadd_pd(half, overlap, rj);

  // Velocity of i's contact point relative to j's.
  const V3 vi = own(s.vx, s.vy, s.vz), vj = gather3(jj, s.vx, s.vy, s.vz);
  const V3 wi = own(s.wx, s.wy, s.wz), wj = gather3(jj, s.wx, s.wy, s.wz);
  const V3 lever{_mm512_fmadd_pd(ai, wi.x, _mm512_mul_pd(aj, wj.x)),
                 _mm512_fmadd_pd(ai, wi.y, _mm512_mul_pd(aj, wj.y)),
                 _mm512_fmadd_pd(ai, wi.z, _mm512_mul_pd(aj, wj.z))};
  const V3 spin = cross(lever, n);
  const V3 v_rel{_mm512_add_pd(_mm512_sub_pd(vi.x, vj.x), spin.x),
                 _mm512_add_pd(_mm512_sub_pd(vi.y, vj.y), spin.y),
                 _mm512_add_pd(_mm512_sub_pd(vi.z, vj.z), spin.z)};

  // Coefficients: series stiffness (Eq. 4.9), reduced mass, dashpots (linear_pair_coefficients).
  const __m512d ki = own(s.stiffness);
  const __m512d kj = gather(jj, s.stiffness);
  const __m512d mi = own(s.mass);
  const __m512d mj = gather(jj, s.mass);
  const __m512d ksum = _mm512_add_pd(ki, kj), msum = _mm512_add_pd(mi, mj);
  const __m512d inv = _mm512_div_pd(one, _mm512_mul_pd(ksum, msum));
  const __m512d kn = _mm512_mul_pd(_mm512_mul_pd(ki, kj), _mm512_mul_pd(msum, inv));
  const __m512d ks = _mm512_mul_pd(_mm512_set1_pd(s.shear_normal_ratio), kn);
  __m512d cn = _mm512_setzero_pd();
  if (s.zeta > 0.0) {
    const __m512d m_eff = _mm512_mul_pd(_mm512_mul_pd(mi, mj), _mm512_mul_pd(ksum, inv));
    // Single precision as the scalar kernel (relative 6e-8).
    const __m256 root = _mm256_sqrt_ps(_mm512_cvtpd_ps(_mm512_mul_pd(m_eff, kn)));
    cn = _mm512_mul_pd(_mm512_set1_pd(2.0 * s.zeta), _mm512_cvtps_pd(root));
  }
  const __m512d cs = _mm512_mul_pd(cn, _mm512_set1_pd(s.sqrt_ratio));

  // Normal force and relative tangential velocity (Eq. 3.1-3.2).
  const __m512d vn = dot(v_rel, n);
  const V3 vt{_mm512_fnmadd_pd(vn, n.x, v_rel.x), _mm512_fnmadd_pd(vn, n.y, v_rel.y),
              _mm512_fnmadd_pd(vn, n.z, v_rel.z)};
  const __m512d fn = _mm512_fmadd_pd(cn, vn, _mm512_mul_pd(kn, overlap));

  // The history rotated into the contact plane with its length kept (rotate_shear_history).
  V3 u = rotate_into_plane_lanes(load_vec3s(shear0, lanes), n, touching);
  const __m512d dt = _mm512_set1_pd(s.dt);
  u = {_mm512_fmadd_pd(dt, vt.x, u.x), _mm512_fmadd_pd(dt, vt.y, u.y),
       _mm512_fmadd_pd(dt, vt.z, u.z)};

  // Elastic tangential force, Coulomb slip, tangential dashpot (Eq. 3.3).
  const __m512d minus_ks = _mm512_sub_pd(_mm512_setzero_pd(), ks);
  V3 fs = scale(minus_ks, u);
  const __m512d fs_max =
      _mm512_mul_pd(_mm512_set1_pd(s.friction), _mm512_max_pd(fn, _mm512_setzero_pd()));
  const __m512d fs2 = dot(fs, fs);
  const __mmask8 slip =
      _mm512_mask_cmp_pd_mask(touching, fs2, _mm512_mul_pd(fs_max, fs_max), _CMP_GT_OQ);
  V3 f_damp = scale(_mm512_sub_pd(_mm512_setzero_pd(), cs), vt);
  if (slip != 0) {
    const __m512d cut = _mm512_div_pd(fs_max, _mm512_sqrt_pd(_mm512_mask_mov_pd(one, slip, fs2)));
    const __m512d factor = _mm512_mask_mov_pd(one, slip, cut);
    fs = scale(factor, fs);
    u = scale(factor, u);
    const __m512d zero = _mm512_setzero_pd();
    f_damp = {_mm512_mask_mov_pd(f_damp.x, slip, zero), _mm512_mask_mov_pd(f_damp.y, slip, zero),
              _mm512_mask_mov_pd(f_damp.z, slip, zero)};
  }
  const V3 f{_mm512_fnmadd_pd(fn, n.x, _mm512_add_pd(fs.x, f_damp.x)),
             _mm512_fnmadd_pd(fn, n.y, _mm512_add_pd(fs.y, f_damp.y)),
             _mm512_fnmadd_pd(fn, n.z, _mm512_add_pd(fs.z, f_damp.z))};

  // Histories back: updated where in contact, zero where the spheres have parted.
  const __m512d zero = _mm512_setzero_pd();
  store_vec3s(shear0,
              {_mm512_mask_mov_pd(zero, touching, u.x), _mm512_mask_mov_pd(zero, touching, u.y),
               _mm512_mask_mov_pd(zero, touching, u.z)},
              lanes);

  // The force acts at the contact point: torques a_i n x f on i and a_j n x f on j.
  const V3 nxf = cross(n, f);
  // A bond holds spheres that do not touch: their contact loads are zero. Without bonds every
  // lane used is a contact.
  const __mmask8 loaded = kBonded ? touching : static_cast<__mmask8>(0xff);
  const auto put = [loaded](double* to, __m512d v) {
    _mm512_store_pd(to, _mm512_maskz_mov_pd(loaded, v));
  };
  put(out.fx, f.x);
  put(out.fy, f.y);
  put(out.fz, f.z);
  put(out.tix, _mm512_mul_pd(ai, nxf.x));
  put(out.tiy, _mm512_mul_pd(ai, nxf.y));
  put(out.tiz, _mm512_mul_pd(ai, nxf.z));
  put(out.tjx, _mm512_mul_pd(aj, nxf.x));
  put(out.tjy, _mm512_mul_pd(aj, nxf.y));
  put(out.tjz, _mm512_mul_pd(aj, nxf.z));
  if constexpr (kBonded) {
    const V3 w_rel{_mm512_sub_pd(wi.x, wj.x), _mm512_sub_pd(wi.y, wj.y), _mm512_sub_pd(wi.z, wj.z)};
    _mm512_store_pd(out.nx, n.x);
    _mm512_store_pd(out.ny, n.y);
    _mm512_store_pd(out.nz, n.z);
    _mm512_store_pd(out.vx, v_rel.x);
    _mm512_store_pd(out.vy, v_rel.y);
    _mm512_store_pd(out.vz, v_rel.z);
    _mm512_store_pd(out.wx, w_rel.x);
    _mm512_store_pd(out.wy, w_rel.y);
    _mm512_store_pd(out.wz, w_rel.z);
    _mm512_store_pd(out.ai, ai);
    _mm512_store_pd(out.aj, aj);
  }
}

#endif  // SANDBRIDGE_LINEAR_PAIR_BATCH

}  // namespace sandbridge::dem
