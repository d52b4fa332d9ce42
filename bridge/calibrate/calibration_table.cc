#include <cmath>
#include <cstdio>

#include "bridge/calibrate/calibration.h"

namespace sandbridge::bridge {

std::string calibration_table(const nlohmann::json& results) {
  std::string out;
  char line[256];
  std::snprintf(line, sizeof line, "%-36s %-5s %12s %12s %12s\n", "quantity", "unit", "target",
                "obtained", "rel. diff.");
  out += line;
  const auto cell = [](const nlohmann::json& v, double scale, const char* format) {
    char b[32];
    if (v.is_number())
      std::snprintf(b, sizeof b, format, v.get<double>() / scale);
    else
      std::snprintf(b, sizeof b, "%s", "-");
    return std::string(b);
  };
  for (const auto& row : results.at("comparison")) {
    const double scale = row.at("scale").get<double>();
    std::snprintf(line, sizeof line, "%-36s %-5s %12s %12s %12s\n",
                  row.at("quantity").get<std::string>().c_str(),
                  row.at("unit").get<std::string>().c_str(),
                  cell(row.at("target"), scale, "%.4g").c_str(),
                  cell(row.at("obtained"), scale, "%.4g").c_str(),
                  row.at("relative_difference").is_number()
                      ? cell(row.at("relative_difference"), 0.01, "%+.1f %%").c_str()
                      : "-");
    out += line;
  }
  return out;
}

}  // namespace sandbridge::bridge
