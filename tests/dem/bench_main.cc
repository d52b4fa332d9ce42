// Stand-alone driver of the DEM benchmark (the same code as `sandbridge bench dem`), for
// profiling without the rest of the application.
#include "apps/bench/bench_dem.h"

int main(int argc, char** argv) {
  return sandbridge::apps::run_bench_dem(argc - 1, argv + 1);
}
