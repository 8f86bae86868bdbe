bodyskin_add_test(test_cli SOURCES cli_test.cpp LIBS bodyskin_io bodyskin_core)
