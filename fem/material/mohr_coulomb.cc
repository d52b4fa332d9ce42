#include "fem/material/mohr_coulomb.h"

#include <deal.II/base/symmetric_tensor.h>

#include <algorithm>
#include <cmath>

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

using Vec3 = std::array<double, 3>;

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

}  // namespace

double mohr_coulomb_yield(const Voigt& stress, const MohrCoulombProperties& m) {
  const auto s = dealii::eigenvalues(to_tensor(stress));  // descending
  const double sp = std::sin(m.friction_angle);
  return (s[0] - s[2]) + (s[0] + s[2]) * sp - 2.0 * m.cohesion * std::cos(m.friction_angle);
}

Voigt mohr_coulomb_return(const Voigt& trial, const MohrCoulombProperties& m, bool& plastic) {
  plastic = false;
  const auto t = to_tensor(trial);
  const auto eig = dealii::eigenvectors(t);  // descending eigenvalues
  const Vec3 st{{eig[0].first, eig[1].first, eig[2].first}};
  const double sphi = std::sin(m.friction_angle), spsi = std::sin(m.dilation_angle);
  const double k = 2.0 * m.cohesion * std::cos(m.friction_angle);
  const Vec3 a13 = plane(0, 2, sphi), n13 = plane(0, 2, spsi);
  const double f13 = dot(a13, st) - k;
  if (f13 <= 0.0) {
    return trial;
  }
  plastic = true;
  Vec3 s = st;
  // Main plane.
  {
    const Vec3 dn = stiffness(m, n13);
    const double dg = f13 / dot(a13, dn);
    for (int i = 0; i < 3; ++i) {
      s[i] = st[i] - dg * dn[i];
    }
  }
  if (!(s[0] >= s[1] && s[1] >= s[2])) {
    // Edge: the main plane and the plane through the principal stress that crossed over.
    const bool right = s[1] > s[0];  // s1 = s2 edge, second plane (2, 3); else s2 = s3, (1, 2)
    const Vec3 ab = right ? plane(1, 2, sphi) : plane(0, 1, sphi);
    const Vec3 nb = right ? plane(1, 2, spsi) : plane(0, 1, spsi);
    const Vec3 dna = stiffness(m, n13), dnb = stiffness(m, nb);
    const double fa = f13, fb = dot(ab, st) - k;
    const double a11 = dot(a13, dna), a12 = dot(a13, dnb), a21 = dot(ab, dna), a22 = dot(ab, dnb);
    const double det = a11 * a22 - a12 * a21;
    const double ga = (fa * a22 - a12 * fb) / det, gb = (a11 * fb - a21 * fa) / det;
    for (int i = 0; i < 3; ++i) {
      s[i] = st[i] - ga * dna[i] - gb * dnb[i];
    }
    const double mean = (s[0] + s[1] + s[2]) / 3.0;
    const double apex = sphi > 0.0 ? m.cohesion / std::tan(m.friction_angle) : INFINITY;
    if (ga < 0.0 || gb < 0.0 || mean > apex) {
      // Apex: hydrostatic tension at c cot(phi).
      s = {{apex, apex, apex}};
    }
  }
  SymmetricTensor<2, 3> out;
  for (int i = 0; i < 3; ++i) {
    out += s[i] * dealii::symmetrize(dealii::outer_product(eig[i].second, eig[i].second));
  }
  return to_voigt(out);
}

}  // namespace sandbridge::fem
