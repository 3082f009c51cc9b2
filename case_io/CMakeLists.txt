# case_io: the strict TOML case readers (scene, soil bin, lab, trench) and the guard that keeps
# from toml++ what it cannot read safely (toml_guard.hpp, header-only: diagnosis/recording.cpp
# includes it too). Every error names the file, line and key (DESIGN.md §2, §7).
# toml++ is used header-only from /usr/include (Debian's tomlplusplus::tomlplusplus target would
# switch to the compiled library instead).
add_library(trench_case_io STATIC case_reader.cpp interaction_reader.cpp scene_case.cpp soil_bin_case.cpp lab_case.cpp trench_case.cpp)
target_include_directories(trench_case_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(trench_case_io PUBLIC trench_dem trench_lab trench_coupling trench_diagnosis trench_runs nlohmann_json::nlohmann_json)
