// sandbridge: the command line. One table of subcommands; adding one is a row here and a
// function in apps/cli/.

#include <deal.II/base/exceptions.h>

#include <cstdio>
#include <cstring>
#include <exception>
#include <iostream>

#include "apps/cli/commands.h"

namespace {

using sandbridge::apps::Arguments;

struct Subcommand {
  const char* name;
  const char* summary;
  int (*run)(const Arguments& args);
};

const Subcommand subcommands[] = {
    {"run", "run a case file (a scene: analytic, DEM, FEM or hybrid)",
     sandbridge::apps::run_command},
    {"verify", "run the built-in verification cases against closed forms",
     sandbridge::apps::verify_command},
    {"params", "print the full parameter reference", sandbridge::apps::params_command},
    {"bench", "benchmarks: throughput and memory of the engines", sandbridge::apps::bench_command},
    {"calibrate", "virtual UCS and triaxial tests of a DEM material against target properties",
     sandbridge::apps::calibrate_command},
    {"study", "hybrid-vs-dem: the same cylinder as pure DEM and as the hybrid, compared",
     sandbridge::apps::study_command},
};

void print_help() {
  std::cout << sandbridge::apps::version_string()
            << ": sand production around wells, bonded-particle DEM near the well coupled to a "
               "poroelastic FEM far field.\n\nusage: sandbridge COMMAND [ARGS] "
               "(sandbridge COMMAND --help for each)\n\ncommands:\n";
  for (const auto& c : subcommands)
    std::printf("  %-10s %s\n", c.name, c.summary);
  std::printf("  %-10s %s\n", "--version", "print the version and git revision");
}

}  // namespace

int main(int argc, char** argv) {
  // Errors reach the user as sentences; deal.II's stack traces are for developers.
  dealii::deal_II_exceptions::suppress_stacktrace_in_exceptions();
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    print_help();
    return argc < 2 ? 2 : 0;
  }
  if (!std::strcmp(argv[1], "--version")) {
    std::cout << sandbridge::apps::version_string() << "\n";
    return 0;
  }
  const Arguments args(argv + 2, argv + argc);
  for (const auto& c : subcommands) {
    if (std::strcmp(argv[1], c.name) != 0)
      continue;
    try {
      return c.run(args);
    } catch (const std::exception& e) {
      // Every error reaches the user as a sentence and an exit code, never as an abort.
      std::cerr << "sandbridge " << c.name << ": error: " << e.what() << "\n";
      return 1;
    }
  }
  std::cerr << "sandbridge: unknown command '" << argv[1] << "' (try --help)\n";
  return 2;
}
