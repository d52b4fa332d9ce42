// Statistics over the realizations of a DEM verification: one seed decides nothing near failure,
// so the tests that can fail by realization assert on the mean over seeds with a tolerance that
// states the spread, and compare two variants (thread counts, pair loops) by their standard
// errors.
#pragma once

#include <cmath>
#include <cstddef>
#include <vector>

namespace sandbridge::testing {

/// Sample mean and sample standard deviation (n - 1) of a set of realizations.
struct MeanSpread {
  double mean = 0.0;
  double sd = 0.0;
};

inline MeanSpread mean_spread(const std::vector<double>& values) {
  MeanSpread m;
  const double n = static_cast<double>(values.size());
  for (double x : values)
    m.mean += x / n;
  if (values.size() > 1) {
    for (double x : values)
      m.sd += (x - m.mean) * (x - m.mean) / (n - 1.0);
    m.sd = std::sqrt(m.sd);
  }
  return m;
}

/// Whether two sets of realizations have means that differ by less than `k` standard errors of
/// the difference (Welch): the test of "agree within the spread".
inline bool means_agree(const std::vector<double>& a, const std::vector<double>& b,
                        double k = 3.0) {
  const MeanSpread ma = mean_spread(a), mb = mean_spread(b);
  const double se = std::sqrt(ma.sd * ma.sd / static_cast<double>(a.size()) +
                              mb.sd * mb.sd / static_cast<double>(b.size()));
  return std::abs(ma.mean - mb.mean) <= k * se;
}

}  // namespace sandbridge::testing
