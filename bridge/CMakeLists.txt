# sandbridge_bridge: run infrastructure, scenes, verification cases and the DEM/FEM coupling
# participants (the scheme itself is sandbridge_coupling, in coupling/; the SDP experiments the
# SDP scenes run are sandbridge_sdp_rigs, in scenes/sdp_rigs/).
# The only module that sees both dem/ and fem/.
add_library(sandbridge_bridge
  run/atomic_file.cc
  run/checkpointer.cc
  run/phase_timer.cc
  run/progress.cc
  run/run_context.cc
  run/stop_request.cc
  input/dem_schema.cc
  input/input_checks.cc
  analytic/risnes.cc
  scenes/scenes.cc
  scenes/wellbore_parameters.cc
  scenes/analytic_scenes.cc
  scenes/dem_scenes.cc
  scenes/fem_scenes.cc
  scenes/sanding_output.cc
  scenes/dem_material.cc
  scenes/sanding_sample.cc
  scenes/wellbore_profile.cc
  scenes/spf_scenes.cc
  scenes/hybrid_scenes.cc
  coupling/fem_participant.cc
  coupling/dem_participant.cc
  coupling/flow_participants.cc
  scenes/sdp_scenes.cc
  scenes/sdp_triaxial_scenes.cc
  verify/registry.cc
  verify/analytic_cases.cc
  verify/dem_cases.cc
  verify/fem_cases.cc
  verify/spf_cases.cc
  calibrate/strength_analysis.cc
  calibrate/compression_test.cc
  calibrate/calibration_scene.cc
  calibrate/calibration_table.cc
  verify/sdp_cases.cc
)
target_include_directories(sandbridge_bridge PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sandbridge_bridge
  PUBLIC sandbridge_coupling sandbridge_dem sandbridge_spf sandbridge_sdp sandbridge_sdp_rigs sandbridge_dem_io sandbridge_fem sandbridge_dealii nlohmann_json::nlohmann_json
  PRIVATE sandbridge_warnings)
find_program(SANDBRIDGE_DEBIAN_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT SANDBRIDGE_DEBIAN_PYTHON)
  set(SANDBRIDGE_DEBIAN_PYTHON python3)
endif()
target_compile_definitions(sandbridge_bridge PRIVATE
  SANDBRIDGE_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/apps/plot/plot.py"
  SANDBRIDGE_PYTHON="${SANDBRIDGE_DEBIAN_PYTHON}")
add_subdirectory(coupling)
add_subdirectory(scenes/sdp_rigs)
