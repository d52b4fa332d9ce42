#include "fem/material/mohr_coulomb.h"

#include <deal.II/base/symmetric_tensor.h>

#include <algorithm>
#include <cmath>

// Return map and its derivative. Principal trial stresses st_1 >= st_2 >= st_3 with unit
// eigenvectors e_i (tension positive); D^e the elastic stiffness on principal stresses; a and n
// the normal of a yield plane and the flow direction on it (sin phi, sin psi in plane()); k =
// 2 c cos phi. Equation labels (MC1)-(MC6) are this file's; the algorithm is the one of
// de Souza Neto, Peric & Owen (2008), section 8.2 (Mohr-Coulomb: return to the main plane, to
// the right or left edge, to the apex, chosen by which one gives an ordered, admissible result),
// and the tangent its consistent linearisation, with the derivative of an isotropic function of a
// symmetric tensor of their Appendix A.
//
//   plane   (MC1)  s = st - dg D^e n,                      dg = (a . st - k) / (a . D^e n)
//           (MC2)  ds/dst = I - (D^e n) (x) a / (a . D^e n)
//   edge    (MC3)  s = st - ga D^e n_a - gb D^e n_b,      [a_i . D^e n_j] [ga gb]^T = [f_a f_b]^T
//           (MC4)  ds/dst = I - [D^e n_a  D^e n_b] [a_i . D^e n_j]^(-1) [a_a  a_b]^T
//   apex    (MC5)  s = c cot(phi) (1, 1, 1),               ds/dst = 0
// With sigma = sum_i s_i(st) e_i (x) e_i, the derivative in the eigenbasis (Appendix A) is
//   (MC6)  d sigma_ii = sum_j (ds_i/dst_j) d trial_jj,
//          d sigma_ij = (s_i - s_j) / (st_i - st_j) d trial_ij           (i != j),
// the quotient replaced by its limit ds_i/dst_i - ds_i/dst_j when st_i = st_j.

