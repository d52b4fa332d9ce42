#include "dem/core/memory_estimate.h"

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "dem/core/parameters.h"

namespace sandbridge::dem {

double estimated_dem_bytes(double n_particles) {
  return static_cast<double>(kBaseProcessBytes) +
         static_cast<double>(kBytesPerParticle) * n_particles;
}

double available_memory_bytes() {
  std::ifstream meminfo("/proc/meminfo");
  std::string line;
  while (std::getline(meminfo, line)) {
    std::istringstream fields(line);
    std::string key;
    double kilobytes = 0.0;
    if (fields >> key >> kilobytes && key == "MemAvailable:")
      return 1024.0 * kilobytes;
  }
  const long pages = sysconf(_SC_PHYS_PAGES), page_size = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page_size > 0 ? static_cast<double>(pages) * static_cast<double>(page_size)
                                    : 1.0e300;
}

namespace {

std::string gigabytes(double bytes) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f GB", bytes / 1.0e9);
  return b;
}

}  // namespace

void require_memory_for_particles(const std::string& parameter, const std::string& value,
                                  double n_particles) {
  const double needed = estimated_dem_bytes(n_particles);
  const double available = available_memory_bytes();
  if (needed <= available)
    return;
  char count[32];
  std::snprintf(count, sizeof count, "%.3g", n_particles);
  throw InputError(parameter, value,
                   std::string("a sample that fits in memory: ") + count + " grains need about " +
                       gigabytes(needed) + " (" + std::to_string(kBytesPerParticle / 1024) +
                       " kB a grain), " + gigabytes(available) + " are available");
}

}  // namespace sandbridge::dem
