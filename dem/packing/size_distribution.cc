#include "dem/packing/size_distribution.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace sandbridge::dem {

void SizeDistribution::declare_parameters(ParameterSchema& s) {
  s.declare_selection("size distribution", "uniform", {"uniform", "table"},
                      "uniform: radii uniform in [radius min, radius max]; table: the mass "
                      "distribution of 'size table'.");
  s.declare_real("radius min", 0.4e-3, 1e-9, 1.0, "m", "Smallest radius (uniform distribution).");
  s.declare_real("radius max", 1.3e-3, 1e-9, 1.0, "m", "Largest radius (uniform distribution).");
  s.declare_text("size table", "",
                 "Sieve table 'd1:F1, d2:F2, ...': diameter (m) and cumulative mass fraction "
                 "passing, diameters increasing, F from 0 to 1 (table distribution).");
}

void SizeDistribution::parse_parameters(const ParameterValues& v) {
  if (v.get_text("size distribution") == "table") {
    *this = table(parse_size_table(v.full_path("size table"), v.get_text("size table")));
  } else {
    *this = uniform(v.get_real("radius min"), v.get_real("radius max"));
  }
  const std::string path = v.full_path("size distribution");
  check(path.substr(0, path.size() - std::string("size distribution").size()));
}

SizeDistribution SizeDistribution::uniform(double r_min, double r_max) {
  SizeDistribution d;
  d.radius_min_ = r_min;
  d.radius_max_ = r_max;
  return d;
}

SizeDistribution SizeDistribution::table(std::vector<std::pair<double, double>> rows) {
  SizeDistribution d;
  d.table_ = std::move(rows);
  if (d.table_.size() >= 2) {
    d.radius_min_ = 0.5 * d.table_.front().first;
    d.radius_max_ = 0.5 * d.table_.back().first;
  }
  // Count weight of interval k: its mass fraction over the mean volume of a grain in it, with
  // diameters uniform in [a, b]: <d^3> = (b^4 - a^4) / (4 (b - a)).
  double total = 0.0;
  for (std::size_t k = 0; k + 1 < d.table_.size(); ++k) {
    const double a = d.table_[k].first, b = d.table_[k + 1].first;
    const double mass = d.table_[k + 1].second - d.table_[k].second;
    const double mean_d3 = b > a ? (b * b * b * b - a * a * a * a) / (4.0 * (b - a)) : a * a * a;
    total += mass > 0.0 && mean_d3 > 0.0 ? mass / mean_d3 : 0.0;
    d.interval_probability_.push_back(total);
  }
  for (double& p : d.interval_probability_)
    p = total > 0.0 ? p / total : 0.0;
  return d;
}

void SizeDistribution::check(const std::string& prefix) const {
  if (table_.empty()) {
    if (!(radius_min_ > 0.0))
      throw InputError(prefix + "radius min", format_number(radius_min_), "> 0 m");
    if (!(radius_max_ >= radius_min_))
      throw InputError(prefix + "radius max", format_number(radius_max_),
                       ">= radius min (" + format_number(radius_min_) + " m)");
    return;
  }
  const std::string name = prefix + "size table";
  if (table_.size() < 2)
    throw InputError(name, std::to_string(table_.size()) + " rows", "at least two rows");
  for (std::size_t k = 0; k < table_.size(); ++k) {
    const auto [d, f] = table_[k];
    if (!(d > 0.0))
      throw InputError(name, "diameter " + format_number(d) + " in row " + std::to_string(k + 1),
                       "diameters > 0 m");
    if (!(f >= 0.0 && f <= 1.0))
      throw InputError(name, "fraction " + format_number(f) + " in row " + std::to_string(k + 1),
                       "fractions in [0, 1]");
    if (k > 0 && !(d > table_[k - 1].first))
      throw InputError(name, "diameter " + format_number(d) + " in row " + std::to_string(k + 1),
                       "diameters strictly increasing");
    if (k > 0 && !(f >= table_[k - 1].second))
      throw InputError(name, "fraction " + format_number(f) + " in row " + std::to_string(k + 1),
                       "cumulative fractions non-decreasing");
  }
  if (table_.front().second != 0.0 || table_.back().second != 1.0)
    throw InputError(name,
                     "fractions " + format_number(table_.front().second) + " .. " +
                         format_number(table_.back().second),
                     "a first row with fraction 0 and a last row with fraction 1");
}

