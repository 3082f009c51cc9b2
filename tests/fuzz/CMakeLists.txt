# libFuzzer harnesses (issue #23), built only with -DTRENCH_FUZZ=ON and clang (scripts/fuzz.sh).
# One small file per reader; readers that live in apps/ are compiled from their sources (as the
# tests in tests/apps do), once, into trench_fuzz_apps. Every target of the build carries -fsanitize=fuzzer-no-link,address,undefined
# (cmake/Sanitizers.cmake); the harnesses link with -fsanitize=fuzzer (libFuzzer's main).
set(A ${PROJECT_SOURCE_DIR}/apps)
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

# The readers that live in apps/ outside trench_apps_core, compiled once for all harnesses.
add_library(trench_fuzz_apps STATIC ${A}/trench_case.cpp ${A}/lab_case.cpp ${A}/calibrate.cpp ${A}/calibrate_screen.cpp
  ${A}/calibrate_cache.cpp ${A}/child_runs.cpp ${A}/validate.cpp ${PROJECT_SOURCE_DIR}/tests/support/exit_code_stub.cpp)
target_link_libraries(trench_fuzz_apps PUBLIC trench_apps_core trench_lab trench_calibration trench_validation
  trench_coupling trench_diagnosis)

trench_fuzz(fuzz_scene LIBS trench_apps_core)
trench_fuzz(fuzz_soil_bin_case LIBS trench_apps_core)
trench_fuzz(fuzz_trench_case LIBS trench_fuzz_apps)
trench_fuzz(fuzz_lab_case LIBS trench_fuzz_apps)
trench_fuzz(fuzz_calibration_plan LIBS trench_fuzz_apps)
trench_fuzz(fuzz_validation_plan LIBS trench_fuzz_apps)
trench_fuzz(fuzz_recording LIBS trench_diagnosis)
trench_fuzz(fuzz_force_csv LIBS trench_diagnosis)
trench_fuzz(fuzz_profiles_csv LIBS trench_diagnosis)
trench_fuzz(fuzz_lab_csv LIBS trench_diagnosis)
trench_fuzz(fuzz_mesh_stl LIBS trench_tool)
trench_fuzz(fuzz_mesh_obj LIBS trench_tool)
trench_fuzz(fuzz_checkpoint LIBS trench_dem)

get_property(_fuzz_targets GLOBAL PROPERTY TRENCH_FUZZ_TARGETS)
add_custom_target(fuzzers DEPENDS ${_fuzz_targets})
