# The sandbridge command line: thin mains over bridge/, dem/ and fem/.
add_library(sandbridge_cli
  bench/bench_dem.cc
  bench/bench_fem.cc
  cli/bench_command.cc
  cli/calibrate_command.cc
  cli/case_reader.cc
  cli/params_command.cc
  cli/run_command.cc
  cli/verify_command.cc
  cli/version.cc
)
target_include_directories(sandbridge_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sandbridge_cli PUBLIC sandbridge_bridge PRIVATE sandbridge_warnings)
target_compile_definitions(sandbridge_cli PUBLIC
  SANDBRIDGE_VERSION="${PROJECT_VERSION}"
  SANDBRIDGE_GIT_REVISION="${SANDBRIDGE_GIT_REVISION}")

add_executable(sandbridge main.cc)
target_link_libraries(sandbridge PRIVATE sandbridge_cli sandbridge_warnings)

# `cmake --build <dir> --target parameter-reference` rewrites cases/parameters.md from the code.
add_custom_target(parameter-reference
  COMMAND sandbridge params > ${PROJECT_SOURCE_DIR}/cases/parameters.md
  DEPENDS sandbridge
  COMMENT "Regenerating cases/parameters.md")
