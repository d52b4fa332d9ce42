#pragma once
// The pore fluid, declared once in the subsection "Fluid" and read by every model that needs it:
// the SPF Darcy flow (viscosity and the compressibility C_f of Eq. 3.9), the SDP water elements
// and their rigs (C_w of Eq. 4.30 and 4.52), and the FEM Biot model (K_f = 1 / C_f).

#include "dem/core/parameters.h"

namespace sandbridge::dem {

struct FluidParameters {
  static void declare_parameters(ParameterSchema& schema);
  void parse_parameters(const ParameterValues& values);
  /// Throws InputError naming Fluid/... for a value no fluid has.
  void check() const;

  double viscosity = 1.0e-3;         ///< mu, Pa s (Table 3.1: 1 cP)
  double compressibility = 4.5e-10;  ///< C_f = C_w, 1/Pa (water at 20 C)

  /// K_f = 1 / C_f (Pa).
  double bulk_modulus() const { return 1.0 / compressibility; }
};

}  // namespace sandbridge::dem
