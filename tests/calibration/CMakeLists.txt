trench_add_test(calibration_tests
  SOURCES
    printed.hpp
    quadratic_model.hpp
    test_coding_terms.cpp
    test_csv.cpp
    test_designs.cpp
    test_regression.cpp
    test_inverse.cpp
    test_envelope_solve.cpp
    test_refinement.cpp
    test_direct_search.cpp
    test_paper.cpp
    test_doe_report.cpp
  LIBS trench_calibration
  LABELS calibration)

# register_doe driven in-process through CLI11 (no executable, no subprocess).
trench_add_test(calibration_cmd_doe
  SOURCES test_cmd_doe.cpp
  LIBS trench_apps_core
  LABELS calibration)

add_subdirectory(pipeline)
