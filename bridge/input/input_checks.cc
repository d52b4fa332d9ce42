#include "bridge/input/input_checks.h"

#include <algorithm>
#include <cmath>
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

void require_matching(double given, double expected, const std::string& parameter,
                      const std::string& source) {
  if (std::abs(given - expected) <= 1e-9 * std::max(1.0, std::abs(expected)))
    return;
  char given_text[64], expected_text[64];
  std::snprintf(given_text, sizeof given_text, "%.10g", given);
  std::snprintf(expected_text, sizeof expected_text, "%.10g", expected);
  throw InputError(parameter, given_text, std::string(expected_text) + source);
}

}  // namespace sandbridge::bridge
