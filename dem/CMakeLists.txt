add_library(trench_dem STATIC
  material.cpp
  particles.cpp
  walls.cpp
  neighbor.cpp
  timestep.cpp
  simulation.cpp
  terms/damping_tsuji.cpp
  checkpoint.cpp
  terms/registry.cpp)
target_include_directories(trench_dem PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(trench_dem PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX)
