trench_add_test(test_diagnosis
  SOURCES
    test_recording.cpp
    test_residuals.cpp
    test_effects.cpp
    test_diagnose.cpp
  LIBS trench_diagnosis
  LABELS diagnosis)

