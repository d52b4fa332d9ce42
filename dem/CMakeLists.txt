# sandbridge_dem: the discrete element model. Eigen, OpenMP and HDF5; never deal.II.
add_library(sandbridge_dem
  core/parameters.cc
  core/particles.cc
  core/domain.cc
  core/simulation.cc
  core/integrator.cc
  core/time_step.cc
  core/energy_budget.cc
  core/state_checkpoint.cc
  core/prescribed_displacement.cc
  core/memory_estimate.cc
  core/fluid.cc
  contact/contact_law.cc
  contact/parallel_bond.cc
  contact/pair_loops.cc
  neighbor/neighbor_list.cc
  neighbor/neighbor_list_checkpoint.cc
  wall/walls.cc
  wall/wall_forces.cc
  bench/packing.cc
  bench/bench.cc
  verify/impact.cc
  measure/measurement.cc
  measure/sector.cc
  packing/box_sample.cc
  packing/equilibrium_parameters.cc
  packing/size_distribution.cc
  packing/radius_expansion.cc
  packing/drilling.cc
  packing/vessel_walls_checkpoint.cc
  production/sand_production.cc
)
target_include_directories(sandbridge_dem PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sandbridge_dem
  PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE sandbridge_warnings)
# sqrt without errno lets the contact kernels use the hardware instruction inline.
target_compile_options(sandbridge_dem PRIVATE -fno-math-errno)
# The contact loop gains about 20 % from FMA and wider vectors; turn off for portable binaries.
option(SANDBRIDGE_DEM_NATIVE "Compile dem/ for the build machine's CPU (-march=native)" ON)
if(SANDBRIDGE_DEM_NATIVE)
  target_compile_options(sandbridge_dem PRIVATE -march=native)
endif()
