# SPF tests (link sandbridge_spf).
foreach(name darcy seepage permeability cycle schedule)
  add_executable(test_spf_${name} test_${name}.cc)
  target_link_libraries(test_spf_${name} PRIVATE sandbridge_spf GTest::gtest_main sandbridge_warnings)
  gtest_discover_tests(test_spf_${name} PROPERTIES LABELS spf)
endforeach()

# Checkpoint sections of the SPF modules and the sand production (restart round trips).
add_executable(test_spf_checkpoint test_spf_checkpoint.cc)
target_link_libraries(test_spf_checkpoint PRIVATE sandbridge_spf GTest::gtest_main sandbridge_warnings)
gtest_discover_tests(test_spf_checkpoint PROPERTIES LABELS spf)

# The sanding scene killed twice and resumed from its checkpoints (runs the executable).
add_executable(test_sanding_resume test_sanding_resume.cc)
target_include_directories(test_sanding_resume PRIVATE ${PROJECT_SOURCE_DIR}/tests/apps)
target_link_libraries(test_sanding_resume PRIVATE sandbridge_bridge nlohmann_json::nlohmann_json
                                                  GTest::gtest_main sandbridge_warnings)
target_compile_definitions(test_sanding_resume PRIVATE
  SANDBRIDGE_EXECUTABLE="$<TARGET_FILE:sandbridge>"
  SANDBRIDGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_sanding_resume sandbridge)
gtest_discover_tests(test_sanding_resume DISCOVERY_TIMEOUT 60 PROPERTIES LABELS spf)
