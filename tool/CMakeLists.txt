# tool: mesh loading and validation (assimp), AABB-tree proximity queries (CGAL), the
# parametric shovels (ridger, flat winged share). CGAL headers appear only in contact_finder.cpp.
add_library(trench_tool STATIC
  mesh.cpp
  mesh_syntax.cpp
  contact_finder.cpp
  ridger.cpp
  shovel.cpp
  tool_contact.cpp
  tool_contact_state.cpp)
target_include_directories(trench_tool PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(trench_tool PUBLIC trench_dem Eigen3::Eigen PRIVATE assimp::assimp CGAL::CGAL)

# The shovel mesh generator lives with the meshes it writes (meshes/README.md).
add_executable(gen-shovel ${PROJECT_SOURCE_DIR}/meshes/gen_shovel.cpp)
target_link_libraries(gen-shovel PRIVATE trench_tool CLI11::CLI11)
