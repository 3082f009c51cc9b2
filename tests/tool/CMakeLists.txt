# One executable for tool/: every TEST_CASE name starts with tool_ (ctest -R '^tool_').
trench_add_test(tool_tests
  SOURCES test_mesh.cpp test_bad_meshes.cpp test_contact.cpp test_ridger.cpp test_shovel.cpp test_tool_contact.cpp
  LIBS trench_tool
  LABELS tool)
