# Virtual lab tests (issue #5 §1): fits, size and speed guards, tiny AoR, shear and tension runs, the tension closed form, case errors.
trench_add_test(lab_tests SOURCES test_lab_fit.cpp test_lab_runs.cpp test_bad_lab_cases.cpp test_lab_tension.cpp
                LIBS trench_lab trench_apps_core LABELS lab)
