# sandbridge_dem: the discrete element model. Eigen, OpenMP and HDF5; never deal.II.
add_library(sandbridge_dem
  core/parameters.cc
  core/particles.cc
  core/domain.cc
  core/simulation.cc
  contact/contact_law.cc
  contact/parallel_bond.cc
  neighbor/neighbor_list.cc
  wall/walls.cc
  bench/packing.cc
  bench/bench.cc
)
target_include_directories(sandbridge_dem PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sandbridge_dem
  PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE sandbridge_warnings)
