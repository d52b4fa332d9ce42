# DEM tests (link sandbridge_dem only). All run under ASan and UBSan in CI (label asan); the
# one- and two-thread runs of test_threads*.cc also under ThreadSanitizer (label tsan): the
# contact, bond, wall and neighbour-list loops on two threads.
foreach(name kernels impact bond threads measure walls_coupling production rolling band blowup assert)
  add_executable(test_dem_${name} test_${name}.cc)
  target_link_libraries(test_dem_${name} PRIVATE sandbridge_dem GTest::gtest_main sandbridge_warnings)
  gtest_discover_tests(test_dem_${name} PROPERTIES LABELS dem)
  if(name MATCHES "^threads")
    sandbridge_test_labels(test_dem_${name} dem asan tsan)
  else()
    sandbridge_test_labels(test_dem_${name} dem asan)
  endif()
endforeach()
# The eight-lane bond update is tested directly, so this test is built for the CPU as dem/ is.
if(SANDBRIDGE_DEM_NATIVE)
  target_compile_options(test_dem_bond PRIVATE -march=native)
endif()

# Sample preparation (packing, consolidation, bonding, drilling) and measurement regions.
foreach(name sample_preparation measure_sector threads_sample)
  add_executable(test_dem_${name} test_${name}.cc)
  target_link_libraries(test_dem_${name} PRIVATE sandbridge_dem GTest::gtest_main sandbridge_warnings)
  gtest_discover_tests(test_dem_${name} PROPERTIES LABELS dem)
  if(name MATCHES "^threads")
    sandbridge_test_labels(test_dem_${name} dem asan tsan)
  else()
    sandbridge_test_labels(test_dem_${name} dem asan)
  endif()
endforeach()

# Stand-alone benchmark driver (not a test, not built by default).
add_executable(dem_bench_standalone EXCLUDE_FROM_ALL bench_main.cc
  ${PROJECT_SOURCE_DIR}/apps/bench/bench_dem.cc)
target_link_libraries(dem_bench_standalone PRIVATE sandbridge_dem sandbridge_warnings)
