# Tests of the subcommands (apps/): the trench run end to end, its resume and file-system safety,
# and the pictures. They link the commands' library (trench_apps) without main.cpp.

# `calibrate` under mpirun gives what it gives on one machine: a tiny real calibration (9 + 1
# DEM runs of a few seconds) twice. Only where the command is built with MPI and mpirun exists.
find_program(TRENCH_MPIRUN mpirun)
if(TARGET trench-simulation AND TRENCH_WITH_MPI AND MPI_CXX_FOUND AND TRENCH_MPIRUN)
  add_test(NAME calibrate_mpi_matches_one_machine
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_calibrate_mpi.sh $<TARGET_FILE:trench-simulation>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/calibrate_mpi_work)
  set_tests_properties(calibrate_mpi_matches_one_machine PROPERTIES LABELS "calibration;mpi" TIMEOUT 900)
endif()

if(NOT TARGET trench_apps)
  return()
endif()
# The trench run end to end (issue #4): a short trench in the default suite, and the embedded
# default case (the README's main job, a few minutes) under the `slow` label.
set(STUB ${PROJECT_SOURCE_DIR}/tests/support/exit_code_stub.cpp)
trench_add_test(trench_e2e_tests SOURCES test_trench_e2e.cpp ${STUB} LIBS trench_apps)
trench_add_test(trench_validation_tests SOURCES test_trench_e2e.cpp ${STUB} LIBS trench_apps LABELS slow)
target_compile_definitions(trench_validation_tests PRIVATE TRENCH_VALIDATION=1)
# a resumed trench run is byte-identical to an uninterrupted one (issue #23), and the run's
# size estimate and file-system refusals
# (OMP_WAIT_POLICY=PASSIVE: the 2-thread runs force the threaded paths on a bin of 4,000
# particles; spinning threads on a busy 2-core machine made them 3x slower)
trench_add_test(trench_resume_tests SOURCES test_trench_resume.cpp ${STUB} LIBS trench_apps ENVIRONMENT OMP_WAIT_POLICY=PASSIVE)
target_compile_definitions(trench_resume_tests PRIVATE TRENCH_CLI="$<TARGET_FILE:trench-simulation>")
add_dependencies(trench_resume_tests trench-simulation)
trench_add_test(run_safety_tests SOURCES test_run_safety.cpp ${STUB} LIBS trench_apps)
# the diagnosis pictures (issue #7, apps/diagnose_pictures.cpp) on a synthetic diagnosis
trench_add_test(diagnose_pictures_tests SOURCES test_diagnose_pictures.cpp ${STUB} LIBS trench_apps LABELS viz)
# The calibration report's PNGs (apps/calibration_pictures.cpp) on a closed-form pipeline run.
trench_add_test(calibration_pictures_tests SOURCES test_calibration_pictures.cpp ${STUB} LIBS trench_apps LABELS viz calibration)
