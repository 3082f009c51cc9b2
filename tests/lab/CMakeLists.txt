# Virtual lab tests (issue #5 §1): fits, size and speed guards, tiny AoR and shear runs, case errors.
trench_add_test(lab_tests SOURCES test_lab_fit.cpp test_lab_runs.cpp test_bad_lab_cases.cpp
                LIBS trench_lab trench_apps_core LABELS lab)
