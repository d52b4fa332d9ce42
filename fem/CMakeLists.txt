# sandbridge_fem: the deal.II Biot poroelastic far field. Never includes dem/.
add_library(sandbridge_fem
  parameters.cc
  biot_solver.cc
  biot_mesh.cc
  biot_dofs.cc
  biot_assembly.cc
  biot_linear_solver.cc
  biot_plasticity.cc
  biot_locate.cc
  biot_interface.cc
  biot_postprocess.cc
  biot_output.cc
  angular_interpolant.cc
  material/linear_poroelastic.cc
  material/mohr_coulomb.cc
  analytic/closed_forms.cc
)
target_include_directories(sandbridge_fem PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sandbridge_fem PUBLIC sandbridge_dealii PRIVATE sandbridge_warnings)
# Debian's imported deal.ii target links libdeal.ii only, while inline deal.II code calls oneTBB
# and Trilinos directly: link the full dependency list that deal.IIConfig.cmake exports.
if(CMAKE_BUILD_TYPE STREQUAL "Debug")
  target_link_libraries(sandbridge_fem PUBLIC ${DEAL_II_LIBRARIES_DEBUG})
else()
  target_link_libraries(sandbridge_fem PUBLIC ${DEAL_II_LIBRARIES_RELEASE})
endif()
