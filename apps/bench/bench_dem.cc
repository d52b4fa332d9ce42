#include "apps/bench/bench_dem.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "dem/bench/bench.h"
#include "dem/core/parameters.h"

namespace sandbridge::apps {

namespace {

void usage() {
  std::cerr << "usage: sandbridge bench dem --particles N --steps S --threads T [--bonded]\n"
               "                            --output DIR [--packing FILE] [--write-packing FILE]"
               " [--seed K]\n"
               "                            [--pair-loop vector|scalar]   (default vector)\n";
}

long parse_long(const std::string& flag, const std::string& text, long lower) {
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (end == text.c_str() || *end != '\0' || v < lower)
    throw dem::InputError(flag, text, "an integer >= " + std::to_string(lower));
  return v;
}

std::string json_number(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

void write_atomically(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream f(tmp);
    f << text;
    if (!f)
      throw std::runtime_error("cannot write " + tmp.string());
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace

int run_bench_dem(int argc, char** argv) {
  dem::BenchRequest q;
  std::string output;
  try {
    for (int k = 0; k < argc; ++k) {
      const std::string a = argv[k];
      auto value = [&]() -> std::string {
        if (k + 1 >= argc)
          throw dem::InputError(a, "", "a value after the flag");
        return argv[++k];
      };
      if (a == "--particles")
        q.n_particles = static_cast<std::size_t>(parse_long(a, value(), 8));
      else if (a == "--steps")
        q.n_steps = parse_long(a, value(), 1);
      else if (a == "--threads")
        q.threads = static_cast<int>(parse_long(a, value(), 1));
      else if (a == "--bonded")
        q.bonded = true;
      else if (a == "--pair-loop") {
        const std::string loop = value();
        if (loop != "vector" && loop != "scalar")
          throw dem::InputError(a, loop, "vector or scalar");
        q.vector_pair_loop = loop == "vector";
      } else if (a == "--output")
        output = value();
      else if (a == "--packing")
        q.packing_file = value();
      else if (a == "--write-packing")
        q.write_packing = value();
      else if (a == "--seed")
        q.seed = static_cast<std::uint64_t>(parse_long(a, value(), 0));
      else if (a == "--help" || a == "-h") {
        usage();
        return 0;
      } else
        throw dem::InputError(a, a, "one of the flags listed by --help");
    }
    if (output.empty())
      throw dem::InputError("--output", "", "an output folder");
  } catch (const dem::InputError& e) {
    std::cerr << "bench dem: " << e.what() << "\n";
    usage();
    return 2;
  }
  try {
    std::filesystem::create_directories(output);
    const dem::BenchResult r = dem::run_dem_benchmark(q);
    std::string json = "{\n";
    json += "  \"benchmark\": \"dem\",\n";
    json += "  \"particle_steps_per_second\": " + json_number(r.particle_steps_per_second) + ",\n";
    json += "  \"bytes_per_particle\": " + json_number(r.bytes_per_particle) + ",\n";
    json += "  \"contacts_per_particle\": " + json_number(r.contacts_per_particle) + ",\n";
    json += "  \"threads\": " + std::to_string(r.threads) + ",\n";
    json += "  \"n_particles\": " + std::to_string(r.n_particles) + ",\n";
    json += "  \"n_steps\": " + std::to_string(r.n_steps) + ",\n";
    json += "  \"bonded\": " + std::string(r.bonded ? "true" : "false") + ",\n";
    json += "  \"pair_loop\": \"" + r.pair_loop + "\",\n";
    json += "  \"n_bonds\": " + std::to_string(r.n_bonds) + ",\n";
    json += "  \"time_step_s\": " + json_number(r.time_step) + ",\n";
    json += "  \"step_seconds\": " + json_number(r.step_seconds) + ",\n";
    json += "  \"step_cpu_seconds\": " + json_number(r.step_cpu_seconds) + ",\n";
    json += "  \"setup_seconds\": " + json_number(r.setup_seconds) + ",\n";
    json += "  \"neighbour_rebuilds\": " + std::to_string(r.n_rebuilds) + "\n";
    json += "}\n";
    write_atomically(std::filesystem::path(output) / "summary.json", json);
    std::printf("%-28s %14s\n", "quantity", "value");
    std::printf("%-28s %14zu\n", "particles", r.n_particles);
    std::printf("%-28s %14ld\n", "steps", r.n_steps);
    std::printf("%-28s %14d\n", "threads", r.threads);
    std::printf("%-28s %14s\n", "bonded", r.bonded ? "yes" : "no");
    std::printf("%-28s %14s\n", "pair loop", r.pair_loop.c_str());
    std::printf("%-28s %14.4g\n", "time step [s]", r.time_step);
    std::printf("%-28s %14.4g\n", "particle-steps per second", r.particle_steps_per_second);
    std::printf("%-28s %14.1f\n", "bytes per particle", r.bytes_per_particle);
    std::printf("%-28s %14.3f\n", "contacts per particle", r.contacts_per_particle);
    std::printf("%-28s %14.3f\n", "stepping time [s]", r.step_seconds);
    std::printf("%-28s %14.3f\n", "stepping CPU time [s]", r.step_cpu_seconds);
    std::printf("%-28s %14.3f\n", "setup time [s]", r.setup_seconds);
    std::printf("%-28s %14zu\n", "neighbour rebuilds", r.n_rebuilds);
    std::printf("%-28s %14.3f\n", "list pairs per particle", r.pairs_per_particle);
    return 0;
  } catch (const dem::InputError& e) {
    std::cerr << "bench dem: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "bench dem: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace sandbridge::apps
