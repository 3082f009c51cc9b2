# The peer benchmark workloads (bench/workload/): set-up, lattice, the LAMMPS data reader, a tiny timed run.
trench_add_test(bench_tests SOURCES test_workload.cpp LIBS trench_bench LABELS bench)
