# The case readers (case_io/): scene and soil-bin cases, and the fuzzers' regression inputs.
trench_add_test(case_io_tests SOURCES test_scene_case.cpp test_soil_bin_case.cpp test_interaction_reader.cpp test_fuzz_regressions.cpp LIBS trench_case_io trench_runs)
