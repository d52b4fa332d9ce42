#pragma once
// Carries dem/'s deal.II-free parameter declarations into a deal.II ParameterHandler, and the
// parsed values back, so that DEM classes declare their parameters where they are used while the
// case file is read by one parser.

#include "dem/core/parameters.h"

namespace dealii {
class ParameterHandler;
}

namespace sandbridge::bridge {

/// Declares every entry of the schema in prm (typed pattern, range, documentation with units).
void declare_schema(const dem::ParameterSchema& schema, dealii::ParameterHandler& prm);

/// The values of the schema's entries as parsed into prm.
dem::ParameterValues values_of_schema(const dem::ParameterSchema& schema,
                                      const dealii::ParameterHandler& prm);

}  // namespace sandbridge::bridge
