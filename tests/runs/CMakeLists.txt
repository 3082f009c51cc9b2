# The run cache and the child-run runner (runs/) that calibrate and validate share (issue #23:
# an interrupted run is neither reused nor reported, and is recomputed).
trench_add_test(runs_tests SOURCES test_run_cache.cpp test_interrupted_runs.cpp test_interaction_json.cpp LIBS trench_runs trench_calibration_pipeline
                trench_validation_pipeline)
