# The peer benchmark workloads W1/W2 (bench/workload/workload.hpp) behind `trench-simulation bench`.
add_library(trench_bench STATIC workload.cpp)
target_include_directories(trench_bench PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(trench_bench PUBLIC trench_dem)
