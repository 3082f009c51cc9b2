# validation: analytical cross-checks of the simulated draft (universal earthmoving equation,
# McKyes / McKyes & Ali). No DEM, no dependencies (DESIGN.md §2).
add_library(trench_validation STATIC
  earthmoving.cpp)
target_include_directories(trench_validation PUBLIC ${PROJECT_SOURCE_DIR})

# `validate` (issue #6): the plan and the derived case texts (plan.cpp), validation.json
# (assemble.cpp), REPORT.md (report.cpp) and the run list through the shared run cache
# (run_validation.cpp). A library of its own: it reads cases (case_io/) and runs the DEM as child
# processes (runs/), which the earthmoving equation above does not need.
add_library(trench_validation_pipeline STATIC plan.cpp assemble.cpp report.cpp run_validation.cpp)
target_include_directories(trench_validation_pipeline PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(trench_validation_pipeline PUBLIC trench_validation trench_case_io trench_runs trench_dem
  nlohmann_json::nlohmann_json)
