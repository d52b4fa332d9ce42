# Tests of the run infrastructure, scenes and verification references.
add_executable(test_bridge
  test_risnes.cc
  test_run_context.cc
  test_sanding_output.cc
  test_wellbore_profile.cc
)
target_link_libraries(test_bridge PRIVATE sandbridge_bridge GTest::gtest_main sandbridge_warnings)
gtest_discover_tests(test_bridge DISCOVERY_TIMEOUT 60)

# The coupling scheme with dummy participants (links sandbridge_coupling only).
add_executable(test_coupling_scheme test_coupling_scheme.cc)
target_link_libraries(test_coupling_scheme PRIVATE sandbridge_coupling GTest::gtest_main sandbridge_warnings)
gtest_discover_tests(test_coupling_scheme PROPERTIES LABELS coupling)
