#pragma once
// `sandbridge bench dem`: the DEM performance benchmark from the command line.

namespace sandbridge::apps {

/// Arguments after "bench dem": --particles N --steps S --threads T [--bonded] --output DIR
/// [--packing FILE] [--write-packing FILE] [--seed K]. Writes DIR/summary.json (atomically) and
/// prints a table. Returns 0 on success, 2 on bad arguments, 1 on other errors.
int run_bench_dem(int argc, char** argv);

}  // namespace sandbridge::apps
