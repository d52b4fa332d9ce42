# SDP water-element kernels (link sandbridge_sdp); the experiments on them, undrained
# compression, oedometer and triaxial tests, link sandbridge_sdp_rigs (bridge/scenes/sdp_rigs/).
add_executable(test_sdp test_water_element.cc)
target_link_libraries(test_sdp PRIVATE sandbridge_sdp GTest::gtest_main sandbridge_warnings)
gtest_discover_tests(test_sdp DISCOVERY_TIMEOUT 60)
sandbridge_test_labels(test_sdp sdp asan)
# The rig tests below are not in the ASan lane: a few minutes each under ASan (the oedometer
# and undrained-compression runs), more than the CI budget holds.
# Water elements in the DEM engine and the chapter 4 cases against Skempton B and Terzaghi.
add_executable(test_sdp_coupling test_water_coupling.cc test_oedometer_irregular.cc)
target_link_libraries(test_sdp_coupling PRIVATE sandbridge_sdp_rigs GTest::gtest_main sandbridge_warnings)
gtest_discover_tests(test_sdp_coupling DISCOVERY_TIMEOUT 60)
# One-dimensional consolidation on the SPF Darcy grid and the oedometer coupled to it.
add_executable(test_sdp_oedometer_darcy test_oedometer_darcy.cc)
target_link_libraries(test_sdp_oedometer_darcy PRIVATE sandbridge_sdp_rigs sandbridge_spf GTest::gtest_main sandbridge_warnings)
gtest_discover_tests(test_sdp_oedometer_darcy DISCOVERY_TIMEOUT 60)
# Consolidated drained and undrained triaxial tests on Syncrude sand (thesis chapter 5).
add_executable(test_sdp_triaxial test_triaxial.cc)
target_link_libraries(test_sdp_triaxial PRIVATE sandbridge_sdp_rigs GTest::gtest_main sandbridge_warnings)
gtest_discover_tests(test_sdp_triaxial DISCOVERY_TIMEOUT 60)
# The triaxial scene killed and resumed from its checkpoints (runs the executable).
sandbridge_cli_test(test_sdp_triaxial_resume test_triaxial_resume.cc)
# The oedometer scene killed and resumed from its checkpoints (runs the executable).
sandbridge_cli_test(test_sdp_oedometer_resume test_oedometer_resume.cc)
