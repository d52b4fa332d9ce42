# The sandbridge command line: thin mains over bridge/, dem/ and fem/.
add_library(sandbridge_cli
  bench/bench_dem.cc
  bench/bench_fem.cc
  cli/bench_command.cc
  cli/calibrate_command.cc
  cli/case_reader.cc
  cli/params_command.cc
  cli/run_command.cc
  cli/study_command.cc
  cli/verify_command.cc
  cli/version.cc
)
target_include_directories(sandbridge_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sandbridge_cli PUBLIC sandbridge_bridge PRIVATE sandbridge_warnings)
target_compile_definitions(sandbridge_cli PUBLIC SANDBRIDGE_VERSION="${PROJECT_VERSION}")
# The git revision for summary.json and checkpoints, taken at build time (not at configure time,
# which would go stale with the next commit).
set(SANDBRIDGE_REVISION_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/git_revision.h)
add_custom_target(sandbridge_git_revision
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${SANDBRIDGE_REVISION_HEADER}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/git_revision.cmake
  BYPRODUCTS ${SANDBRIDGE_REVISION_HEADER}
  COMMENT "Reading the git revision")
add_dependencies(sandbridge_cli sandbridge_git_revision)
target_include_directories(sandbridge_cli PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)

add_executable(sandbridge main.cc)
target_link_libraries(sandbridge PRIVATE sandbridge_cli sandbridge_warnings)

# `cmake --build <dir> --target parameter-reference` rewrites cases/parameters.md from the code.
add_custom_target(parameter-reference
  COMMAND sandbridge params > ${PROJECT_SOURCE_DIR}/cases/parameters.md
  DEPENDS sandbridge
  COMMENT "Regenerating cases/parameters.md")
