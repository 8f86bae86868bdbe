# STL / OBJ writers, read back with the project's own mesh reader; the adaptive
# tessellation of the sample body.
bodyskin_add_test(test_mesh_export SOURCES mesh_export_test.cpp
  LIBS bodyskin_mesh_export bodyskin_tessellate bodyskin_measure bodyskin_reconstruct bodyskin_io)
target_include_directories(test_mesh_export PRIVATE ${PROJECT_SOURCE_DIR}/tests/measure)
