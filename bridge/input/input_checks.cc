#include "bridge/input/input_checks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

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

std::vector<double> parse_real_list(const std::string& text, const std::string& parameter) {
  std::vector<double> values;
  std::stringstream items(text);
  std::string item;
  while (std::getline(items, item, ';')) {
    const auto first = item.find_first_not_of(" \t");
    if (first == std::string::npos)
      continue;
    const std::string trimmed = item.substr(first, item.find_last_not_of(" \t") - first + 1);
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(trimmed, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != trimmed.size() || !std::isfinite(v))
      throw InputError(parameter, trimmed, "finite reals separated by ';'");
    values.push_back(v);
  }
  return values;
}

}  // namespace sandbridge::bridge
