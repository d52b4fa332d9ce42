# sandbridge_fem: the deal.II Biot poroelastic far field. Never includes dem/.
add_library(sandbridge_fem INTERFACE)
target_include_directories(sandbridge_fem INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(sandbridge_fem INTERFACE sandbridge_dealii)
