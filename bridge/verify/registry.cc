#include <cmath>

#include "bridge/verify/verification.h"

namespace sandbridge::bridge {

VerificationRow relative_row(std::string quantity, double computed, double exact, double tolerance,
                             std::string reference) {
  VerificationRow row;
  row.quantity = std::move(quantity);
  row.computed = computed;
  row.exact = exact;
  row.relative = true;
  // A NaN must fail: comparisons with NaN are false, so store an infinite error instead.
  const double error = std::abs(computed - exact) / std::abs(exact);
  row.error = std::isfinite(error) ? error : INFINITY;
  row.tolerance = tolerance;
  row.reference = std::move(reference);
  return row;
}

VerificationRow absolute_row(std::string quantity, double computed, double exact, double tolerance,
                             std::string reference) {
  VerificationRow row;
  row.quantity = std::move(quantity);
  row.computed = computed;
  row.exact = exact;
  row.relative = false;
  const double error = std::abs(computed - exact);
  row.error = std::isfinite(error) ? error : INFINITY;
  row.tolerance = tolerance;
  row.reference = std::move(reference);
  return row;
}

std::vector<VerificationCase> all_verification_cases() {
  std::vector<VerificationCase> cases;
  for (auto family : {analytic_verification_cases, dem_verification_cases, spf_verification_cases,
                      fem_verification_cases, sdp_verification_cases})
    for (auto& c : family())
      cases.push_back(std::move(c));
  return cases;
}

}  // namespace sandbridge::bridge
