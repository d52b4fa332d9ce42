# sandbridge_spf: Darcy flow through the DEM zone (thesis chapter 3). Eigen; never deal.II.
add_library(sandbridge_spf
  cylindrical_grid.cc
  darcy_flow.cc
  seepage.cc
  permeability.cc
  cycle.cc
  loading_schedule.cc
)
target_include_directories(sandbridge_spf PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sandbridge_spf
  PUBLIC sandbridge_dem Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE sandbridge_warnings)
