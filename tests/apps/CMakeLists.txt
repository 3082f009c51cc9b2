# Tests of the case readers and run plumbing in apps/ (the command line itself is thin).
set(APPS_TEST_SOURCES test_scene_case.cpp)
foreach(src test_soil_bin_case.cpp)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${src})
    list(APPEND APPS_TEST_SOURCES ${src})
  endif()
endforeach()
trench_add_test(apps_tests SOURCES ${APPS_TEST_SOURCES} LIBS trench_apps_core)

# The calibration pipeline (issue #5 §3) with a closed-form response in place of the DEM.
trench_add_test(calibrate_tests SOURCES test_calibrate.cpp ${PROJECT_SOURCE_DIR}/apps/calibrate.cpp
                ${PROJECT_SOURCE_DIR}/apps/lab_case.cpp LIBS trench_lab trench_apps_core trench_calibration LABELS calibration)

# The trench run end to end (issue #4): a short trench in the default suite, and the embedded
# default case (the README's main job, a few minutes) under the `validation` label.
if(TARGET trench_apps_trench AND TARGET trench_viz)
  trench_add_test(trench_e2e_tests SOURCES test_trench_e2e.cpp ${PROJECT_SOURCE_DIR}/tests/support/exit_code_stub.cpp LIBS trench_apps_trench trench_viz)
  trench_add_test(trench_validation_tests SOURCES test_trench_e2e.cpp ${PROJECT_SOURCE_DIR}/tests/support/exit_code_stub.cpp LIBS trench_apps_trench trench_viz LABELS validation)
  target_compile_definitions(trench_validation_tests PRIVATE TRENCH_VALIDATION=1)
endif()
