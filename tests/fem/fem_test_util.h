#pragma once
// Small builders shared by the FEM tests.

#include <cmath>

#include "fem/biot_solver.h"

namespace sandbridge::fem::testing {

/// Quarter annulus around a well, steady, elastic unless the flow conditions say otherwise.
inline BiotParameters quarter_annulus(double r_i, double r_o, unsigned int n_r, unsigned int n_c,
                                      unsigned int refinements, Element element) {
  BiotParameters p;
  p.mesh.geometry = Geometry::quarter_annulus;
  p.mesh.inner_radius = r_i;
  p.mesh.outer_radius = r_o;
  p.mesh.n_radial_cells = n_r;
  p.mesh.n_circumferential_cells = n_c;
  p.mesh.global_refinements = refinements;
  p.material.youngs_modulus = 6.0e9;
  p.material.poisson_ratio = 0.2;
  p.material.biot_coefficient = 1.0;
  p.material.biot_modulus = 1.0e10;
  p.material.permeability = 0.6 * 9.869233e-13;
  p.material.viscosity = 1.0e-3;
  p.solver.element = element;
  p.solver.mode = Mode::steady;
  return p;
}

inline MechanicalCondition mech(BoundaryId b, MechanicalType t, double value = 0.0) {
  MechanicalCondition c;
  c.boundary = b;
  c.type = t;
  c.value = value;
  return c;
}

inline HydraulicCondition hyd(BoundaryId b, HydraulicType t, double value = 0.0) {
  HydraulicCondition c;
  c.boundary = b;
  c.type = t;
  c.value = value;
  return c;
}

/// Polar components (compression positive) of a Voigt stress at angle theta.
inline void to_polar(const std::array<double, 6>& s, double theta, double& rr, double& tt,
                     double& rt) {
  const double c = std::cos(theta), n = std::sin(theta);
  rr = s[0] * c * c + s[1] * n * n + 2.0 * s[3] * c * n;
  tt = s[0] * n * n + s[1] * c * c - 2.0 * s[3] * c * n;
  rt = (s[1] - s[0]) * c * n + s[3] * (c * c - n * n);
}

}  // namespace sandbridge::fem::testing
