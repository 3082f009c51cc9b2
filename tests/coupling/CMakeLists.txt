# One executable for coupling/: every TEST_CASE name starts with coupling_.
trench_add_test(coupling_tests
  SOURCES test_rigid_world.cpp test_coupler.cpp test_measurements.cpp
  LIBS trench_coupling
  LABELS coupling)