double SizeDistribution::sample_radius(std::mt19937_64& rng) const {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (table_.empty())
    return radius_min_ + (radius_max_ - radius_min_) * u(rng);
  const double pick = u(rng);
  const std::size_t k = static_cast<std::size_t>(
      std::lower_bound(interval_probability_.begin(), interval_probability_.end(), pick) -
      interval_probability_.begin());
  const std::size_t interval = std::min(k, interval_probability_.size() - 1);
  const double a = table_[interval].first, b = table_[interval + 1].first;
  return 0.5 * (a + (b - a) * u(rng));
}

double SizeDistribution::mean_grain_volume() const {
  // <d^3> of diameters uniform in [a, b]: (b^4 - a^4) / (4 (b - a)); a grain's volume pi d^3 / 6.
  const auto mean_cube = [](double a, double b) {
    return b > a ? (b * b * b * b - a * a * a * a) / (4.0 * (b - a)) : a * a * a;
  };
  if (table_.empty())
    return M_PI / 6.0 * mean_cube(2.0 * radius_min_, 2.0 * radius_max_);
  double mean = 0.0, below = 0.0;
  for (std::size_t k = 0; k < interval_probability_.size(); ++k) {
    mean += (interval_probability_[k] - below) * M_PI / 6.0 *
            mean_cube(table_[k].first, table_[k + 1].first);
    below = interval_probability_[k];
  }
  return mean;
}

double SizeDistribution::smallest_radius() const {
  return radius_min_;
}

double SizeDistribution::largest_radius() const {
  return radius_max_;
}

double SizeDistribution::cumulative_mass_fraction(double diameter) const {
  if (table_.empty()) {
    // Volume of radii below r for r uniform in [a, b]: proportional to r^4 - a^4.
    const double a = radius_min_, b = radius_max_, r = std::clamp(0.5 * diameter, a, b);
    if (b == a)
      return 0.5 * diameter >= a ? 1.0 : 0.0;
    return (r * r * r * r - a * a * a * a) / (b * b * b * b - a * a * a * a);
  }
  if (diameter <= table_.front().first)
    return 0.0;
  for (std::size_t k = 0; k + 1 < table_.size(); ++k) {
    const auto [a, fa] = table_[k];
    const auto [b, fb] = table_[k + 1];
    if (diameter > b)
      continue;
    // Uniform diameters in [a, b]: mass below d grows as d^4 - a^4.
    const double w = (std::pow(diameter, 4) - std::pow(a, 4)) / (std::pow(b, 4) - std::pow(a, 4));
    return fa + (fb - fa) * w;
  }
  return 1.0;
}

std::vector<std::pair<double, double>> parse_size_table(const std::string& parameter,
                                                        const std::string& text) {
  std::vector<std::pair<double, double>> rows;
  std::stringstream all(text);
  std::string item;
  while (std::getline(all, item, ',')) {
    const auto first = item.find_first_not_of(" \t");
    if (first == std::string::npos)
      continue;
    const auto colon = item.find(':');
    std::size_t used_d = 0, used_f = 0;
    double d = 0.0, f = 0.0;
    bool ok = colon != std::string::npos;
    try {
      if (ok) {
        const std::string ds = item.substr(0, colon), fs = item.substr(colon + 1);
        d = std::stod(ds, &used_d);
        f = std::stod(fs, &used_f);
        ok = ds.find_first_not_of(" \t", used_d) == std::string::npos &&
             fs.find_first_not_of(" \t", used_f) == std::string::npos;
      }
    } catch (const std::exception&) {
      ok = false;
    }
    if (!ok)
      throw InputError(parameter, "'" + item.substr(first) + "'",
                       "entries 'diameter:fraction' separated by commas, e.g. '0.8e-3:0, "
                       "2.6e-3:1'");
    rows.emplace_back(d, f);
  }
  return rows;
}

}  // namespace sandbridge::dem
