# Unit and verification tests. Each module's tests link only what they test.
include(GoogleTest)

# Sets the ctest labels of every test gtest_discover_tests finds in `target` to the labels after
# it (all of them: the module's label too). The sanitizer lanes of .ci/run select tests by label:
# `asan` runs under AddressSanitizer and UBSan, `tsan` under ThreadSanitizer; the targets
# tests_asan and tests_tsan build what each lane runs (apps/setup/setup.sh sanitize).
# gtest_discover_tests(PROPERTIES LABELS "a;b") would hand the list on as separate arguments, so
# the labels are set by a ctest script read after the discovered tests (<target>_TESTS is the
# list gtest_discover_tests leaves there; a target not built has none and is left alone).
function(sandbridge_test_labels target)
  set(script "${CMAKE_CURRENT_BINARY_DIR}/${target}_labels.cmake")
  file(WRITE "${script}"
    "if(DEFINED ${target}_TESTS)\n"
    "  set_tests_properties(\${${target}_TESTS} PROPERTIES LABELS \"${ARGN}\")\n"
    "endif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${script}")
  foreach(lane asan tsan)
    if(lane IN_LIST ARGN)
      set_property(GLOBAL APPEND PROPERTY SANDBRIDGE_LANE_${lane} ${target})
    endif()
  endforeach()
endfunction()

# A test that runs the sandbridge executable as a user would: it is told where the executable
# and the source tree are, may use the shared helpers of tests/apps (cli_runner.h,
# kill_and_resume.h), and is built after the executable. Arguments after the source go to
# gtest_discover_tests (PROPERTIES TIMEOUT ..., LABELS ...).
function(sandbridge_cli_test name source)
  add_executable(${name} ${source})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/apps)
  target_link_libraries(${name} PRIVATE sandbridge_bridge nlohmann_json::nlohmann_json
                                        GTest::gtest_main sandbridge_warnings)
  target_compile_definitions(${name} PRIVATE
    SANDBRIDGE_EXECUTABLE="$<TARGET_FILE:sandbridge>"
    SANDBRIDGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${name} sandbridge)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 ${ARGN})
endfunction()

add_subdirectory(dem)
add_subdirectory(spf)
add_subdirectory(dem_io)
add_subdirectory(sdp)
add_subdirectory(fem)
add_subdirectory(bridge)
add_subdirectory(apps)

# tests_asan, tests_tsan: the executables of the tests labelled asan, tsan (not built by default).
foreach(lane asan tsan)
  get_property(lane_targets GLOBAL PROPERTY SANDBRIDGE_LANE_${lane})
  add_custom_target(tests_${lane})
  add_dependencies(tests_${lane} ${lane_targets})
endforeach()
