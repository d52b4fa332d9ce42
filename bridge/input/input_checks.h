#pragma once
// Checks of physical plausibility, run when a case is read and before any work starts. A failed
// check throws an InputError naming the parameter, its value and what is allowed.

#include <string>
#include <vector>

#include "dem/core/parameters.h"

namespace sandbridge::bridge {

using InputError = dem::InputError;

/// Throws InputError(parameter, value, allowed) unless ok.
void require_input(bool ok, const std::string& parameter, double value, const std::string& allowed);

/// Throws InputError unless `given` equals `expected` within 1e-9 (relative, at least 1e-9 m):
/// a parameter that must repeat a value the scene derives elsewhere; `source` says from where.
void require_matching(double given, double expected, const std::string& parameter,
                      const std::string& source);

/// Reads "v1; v2; ..." (reals separated by ';', blanks allowed; empty text: none); throws
/// InputError naming `parameter` and the item that is not a finite real.
std::vector<double> parse_real_list(const std::string& text, const std::string& parameter);

}  // namespace sandbridge::bridge
