# runs: what every run of the command shares. Run folders written atomically (run_output), DEM runs
# as child processes of this executable (child_runs), the run cache that `calibrate` and
# `validate` share (run_cache), the progress lines (progress), the size of a run before it starts
# (run_estimate), the resolved set-up as JSON (summary) and an interaction's parameters as JSON from
# the terms' registry (interaction_json). The last three read dem/ (DESIGN.md §2, §6).
add_library(trench_runs STATIC run_output.cpp child_runs.cpp run_cache.cpp progress.cpp run_estimate.cpp summary.cpp
  interaction_json.cpp)
target_include_directories(trench_runs PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(trench_runs PUBLIC trench_dem nlohmann_json::nlohmann_json)
target_compile_definitions(trench_runs PUBLIC TRENCH_VERSION="${PROJECT_VERSION}")   # the cache keys and every result name it
