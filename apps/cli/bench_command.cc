#include <cstring>
#include <iostream>

#include "apps/bench/bench_dem.h"
#include "apps/bench/bench_fem.h"
#include "apps/cli/commands.h"

namespace sandbridge::apps {

namespace {

struct Benchmark {
  const char* name;
  const char* summary;
  int (*run)(int argc, char** argv);
};

// One row a benchmark: each prints throughput and memory and writes DIR/summary.json.
const Benchmark benchmarks[] = {
    {"dem", "particle-steps per second and bytes per particle on a dense periodic packing",
     run_bench_dem},
    {"fem", "degrees of freedom, assembly and solve time, Krylov iterations per refinement level",
     run_bench_fem},
};

void print_usage() {
  std::cout << "usage: sandbridge bench NAME [ARGS] (sandbridge bench NAME --help)\n\n"
               "Benchmarks measure throughput and memory; quote medians of several runs.\n\n";
  for (const auto& b : benchmarks)
    std::printf("  %-6s %s\n", b.name, b.summary);
}

}  // namespace

int bench_command(const Arguments& args) {
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    print_usage();
    return args.empty() ? 2 : 0;
  }
  for (const auto& b : benchmarks) {
    if (args[0] != b.name)
      continue;
    std::vector<std::string> rest(args.begin() + 1, args.end());
    std::vector<char*> argv;
    for (auto& a : rest)
      argv.push_back(a.data());
    return b.run(static_cast<int>(argv.size()), argv.data());
  }
  std::cerr << "sandbridge bench: unknown benchmark '" << args[0] << "' (try --help)\n";
  return 2;
}

}  // namespace sandbridge::apps
