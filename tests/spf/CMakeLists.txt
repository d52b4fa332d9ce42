# SPF tests (link sandbridge_spf). These run under ASan and UBSan in CI (label asan).
foreach(name darcy seepage permeability cycle schedule)
  add_executable(test_spf_${name} test_${name}.cc)
  target_link_libraries(test_spf_${name} PRIVATE sandbridge_spf GTest::gtest_main sandbridge_warnings)
  gtest_discover_tests(test_spf_${name} PROPERTIES LABELS spf)
  sandbridge_test_labels(test_spf_${name} spf asan)
endforeach()

# Checkpoint sections of the SPF modules and the sand production (restart round trips).
add_executable(test_spf_checkpoint test_spf_checkpoint.cc)
target_link_libraries(test_spf_checkpoint PRIVATE sandbridge_spf GTest::gtest_main sandbridge_warnings)
gtest_discover_tests(test_spf_checkpoint PROPERTIES LABELS spf)
sandbridge_test_labels(test_spf_checkpoint spf asan)

# The sanding scene killed twice and resumed from its checkpoints (runs the executable).
sandbridge_cli_test(test_sanding_resume test_sanding_resume.cc PROPERTIES LABELS spf)
