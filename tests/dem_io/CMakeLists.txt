# Particle snapshot output (links sandbridge_dem_io).
add_executable(test_dem_io test_particle_snapshot.cc)
target_link_libraries(test_dem_io PRIVATE sandbridge_dem_io GTest::gtest_main sandbridge_warnings)
gtest_discover_tests(test_dem_io DISCOVERY_TIMEOUT 60)
