# The trench job (coupling/job/trench_job.hpp): a trench case to its run folder, for `run`,
# `synthesize` and `diagnose`; and the diagnosis driven by it (diagnose_job.hpp). A library of its own beside trench_coupling: it reads the case
# (case_io/) and applies the diagnosis' effects, both of which depend on coupling/. No VTK: the
# pictures are injected.
add_library(trench_trench_job STATIC trench_job.cpp diagnose_job.cpp synthesize_job.cpp)
target_include_directories(trench_trench_job PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(trench_trench_job PUBLIC trench_coupling trench_case_io trench_diagnosis trench_runs trench_tool trench_dem
  nlohmann_json::nlohmann_json)
