#include "bridge/input/input_checks.h"

#include <cstdio>

namespace sandbridge::bridge {

void require_input(bool ok, const std::string& parameter, double value,
                   const std::string& allowed) {
  if (ok)
    return;
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.10g", value);
  throw InputError(parameter, buffer, allowed);
}

}  // namespace sandbridge::bridge
