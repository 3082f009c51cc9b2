# libFuzzer harnesses (issue #23), built only with -DTRENCH_FUZZ=ON and clang (scripts/fuzz.sh).
# One small file per reader, linked with the reader's library (case_io/, calibration/pipeline/,
# validation/). Every target of the build carries -fsanitize=fuzzer-no-link,address,undefined
# (cmake/Sanitizers.cmake); the harnesses link with -fsanitize=fuzzer (libFuzzer's main).
function(trench_fuzz name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp ${F_SOURCES})
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE TRENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
  set_property(GLOBAL APPEND PROPERTY TRENCH_FUZZ_TARGETS ${name})
endfunction()

trench_fuzz(fuzz_scene LIBS trench_case_io)
trench_fuzz(fuzz_soil_bin_case LIBS trench_case_io)
trench_fuzz(fuzz_trench_case LIBS trench_case_io)
trench_fuzz(fuzz_lab_case LIBS trench_case_io)
trench_fuzz(fuzz_calibration_plan LIBS trench_calibration_pipeline)
trench_fuzz(fuzz_validation_plan LIBS trench_validation_pipeline)
trench_fuzz(fuzz_recording LIBS trench_diagnosis)
trench_fuzz(fuzz_force_csv LIBS trench_diagnosis)
trench_fuzz(fuzz_profiles_csv LIBS trench_diagnosis)
trench_fuzz(fuzz_lab_csv LIBS trench_diagnosis)
trench_fuzz(fuzz_mesh_stl LIBS trench_tool)
trench_fuzz(fuzz_mesh_obj LIBS trench_tool)
trench_fuzz(fuzz_checkpoint LIBS trench_dem)

get_property(_fuzz_targets GLOBAL PROPERTY TRENCH_FUZZ_TARGETS)
add_custom_target(fuzzers DEPENDS ${_fuzz_targets})
