bodyskin_add_test(test_core SOURCES axes_test.cpp atomic_file_test.cpp child_job_test.cpp json_text_test.cpp
  temp_registry_test.cpp tri_mesh_test.cpp closest_point_test.cpp disjoint_set_test.cpp LIBS bodyskin_core nlohmann_json::nlohmann_json)
