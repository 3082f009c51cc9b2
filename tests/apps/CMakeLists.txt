# Tests of the case readers and run plumbing in apps/ (the command line itself is thin).
set(APPS_TEST_SOURCES test_scene_case.cpp test_fuzz_regressions.cpp)
foreach(src test_soil_bin_case.cpp)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${src})
    list(APPEND APPS_TEST_SOURCES ${src})
  endif()
endforeach()
trench_add_test(apps_tests SOURCES ${APPS_TEST_SOURCES} LIBS trench_apps_core)

# The calibration pipeline (issue #5 §3) with a closed-form response in place of the DEM.
trench_add_test(calibrate_tests SOURCES test_calibrate.cpp ${PROJECT_SOURCE_DIR}/apps/calibrate.cpp ${PROJECT_SOURCE_DIR}/apps/calibrate_screen.cpp
                ${PROJECT_SOURCE_DIR}/apps/calibrate_cache.cpp ${PROJECT_SOURCE_DIR}/apps/child_runs.cpp
                ${PROJECT_SOURCE_DIR}/apps/lab_case.cpp test_bad_calibration_plans.cpp LIBS trench_lab trench_apps_core trench_calibration LABELS calibration)

# `calibrate` under mpirun gives what it gives on one machine: a tiny real calibration (9 + 1
# DEM runs of a few seconds) twice. Only where the command is built with MPI and mpirun exists.
find_program(TRENCH_MPIRUN mpirun)
if(TARGET trench-simulation AND TRENCH_WITH_MPI AND MPI_CXX_FOUND AND TRENCH_MPIRUN)
  add_test(NAME calibrate_mpi_matches_one_machine
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_calibrate_mpi.sh $<TARGET_FILE:trench-simulation>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/calibrate_mpi_work)
  set_tests_properties(calibrate_mpi_matches_one_machine PROPERTIES LABELS "calibration;mpi" TIMEOUT 900)
endif()

# The trench run end to end (issue #4): a short trench in the default suite, and the embedded
# default case (the README's main job, a few minutes) under the `validation` label.
if(TARGET trench_apps_trench AND TARGET trench_viz)
  trench_add_test(trench_e2e_tests SOURCES test_trench_e2e.cpp ${PROJECT_SOURCE_DIR}/tests/support/exit_code_stub.cpp LIBS trench_apps_trench trench_viz)
  trench_add_test(trench_validation_tests SOURCES test_trench_e2e.cpp ${PROJECT_SOURCE_DIR}/tests/support/exit_code_stub.cpp LIBS trench_apps_trench trench_viz LABELS validation)
  target_compile_definitions(trench_validation_tests PRIVATE TRENCH_VALIDATION=1)
  # a resumed trench run is byte-identical to an uninterrupted one (issue #23), and the run's
  # size estimate and file-system refusals
  # (OMP_WAIT_POLICY=PASSIVE: the 2-thread runs force the threaded paths on a bin of 4,000
  # particles; spinning threads on a busy 2-core machine made them 3x slower)
  trench_add_test(trench_resume_tests SOURCES test_trench_resume.cpp ${PROJECT_SOURCE_DIR}/tests/support/exit_code_stub.cpp LIBS trench_apps_trench
                  ENVIRONMENT OMP_WAIT_POLICY=PASSIVE)
  target_compile_definitions(trench_resume_tests PRIVATE TRENCH_CLI="$<TARGET_FILE:trench-simulation>")
  add_dependencies(trench_resume_tests trench-simulation)
  trench_add_test(run_safety_tests SOURCES test_run_safety.cpp ${PROJECT_SOURCE_DIR}/tests/support/exit_code_stub.cpp LIBS trench_apps_trench)
  # the diagnosis pictures (issue #7, apps/diagnose_pictures.cpp) on a synthetic diagnosis
  trench_add_test(diagnose_pictures_tests SOURCES test_diagnose_pictures.cpp LIBS trench_apps_trench trench_viz LABELS viz)
  # `validate` (issue #6): the plan, the derived case texts, the comparison and its checks, and the
  # trench case's include, on synthetic summaries (no DEM).
  trench_add_test(validate_tests SOURCES test_validate.cpp test_bad_validation_plans.cpp ${PROJECT_SOURCE_DIR}/apps/validate.cpp
                  ${PROJECT_SOURCE_DIR}/apps/lab_case.cpp ${PROJECT_SOURCE_DIR}/tests/support/exit_code_stub.cpp
                  LIBS trench_apps_trench trench_lab trench_validation)
endif()

# The calibration report's PNGs (apps/calibration_pictures.cpp) on a closed-form pipeline run.
trench_add_test(calibration_pictures_tests SOURCES test_calibration_pictures.cpp ${PROJECT_SOURCE_DIR}/apps/calibrate.cpp ${PROJECT_SOURCE_DIR}/apps/calibrate_screen.cpp
                ${PROJECT_SOURCE_DIR}/apps/calibration_pictures.cpp ${PROJECT_SOURCE_DIR}/apps/lab_case.cpp
                LIBS trench_lab trench_apps_core trench_calibration trench_viz LABELS viz calibration)
