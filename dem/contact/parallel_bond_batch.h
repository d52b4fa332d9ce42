#pragma once
// The parallel bond (parallel_bond.h: parallel_bond_update, parallel_bond_failure,
// parallel_bond_force, parallel_bond_moment) for the eight lanes of a linear_pair_batch.
// Each lane's bond state is one 64-byte record and its properties five doubles: they are read
// and written with one contiguous load or store per lane and an 8 x 8 transpose, not with
// gathers and scatters. The same equations as the scalar update, in the same order, except
// that dot products use fused multiply-adds: results agree with the scalar loop to round-off.

#include <cstddef>
#include <cstdint>

#include "dem/contact/linear_pair_batch.h"
#include "dem/contact/parallel_bond.h"

namespace sandbridge::dem {

#if defined(SANDBRIDGE_LINEAR_PAIR_BATCH)

static_assert(sizeof(BondState) == 8 * sizeof(double), "a bond state is one 64-byte record");
static_assert(sizeof(BondProperties) == 5 * sizeof(double), "bond properties are five doubles");

/// Lanes whose bond broke in this update: the bond carries nothing from now on.
struct BondLaneFailures {
  __mmask8 tension = 0;
  __mmask8 shear = 0;
};

namespace parallel_bond_batch_detail {

using linear_pair_batch_detail::V3;

/// Rows r[0..7] of an 8 x 8 matrix into its columns, in place (its own inverse).
inline void transpose8(__m512d r[8]) {
  __m512d t[8], s[8];
  for (int k = 0; k < 4; ++k) {
    t[2 * k] = _mm512_unpacklo_pd(r[2 * k], r[2 * k + 1]);
    t[2 * k + 1] = _mm512_unpackhi_pd(r[2 * k], r[2 * k + 1]);
  }
  // 128-bit chunks 0 and 2 (0x88) or 1 and 3 (0xdd) of each operand.
  for (int h = 0; h < 2; ++h) {
    const int o = 4 * h;
    s[o + 0] = _mm512_shuffle_f64x2(t[o + 0], t[o + 2], 0x88);
    s[o + 1] = _mm512_shuffle_f64x2(t[o + 1], t[o + 3], 0x88);
    s[o + 2] = _mm512_shuffle_f64x2(t[o + 0], t[o + 2], 0xdd);
    s[o + 3] = _mm512_shuffle_f64x2(t[o + 1], t[o + 3], 0xdd);
  }
  for (int c = 0; c < 4; ++c) {
    r[c] = _mm512_shuffle_f64x2(s[c], s[c + 4], 0x88);
    r[c + 4] = _mm512_shuffle_f64x2(s[c], s[c + 4], 0xdd);
  }
}

inline V3 load3(const double* x, const double* y, const double* z) {
  return {_mm512_load_pd(x), _mm512_load_pd(y), _mm512_load_pd(z)};
}

}  // namespace parallel_bond_batch_detail

/// Updates the bonds of the lanes in `bonded` (lane l's bond is `bond_of_lane[l]`) with the
/// geometry and relative motion linear_pair_batch<true> left in `loads`, over dt, and adds the
/// loads of the bonds that hold to the lanes' contact loads. Returns the lanes whose bond broke
/// (tension checked first, as parallel_bond_failure); their state is updated but carries nothing.
[[gnu::always_inline]] inline BondLaneFailures parallel_bond_batch(
    const BondProperties* properties, BondState* states, const std::uint32_t* bond_of_lane,
    __mmask8 bonded, double dt, LinearPairLoads& loads) {
  using namespace linear_pair_batch_detail;
  using namespace parallel_bond_batch_detail;
  BondLaneFailures failed;
  if (bonded == 0)
    return failed;
  // Rows: lane l's state (fn, fs, mn, ms) and properties (kn, ks, R, sigma_c, tau_c).
  __m512d state[8], prop[8];
  for (int l = 0; l < 8; ++l) {
    if (bonded & (1u << l)) {
      const std::uint32_t b = bond_of_lane[l];
      state[l] = _mm512_loadu_pd(&states[b].fn);
      prop[l] = _mm512_maskz_loadu_pd(0x1f, &properties[b].normal_stiffness);
    } else {
      state[l] = prop[l] = _mm512_setzero_pd();
    }
  }
  transpose8(state);
  transpose8(prop);
  __m512d fn = state[0], mn = state[4];
  V3 fs{state[1], state[2], state[3]}, ms{state[5], state[6], state[7]};
  const __m512d kn = prop[0], ks = prop[1], r = prop[2], sigma_c = prop[3], tau_c = prop[4];
  const __m512d one = _mm512_set1_pd(1.0);
  // Unused lanes get a unit radius so that nothing below is undefined.
  const __m512d radius = _mm512_mask_mov_pd(one, bonded, r);
  // BondProperties::area, inertia and polar_inertia, in their order of operations.
  const __m512d r2 = _mm512_mul_pd(radius, radius);
  const __m512d area = _mm512_mul_pd(_mm512_mul_pd(_mm512_set1_pd(M_PI), radius), radius);
  // c R R R R, left to right as c * radius * radius * radius * radius.
  const auto times_r4 = [radius](double c) {
    __m512d v = _mm512_set1_pd(c);
    for (int k = 0; k < 4; ++k)
      v = _mm512_mul_pd(v, radius);
    return v;
  };
  const __m512d inertia = times_r4(0.25 * M_PI);
  const __m512d polar = times_r4(0.5 * M_PI);

  const V3 n = load3(loads.nx, loads.ny, loads.nz);
  const V3 v_rel = load3(loads.vx, loads.vy, loads.vz);
  const V3 w_rel = load3(loads.wx, loads.wy, loads.wz);
  const __m512d vn = dot(v_rel, n), wn = dot(w_rel, n);
  const V3 vt{_mm512_fnmadd_pd(vn, n.x, v_rel.x), _mm512_fnmadd_pd(vn, n.y, v_rel.y),
              _mm512_fnmadd_pd(vn, n.z, v_rel.z)};
  const V3 wt{_mm512_fnmadd_pd(wn, n.x, w_rel.x), _mm512_fnmadd_pd(wn, n.y, w_rel.y),
              _mm512_fnmadd_pd(wn, n.z, w_rel.z)};
  fs = rotate_into_plane_lanes(fs, n, bonded);
  ms = rotate_into_plane_lanes(ms, n, bonded);

  // Potyondy & Cundall (2004) Eq. 7-8: dF_n = kn A dU_n, dF_s = -ks A dU_s,
  // dM_n = -ks J dtheta_n, dM_s = -kn I dtheta_s.
  const __m512d vdt = _mm512_set1_pd(dt);
  fn = _mm512_fmadd_pd(_mm512_mul_pd(_mm512_mul_pd(kn, area), vn), vdt, fn);
  const __m512d c_fs = _mm512_mul_pd(_mm512_mul_pd(ks, area), vdt);
  fs = {_mm512_fnmadd_pd(c_fs, vt.x, fs.x), _mm512_fnmadd_pd(c_fs, vt.y, fs.y),
        _mm512_fnmadd_pd(c_fs, vt.z, fs.z)};
  mn = _mm512_fnmadd_pd(_mm512_mul_pd(_mm512_mul_pd(ks, polar), wn), vdt, mn);
  const __m512d c_ms = _mm512_mul_pd(_mm512_mul_pd(kn, inertia), vdt);
  ms = {_mm512_fnmadd_pd(c_ms, wt.x, ms.x), _mm512_fnmadd_pd(c_ms, wt.y, ms.y),
        _mm512_fnmadd_pd(c_ms, wt.z, ms.z)};

  // parallel_bond_failure: 4 |M_s| >= R (sigma_c A + F_n), then
  // R |F_s| >= R tau_c A - 2 |M_n|, compared squared.
  const __m512d zero = _mm512_setzero_pd();
  const __m512d rhs_t = _mm512_mul_pd(radius, _mm512_fmadd_pd(sigma_c, area, fn));
  const __mmask8 tension =
      _mm512_mask_cmp_pd_mask(bonded, rhs_t, zero, _CMP_LE_OQ) |
      _mm512_mask_cmp_pd_mask(bonded, _mm512_mul_pd(_mm512_set1_pd(16.0), dot(ms, ms)),
                              _mm512_mul_pd(rhs_t, rhs_t), _CMP_GE_OQ);
  const __m512d rhs_s = _mm512_fnmadd_pd(_mm512_set1_pd(2.0), _mm512_abs_pd(mn),
                                         _mm512_mul_pd(_mm512_mul_pd(radius, tau_c), area));
  const __mmask8 sheared = _mm512_mask_cmp_pd_mask(bonded, rhs_s, zero, _CMP_LE_OQ) |
                           _mm512_mask_cmp_pd_mask(bonded, _mm512_mul_pd(r2, dot(fs, fs)),
                                                   _mm512_mul_pd(rhs_s, rhs_s), _CMP_GE_OQ);
  failed.tension = tension;
  failed.shear = static_cast<__mmask8>(sheared & ~tension);

  // States back, broken or not (as the scalar update).
  state[0] = fn;
  state[1] = fs.x;
  state[2] = fs.y;
  state[3] = fs.z;
  state[4] = mn;
  state[5] = ms.x;
  state[6] = ms.y;
  state[7] = ms.z;
  transpose8(state);
  for (int l = 0; l < 8; ++l)
    if (bonded & (1u << l))
      _mm512_storeu_pd(&states[bond_of_lane[l]].fn, state[l]);

  // The bonds that hold: force s.fs - s.fn n at the contact point, moment s.ms + s.mn n.
  const __mmask8 intact = static_cast<__mmask8>(bonded & ~(failed.tension | failed.shear));
  if (intact == 0)
    return failed;
  const V3 f{_mm512_fnmadd_pd(fn, n.x, fs.x), _mm512_fnmadd_pd(fn, n.y, fs.y),
             _mm512_fnmadd_pd(fn, n.z, fs.z)};
  const V3 m{_mm512_fmadd_pd(mn, n.x, ms.x), _mm512_fmadd_pd(mn, n.y, ms.y),
             _mm512_fmadd_pd(mn, n.z, ms.z)};
  const V3 nxf = cross(n, f);
  const __m512d ai = _mm512_load_pd(loads.ai), aj = _mm512_load_pd(loads.aj);
  const auto add = [intact](double* to, __m512d v) {
    const __m512d old = _mm512_load_pd(to);
    _mm512_store_pd(to, _mm512_mask_add_pd(old, intact, old, v));
  };
  add(loads.fx, f.x);
  add(loads.fy, f.y);
  add(loads.fz, f.z);
  add(loads.tix, _mm512_fmadd_pd(ai, nxf.x, m.x));
  add(loads.tiy, _mm512_fmadd_pd(ai, nxf.y, m.y));
  add(loads.tiz, _mm512_fmadd_pd(ai, nxf.z, m.z));
  add(loads.tjx, _mm512_fmsub_pd(aj, nxf.x, m.x));
  add(loads.tjy, _mm512_fmsub_pd(aj, nxf.y, m.y));
  add(loads.tjz, _mm512_fmsub_pd(aj, nxf.z, m.z));
  return failed;
}

#endif  // SANDBRIDGE_LINEAR_PAIR_BATCH

}  // namespace sandbridge::dem
