trench_add_test(test_diagnosis
  SOURCES
    test_recording.cpp
    test_bad_recordings.cpp
    test_residuals.cpp
    test_effects.cpp
    test_diagnose.cpp
    test_scalars.cpp
    test_candidates.cpp
    test_systematic.cpp
  LIBS trench_diagnosis
  LABELS diagnosis)

# [[effects]] in trench cases and `synthesize` end to end (a tiny trench run, no pictures): they
# need the run command's library, which is built with VTK only.
if(TARGET trench_apps AND TARGET trench_viz)
  trench_add_test(test_diagnosis_synthesize
    SOURCES test_synthesize.cpp ${PROJECT_SOURCE_DIR}/tests/support/exit_code_stub.cpp
    LIBS trench_apps trench_viz trench_diagnosis
    LABELS diagnosis)
  # the proof on concealed recordings (cases/concealed/): one no-effect recording at CI scale,
  # all of them under the `slow` label
  trench_add_test(test_diagnosis_concealed
    SOURCES test_concealed.cpp ${PROJECT_SOURCE_DIR}/tests/support/exit_code_stub.cpp
    LIBS trench_apps trench_viz trench_diagnosis
    LABELS diagnosis)
  trench_add_test(test_diagnosis_concealed_validation
    SOURCES test_concealed.cpp ${PROJECT_SOURCE_DIR}/tests/support/exit_code_stub.cpp
    LIBS trench_apps trench_viz trench_diagnosis
    LABELS slow)
  target_compile_definitions(test_diagnosis_concealed_validation PRIVATE TRENCH_VALIDATION=1)
endif()
