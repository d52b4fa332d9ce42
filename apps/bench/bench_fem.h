#pragma once
// `sandbridge bench fem`: cost of the FEM far field under refinement.

namespace sandbridge::apps {

/// Arguments after "bench fem": [--refinements N] [--solver direct|iterative|both] [--dim 2|3]
/// [--ranks 1..4]. With --ranks the benchmark runs again under `mpirun -np R`.
/// Solves the drained wellbore of thesis Table 3.1 (quarter annulus, radial flow) on levels
/// 0..N and prints degrees of freedom, assembly and solve time and Krylov iterations per level.
/// Returns 0 on success, 2 on bad arguments, 1 on other errors.
int run_bench_fem(int argc, char** argv);

}  // namespace sandbridge::apps
