# Particle snapshot output (links sandbridge_dem_io). All three run under ASan and UBSan in CI.
add_executable(test_dem_io test_particle_snapshot.cc)
target_link_libraries(test_dem_io PRIVATE sandbridge_dem_io GTest::gtest_main sandbridge_warnings)
gtest_discover_tests(test_dem_io DISCOVERY_TIMEOUT 60)
sandbridge_test_labels(test_dem_io dem_io asan)
# Checkpoint files and restart equality of the DEM engine; HDF5 itself to find the datasets'
# bytes in a file (and to write a file of the old format).
add_executable(test_dem_checkpoint test_checkpoint.cc)
target_link_libraries(test_dem_checkpoint PRIVATE sandbridge_dem_io PkgConfig::HDF5_MPI MPI::MPI_C
                                                  GTest::gtest_main sandbridge_warnings)
gtest_discover_tests(test_dem_checkpoint DISCOVERY_TIMEOUT 60)
sandbridge_test_labels(test_dem_checkpoint dem_io asan)
# Per-particle snapshot fields and broken bonds read back.
add_executable(test_dem_particle_fields test_particle_fields.cc)
target_link_libraries(test_dem_particle_fields PRIVATE sandbridge_dem_io GTest::gtest_main
                                                       sandbridge_warnings)
gtest_discover_tests(test_dem_particle_fields DISCOVERY_TIMEOUT 60)
sandbridge_test_labels(test_dem_particle_fields dem_io asan)