namespace sandbridge::fem {

namespace {

using dealii::SymmetricTensor;
using dealii::Tensor;

SymmetricTensor<2, 3> to_tensor(const Voigt& v) {
  SymmetricTensor<2, 3> t;
  t[0][0] = v[0];
  t[1][1] = v[1];
  t[2][2] = v[2];
  t[0][1] = v[3];
  t[0][2] = v[4];
  t[1][2] = v[5];
  return t;
}

Voigt to_voigt(const SymmetricTensor<2, 3>& t) {
  return {{t[0][0], t[1][1], t[2][2], t[0][1], t[0][2], t[1][2]}};
}

/// Tensor indices of the Voigt entries.
constexpr int kVoigt[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};

using Vec3 = std::array<double, 3>;
using Mat3 = std::array<Vec3, 3>;

double dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/// Elastic stiffness in principal space applied to v.
Vec3 stiffness(const MohrCoulombProperties& m, const Vec3& v) {
  const double d = m.bulk_modulus + 4.0 / 3.0 * m.shear_modulus;
  const double o = m.bulk_modulus - 2.0 / 3.0 * m.shear_modulus;
  return {
      {d * v[0] + o * (v[1] + v[2]), d * v[1] + o * (v[0] + v[2]), d * v[2] + o * (v[0] + v[1])}};
}

/// Yield plane normal (sin = sin phi) or flow direction (sin = sin psi) on principal stresses
/// (i, j): (1 + s) s_i - (1 - s) s_j.
Vec3 plane(int i, int j, double s) {
  Vec3 a{{0.0, 0.0, 0.0}};
  a[i] = 1.0 + s;
  a[j] = -(1.0 - s);
  return a;
}

Mat3 identity3() {
  return {{{{1.0, 0.0, 0.0}}, {{0.0, 1.0, 0.0}}, {{0.0, 0.0, 1.0}}}};
}

/// Principal stresses and ds/dst of the return (MC1)-(MC5).
struct PrincipalReturn {
  Vec3 s{{0.0, 0.0, 0.0}};
  Mat3 ds = identity3();
  MohrCoulombReturnType type = MohrCoulombReturnType::elastic;
};

PrincipalReturn principal_return(const Vec3& st, const MohrCoulombProperties& m) {
  PrincipalReturn out;
  out.s = st;
  const double sphi = std::sin(m.friction_angle), spsi = std::sin(m.dilation_angle);
  const double k = 2.0 * m.cohesion * std::cos(m.friction_angle);
  const Vec3 a13 = plane(0, 2, sphi), n13 = plane(0, 2, spsi);
  const double f13 = dot(a13, st) - k;
  if (f13 <= 0.0) {
    return out;
  }
  // Main plane (MC1, MC2).
  out.type = MohrCoulombReturnType::plane;
  const Vec3 dna = stiffness(m, n13);
  {
    const double h = dot(a13, dna);
    const double dg = f13 / h;
    for (int i = 0; i < 3; ++i) {
      out.s[i] = st[i] - dg * dna[i];
      for (int j = 0; j < 3; ++j) {
        out.ds[i][j] = (i == j ? 1.0 : 0.0) - dna[i] * a13[j] / h;
      }
    }
  }
  if (out.s[0] >= out.s[1] && out.s[1] >= out.s[2]) {
    return out;
  }
  // Edge (MC3, MC4): the main plane and the plane through the principal stress that crossed over.
  const bool right =
      out.s[1] > out.s[0];  // s1 = s2 edge, second plane (2, 3); else s2 = s3, (1, 2)
  out.type = right ? MohrCoulombReturnType::edge_s1_s2 : MohrCoulombReturnType::edge_s2_s3;
  const Vec3 ab = right ? plane(1, 2, sphi) : plane(0, 1, sphi);
  const Vec3 nb = right ? plane(1, 2, spsi) : plane(0, 1, spsi);
  const Vec3 dnb = stiffness(m, nb);
  const double fa = f13, fb = dot(ab, st) - k;
  const double a11 = dot(a13, dna), a12 = dot(a13, dnb), a21 = dot(ab, dna), a22 = dot(ab, dnb);
  const double det = a11 * a22 - a12 * a21;
  const double ga = (fa * a22 - a12 * fb) / det, gb = (a11 * fb - a21 * fa) / det;
  for (int i = 0; i < 3; ++i) {
    out.s[i] = st[i] - ga * dna[i] - gb * dnb[i];
    for (int j = 0; j < 3; ++j) {
      const double dga = (a22 * a13[j] - a12 * ab[j]) / det;
      const double dgb = (a11 * ab[j] - a21 * a13[j]) / det;
      out.ds[i][j] = (i == j ? 1.0 : 0.0) - dna[i] * dga - dnb[i] * dgb;
    }
  }
  const double mean = (out.s[0] + out.s[1] + out.s[2]) / 3.0;
  const double apex = sphi > 0.0 ? m.cohesion / std::tan(m.friction_angle) : INFINITY;
  if (ga < 0.0 || gb < 0.0 || mean > apex) {
    // Apex (MC5): hydrostatic tension at c cot(phi), independent of the trial stress.
    out.type = MohrCoulombReturnType::apex;
    out.s = {{apex, apex, apex}};
    for (auto& row : out.ds) {
      row = {{0.0, 0.0, 0.0}};
    }
  }
  return out;
}

}  // namespace

double mohr_coulomb_yield(const Voigt& stress, const MohrCoulombProperties& m) {
  const auto s = dealii::eigenvalues(to_tensor(stress));  // descending
  const double sp = std::sin(m.friction_angle);
  return (s[0] - s[2]) + (s[0] + s[2]) * sp - 2.0 * m.cohesion * std::cos(m.friction_angle);
}

Voigt mohr_coulomb_return(const Voigt& trial, const MohrCoulombProperties& m, bool& plastic) {
  const auto t = to_tensor(trial);
  const auto eig = dealii::eigenvectors(t);  // descending eigenvalues
  const Vec3 st{{eig[0].first, eig[1].first, eig[2].first}};
  const PrincipalReturn r = principal_return(st, m);
  plastic = r.type != MohrCoulombReturnType::elastic;
  if (!plastic) {
    return trial;
  }
  SymmetricTensor<2, 3> out;
  for (int i = 0; i < 3; ++i) {
    out += r.s[i] * dealii::symmetrize(dealii::outer_product(eig[i].second, eig[i].second));
  }
  return to_voigt(out);
}

MohrCoulombResult mohr_coulomb_return_with_tangent(const Voigt& trial,
                                                   const MohrCoulombProperties& m) {
  MohrCoulombResult result;
  const auto eig = dealii::eigenvectors(to_tensor(trial));  // descending eigenvalues
  const Vec3 st{{eig[0].first, eig[1].first, eig[2].first}};
  const PrincipalReturn r = principal_return(st, m);
  result.type = r.type;
  if (r.type == MohrCoulombReturnType::elastic) {
    result.stress = trial;
    for (int k = 0; k < 6; ++k) {
      result.dstress_dtrial[k][k] = 1.0;
    }
    return result;
  }
  // Q: columns are the eigenvectors, trial = Q diag(st) Q^T.
  double q[3][3];
  for (int i = 0; i < 3; ++i) {
    for (int a = 0; a < 3; ++a) {
      q[a][i] = eig[i].second[a];
    }
  }
  SymmetricTensor<2, 3> out;
  for (int i = 0; i < 3; ++i) {
    out += r.s[i] * dealii::symmetrize(dealii::outer_product(eig[i].second, eig[i].second));
  }
  result.stress = to_voigt(out);
  // (MC6): the coefficient of d trial_ij (i != j) in the eigenbasis.
  const double scale = std::max({std::abs(st[0]), std::abs(st[2]), m.cohesion});
  double shear[3][3] = {};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (i == j) {
        continue;
      }
      const double gap = st[i] - st[j];
      shear[i][j] =
          std::abs(gap) > 1e-12 * scale ? (r.s[i] - r.s[j]) / gap : r.ds[i][i] - r.ds[i][j];
    }
  }
  // Column l of the derivative: the response to the unit Voigt variation b_l of the trial
  // (e_a e_a, or e_a e_b + e_b e_a for a shear entry), rotated into the eigenbasis and back.
  for (int l = 0; l < 6; ++l) {
    const int a = kVoigt[l][0], b = kVoigt[l][1];
    double x[3][3];  // Q^T b_l Q
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        x[i][j] = a == b ? q[a][i] * q[a][j] : q[a][i] * q[b][j] + q[b][i] * q[a][j];
      }
    }
    double y[3][3];  // d sigma in the eigenbasis
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        if (i == j) {
          y[i][i] = r.ds[i][0] * x[0][0] + r.ds[i][1] * x[1][1] + r.ds[i][2] * x[2][2];
        } else {
          y[i][j] = shear[i][j] * x[i][j];
        }
      }
    }
    for (int k = 0; k < 6; ++k) {
      const int p = kVoigt[k][0], s = kVoigt[k][1];
      double v = 0.0;  // (Q y Q^T)_ps
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
          v += q[p][i] * y[i][j] * q[s][j];
        }
      }
      result.dstress_dtrial[k][l] = v;
    }
  }
  return result;
}

VoigtMatrix mohr_coulomb_algorithmic_tangent(const VoigtMatrix& dstress_dtrial, double lambda,
                                             double shear) {
  // C in this convention: d trial_m / d eps_l = 2 G delta_ml + lambda [m, l normal entries].
  VoigtMatrix d{};
  for (int k = 0; k < 6; ++k) {
    for (int l = 0; l < 6; ++l) {
      double v = 2.0 * shear * dstress_dtrial[k][l];
      if (l < 3) {
        v += lambda * (dstress_dtrial[k][0] + dstress_dtrial[k][1] + dstress_dtrial[k][2]);
      }
      d[k][l] = v;
    }
  }
  return d;
}

}  // namespace sandbridge::fem
