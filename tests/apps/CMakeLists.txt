# Tests of the command line: they run the sandbridge executable as a user would.
add_executable(test_cli test_cli.cc)
target_link_libraries(test_cli PRIVATE sandbridge_bridge nlohmann_json::nlohmann_json
                                       GTest::gtest_main sandbridge_warnings)
target_compile_definitions(test_cli PRIVATE
  SANDBRIDGE_EXECUTABLE="$<TARGET_FILE:sandbridge>"
  SANDBRIDGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_cli sandbridge)
gtest_discover_tests(test_cli DISCOVERY_TIMEOUT 60)

# `sandbridge calibrate` and the strength analysis behind it (runs the small Castlegate case).
add_executable(test_calibrate test_calibrate.cc)
target_link_libraries(test_calibrate PRIVATE sandbridge_bridge nlohmann_json::nlohmann_json
                                             GTest::gtest_main sandbridge_warnings)
target_compile_definitions(test_calibrate PRIVATE
  SANDBRIDGE_EXECUTABLE="$<TARGET_FILE:sandbridge>"
  SANDBRIDGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_calibrate sandbridge)
gtest_discover_tests(test_calibrate DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
add_executable(test_calibrate_resume test_calibrate_resume.cc)
target_link_libraries(test_calibrate_resume PRIVATE sandbridge_bridge nlohmann_json::nlohmann_json
                                                    GTest::gtest_main sandbridge_warnings)
target_compile_definitions(test_calibrate_resume PRIVATE
  SANDBRIDGE_EXECUTABLE="$<TARGET_FILE:sandbridge>"
  SANDBRIDGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_calibrate_resume sandbridge)
gtest_discover_tests(test_calibrate_resume DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# The sanding scene on the small thick-walled cylinder (about a minute).
add_executable(test_sanding test_sanding.cc)
target_link_libraries(test_sanding PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main
                                           sandbridge_warnings)
target_compile_definitions(test_sanding PRIVATE
  SANDBRIDGE_EXECUTABLE="$<TARGET_FILE:sandbridge>"
  SANDBRIDGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_sanding sandbridge)
gtest_discover_tests(test_sanding DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS spf)

# Killing a run and resuming it from its checkpoint.
add_executable(test_resume test_resume.cc)
target_link_libraries(test_resume PRIVATE sandbridge_bridge nlohmann_json::nlohmann_json
                                          GTest::gtest_main sandbridge_warnings)
target_compile_definitions(test_resume PRIVATE
  SANDBRIDGE_EXECUTABLE="$<TARGET_FILE:sandbridge>"
  SANDBRIDGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_resume sandbridge)
gtest_discover_tests(test_resume DISCOVERY_TIMEOUT 60)
