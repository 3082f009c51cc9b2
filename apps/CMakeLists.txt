set(EMBED_HDR ${CMAKE_CURRENT_BINARY_DIR}/generated/trench_embedded_cases.hpp)
add_custom_command(OUTPUT ${EMBED_HDR}
  COMMAND ${CMAKE_COMMAND} -DSRC_DIR=${PROJECT_SOURCE_DIR} -DOUT=${EMBED_HDR} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_cases.cmake
  DEPENDS ${PROJECT_SOURCE_DIR}/cases/demo_cohesive_bed.toml ${PROJECT_SOURCE_DIR}/cases/trench_default.toml
          ${PROJECT_SOURCE_DIR}/meshes/shovel_default.stl ${CMAKE_CURRENT_SOURCE_DIR}/embed_cases.cmake
  COMMENT "Embedding default cases")
add_custom_target(trench_embedded DEPENDS ${EMBED_HDR})

# Case reading and run plumbing shared by every subcommand.
add_library(trench_apps_core STATIC case_reader.cpp scene_case.cpp run_output.cpp run_estimate.cpp progress.cpp summary.cpp soil_bin_case.cpp
  xvfb_reexec.cpp)
target_include_directories(trench_apps_core PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(trench_apps_core PUBLIC trench_dem nlohmann_json::nlohmann_json)
target_compile_definitions(trench_apps_core PUBLIC TRENCH_VERSION="${PROJECT_VERSION}")
add_dependencies(trench_apps_core trench_embedded)

# The command itself draws pictures, so it needs VTK; with TRENCH_WITH_VTK=OFF only the libraries
# (dem, tool, coupling, calibration, lab, the case readers) and their tests are built.
if(NOT TRENCH_WITH_VTK)
  message(STATUS "TRENCH_WITH_VTK=OFF: trench-simulation is not built (it needs viz_offscreen)")
  return()
endif()

# The trench run (issue #4): case reader and run command, and its pictures (the only app code
# that calls viz_offscreen/).
# `synthesize` (issue #7) reuses the run (run_trench_job) and the diagnosis effects and recordings.
add_library(trench_apps_trench STATIC trench_case.cpp cmd_trench.cpp trench_pictures.cpp cmd_synthesize.cpp cmd_diagnose.cpp diagnose_pictures.cpp)
target_link_libraries(trench_apps_trench PUBLIC trench_apps_core trench_coupling trench_diagnosis trench_viz CLI11::CLI11)

set(CLI_SOURCES main.cpp cmd_scene.cpp cmd_bench.cpp cmd_doe.cpp)
foreach(src cmd_soil_bin.cpp soil_bin_pictures.cpp)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${src})
    list(APPEND CLI_SOURCES ${src})
  endif()
endforeach()
# Virtual lab tests (issue #5 §1): `lab aor|shear` (apps/cmd_lab.cpp, lab_case.cpp, lab_pictures.cpp)
list(APPEND CLI_SOURCES cmd_lab.cpp lab_case.cpp lab_pictures.cpp)
# The calibration pipeline (issue #5 §3): `calibrate` (apps/calibrate.cpp, cmd_calibrate.cpp)
list(APPEND CLI_SOURCES calibrate.cpp calibrate_cache.cpp calibrate_screen.cpp calibration_pictures.cpp cmd_calibrate.cpp child_runs.cpp)
# Validation against the field (issue #6): `validate` (apps/validate.cpp, cmd_validate.cpp)
list(APPEND CLI_SOURCES validate.cpp cmd_validate.cpp)
add_executable(trench-simulation ${CLI_SOURCES})
target_link_libraries(trench-simulation PRIVATE trench_lab trench_viz)
target_link_libraries(trench-simulation PRIVATE trench_apps_core trench_apps_trench trench_calibration trench_validation CLI11::CLI11)
set_target_properties(trench-simulation PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
if(TRENCH_WITH_MPI AND MPI_CXX_FOUND)
  target_link_libraries(trench-simulation PRIVATE MPI::MPI_CXX)
  set_source_files_properties(cmd_calibrate.cpp PROPERTIES COMPILE_DEFINITIONS TRENCH_HAVE_MPI=1)
endif()
