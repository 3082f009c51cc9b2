set(EMBED_HDR ${CMAKE_CURRENT_BINARY_DIR}/generated/trench_embedded_cases.hpp)
add_custom_command(OUTPUT ${EMBED_HDR}
  COMMAND ${CMAKE_COMMAND} -DSRC_DIR=${PROJECT_SOURCE_DIR} -DOUT=${EMBED_HDR} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_cases.cmake
  DEPENDS ${PROJECT_SOURCE_DIR}/cases/demo_cohesive_bed.toml ${PROJECT_SOURCE_DIR}/cases/trench_default.toml
          ${PROJECT_SOURCE_DIR}/meshes/shovel_default.stl ${CMAKE_CURRENT_SOURCE_DIR}/embed_cases.cmake
  COMMENT "Embedding default cases")
add_custom_target(trench_embedded DEPENDS ${EMBED_HDR})

# Run plumbing shared by the subcommands (the case readers are case_io/, the run folders and the
# run cache runs/), and `doe`, which needs no VTK (tests/calibration drives it in-process).
add_library(trench_apps_core STATIC xvfb_reexec.cpp cmd_doe.cpp)
target_include_directories(trench_apps_core PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(trench_apps_core PUBLIC trench_case_io trench_runs trench_calibration trench_dem nlohmann_json::nlohmann_json
  CLI11::CLI11)
add_dependencies(trench_apps_core trench_embedded)

# The subcommands draw pictures, so they need VTK; with TRENCH_WITH_VTK=OFF only the libraries
# (dem, tool, coupling, calibration, lab, case_io, runs, validation) and their tests are built.
if(NOT TRENCH_WITH_VTK)
  message(STATUS "TRENCH_WITH_VTK=OFF: trench-simulation is not built (it needs viz_offscreen)")
  return()
endif()

# Every other subcommand (one cmd_*.cpp each: options, a library call, printing) and the pictures,
# the only app code that calls viz_offscreen/. A library, so that the tests link the commands
# without main.cpp (tests/support/exit_code_stub.cpp stands in for its exit_code()).
add_library(trench_apps STATIC cmd_trench.cpp trench_pictures.cpp cmd_synthesize.cpp cmd_diagnose.cpp diagnose_pictures.cpp
  cmd_scene.cpp cmd_bench.cpp cmd_soil_bin.cpp soil_bin_pictures.cpp cmd_lab.cpp lab_pictures.cpp cmd_calibrate.cpp
  calibration_pictures.cpp cmd_validate.cpp)
target_link_libraries(trench_apps PUBLIC trench_apps_core trench_trench_job trench_coupling trench_diagnosis trench_calibration_pipeline
  trench_validation_pipeline trench_lab trench_lab_job trench_bench trench_viz CLI11::CLI11)

add_executable(trench-simulation main.cpp)
target_link_libraries(trench-simulation PRIVATE trench_apps)
set_target_properties(trench-simulation PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
