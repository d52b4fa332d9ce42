# FEM tests (link sandbridge_fem only). Each executable is one ctest entry; all are small meshes.
set(_fem_tests
  test_fem_parameters
  test_fem_elastic
  test_fem_flow
  test_fem_consolidation
  test_fem_plasticity
)
foreach(_t IN LISTS _fem_tests)
  add_executable(${_t} ${_t}.cc)
  target_link_libraries(${_t} PRIVATE sandbridge_fem GTest::gtest_main sandbridge_warnings)
  add_test(NAME fem.${_t} COMMAND ${_t})
  set_tests_properties(fem.${_t} PROPERTIES LABELS fem TIMEOUT 300)
endforeach()
