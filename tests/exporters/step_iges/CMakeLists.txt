# STEP and IGES exporters: round trips through OpenCASCADE's readers.
bodyskin_add_test(test_step_iges SOURCES step_iges_test.cpp
  LIBS bodyskin_step_iges bodyskin_occt bodyskin_reconstruct bodyskin_io)
target_include_directories(test_step_iges PRIVATE ${PROJECT_SOURCE_DIR}/tests)
