# The calibration pipeline (issue #5 §3) with a closed-form response in place of the DEM, and its
# plan errors; the lab runs through the shared cache.
trench_add_test(calibrate_tests SOURCES test_calibrate.cpp test_calibrate_stages.cpp test_calibrate_plan.cpp test_calibration_report.cpp
                test_lab_runs.cpp test_calibrate_envelope.cpp test_bad_calibration_plans.cpp LIBS trench_calibration_pipeline
                trench_validation_pipeline LABELS calibration)
