# DEM tests (link sandbridge_dem only).
foreach(name kernels impact bond threads)
  add_executable(test_dem_${name} test_${name}.cc)
  target_link_libraries(test_dem_${name} PRIVATE sandbridge_dem GTest::gtest_main sandbridge_warnings)
  gtest_discover_tests(test_dem_${name} PROPERTIES LABELS dem)
endforeach()
