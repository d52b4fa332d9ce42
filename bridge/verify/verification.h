#pragma once
// Built-in verification cases for `sandbridge verify`: each compares computed quantities with a
// closed form or a published value and states its tolerance. One explicit table (registry.cc);
// each family adds its rows through one function in its own file.

#include <functional>
#include <string>
#include <vector>

namespace sandbridge::bridge {

struct VerificationRow {
  std::string quantity;  ///< with units, e.g. "plastic radius R_c [mm]"
  double computed = 0.0;
  double exact = 0.0;
  double error = 0.0;      ///< relative |c-e|/|e|, or absolute |c-e| when the exact value is ~0
  double tolerance = 0.0;  ///< on the same measure as error
  bool relative = true;
  std::string reference;  ///< where the exact value comes from, e.g. "Duncan-Fama (1993)"
  bool pass() const { return error <= tolerance; }
};

/// Relative error row: |computed - exact| / |exact| <= tolerance.
VerificationRow relative_row(std::string quantity, double computed, double exact, double tolerance,
                             std::string reference);
/// Absolute error row: |computed - exact| <= tolerance.
VerificationRow absolute_row(std::string quantity, double computed, double exact, double tolerance,
                             std::string reference);

struct VerificationCase {
  std::string name;
  std::string description;
  std::function<std::vector<VerificationRow>()> run;
};

std::vector<VerificationCase> all_verification_cases();

std::vector<VerificationCase> analytic_verification_cases();
std::vector<VerificationCase> dem_verification_cases();
std::vector<VerificationCase> fem_verification_cases();
std::vector<VerificationCase> spf_verification_cases();
std::vector<VerificationCase> sdp_verification_cases();

}  // namespace sandbridge::bridge
