add_library(trench_dem STATIC
  material.cpp
  particles.cpp
  walls.cpp
  neighbor.cpp
  timestep.cpp
  history.cpp
  simulation.cpp
  simulation_rebuild.cpp
  simulation_forces.cpp
  simulation_state.cpp
  checkpoint.cpp
  random.cpp
  terms/damping_tsuji.cpp
  bonds.cpp
  soil_bin.cpp
  soil_bin_spec.cpp
  soil_bin_measure.cpp
  soil_bin_file.cpp
  terms/registry.cpp)
target_include_directories(trench_dem PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(trench_dem PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX)
# The contact kernels call sqrt on every contact; without errno the compiler emits the bare
# instruction (no error branch), which the benchmark measured as worth a few per cent. Nothing in
# the project reads errno after a math call.
target_compile_options(trench_dem PRIVATE -fno-math-errno)
