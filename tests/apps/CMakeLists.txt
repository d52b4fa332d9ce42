# Tests of the command line: they run the sandbridge executable as a user would.
sandbridge_cli_test(test_cli test_cli.cc)

# `sandbridge calibrate` and the strength analysis behind it (runs the small Castlegate case).
sandbridge_cli_test(test_calibrate test_calibrate.cc PROPERTIES TIMEOUT 300)
sandbridge_cli_test(test_calibrate_resume test_calibrate_resume.cc PROPERTIES TIMEOUT 300)

# The sanding scene on the small thick-walled cylinder (about a minute).
sandbridge_cli_test(test_sanding test_sanding.cc PROPERTIES TIMEOUT 600 LABELS spf)

# Killing a run and resuming it from its checkpoint.
sandbridge_cli_test(test_resume test_resume.cc)

# Damaged checkpoints and a full disk: the resume falls back, refuses, or the run fails cleanly.
# HDF5 to find a dataset's bytes in a checkpoint; full_disk_preload makes writes fail with ENOSPC.
add_library(full_disk_preload MODULE full_disk_preload.cc)
target_link_libraries(full_disk_preload PRIVATE ${CMAKE_DL_LIBS} sandbridge_warnings)
sandbridge_cli_test(test_checkpoint_integrity test_checkpoint_integrity.cc PROPERTIES TIMEOUT 300)
target_link_libraries(test_checkpoint_integrity PRIVATE PkgConfig::HDF5_MPI MPI::MPI_C)
target_compile_definitions(test_checkpoint_integrity PRIVATE
  FULL_DISK_PRELOAD="$<TARGET_FILE:full_disk_preload>")
add_dependencies(test_checkpoint_integrity full_disk_preload)

# The hybrid thick-walled cylinder: DEM near field, FEM far field, overlap band (three samples, about a minute).
sandbridge_cli_test(test_hybrid test_hybrid.cc PROPERTIES TIMEOUT 600 LABELS hybrid)
# sandbridge study hybrid-vs-dem on a 40 mm cylinder (pure DEM and one hybrid, about a minute).
sandbridge_cli_test(test_study test_study.cc PROPERTIES TIMEOUT 600 LABELS hybrid)

# The fem-wellbore scene: iterative against direct solver, transient and undrained modes (about 10 s).
sandbridge_cli_test(test_fem_wellbore test_fem_wellbore.cc PROPERTIES LABELS fem)
