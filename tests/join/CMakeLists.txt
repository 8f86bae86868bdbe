bodyskin_add_test(test_join SOURCES body_mesh_test.cpp LIBS bodyskin_join)
