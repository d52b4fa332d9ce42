#include "dem/core/fluid.h"

namespace sandbridge::dem {

void FluidParameters::declare_parameters(ParameterSchema& s) {
  s.enter_subsection("Fluid");
  s.declare_real("viscosity", 1.0e-3, 0.0, 1.0e3, "Pa s",
                 "Dynamic viscosity mu of the pore fluid (Table 3.1: 1 cP).");
  s.declare_real("compressibility", 4.5e-10, 0.0, 1.0, "1/Pa",
                 "Compressibility of the pore fluid: C_f of the Darcy flow (Eq. 3.9), C_w of the "
                 "water elements (Eq. 4.30, Table 4.1: 4.6e-10), 1/K_f of the Biot model (water "
                 "at 20 C: 4.5e-10; a gassy fluid is more compressible, thesis 5.3.2.2: 3e-7).");
  s.leave_subsection();
}

void FluidParameters::parse_parameters(const ParameterValues& given) {
  ParameterValues v = given;
  v.enter_subsection("Fluid");
  viscosity = v.get_real("viscosity");
  compressibility = v.get_real("compressibility");
  check();
}

void FluidParameters::check() const {
  if (!(viscosity > 0.0))
    throw InputError("Fluid/viscosity", format_number(viscosity), "mu > 0 Pa s");
  if (!(compressibility > 0.0))
    throw InputError("Fluid/compressibility", format_number(compressibility),
                     "C_f > 0 1/Pa (water at 20 C: 4.5e-10)");
}

}  // namespace sandbridge::dem
