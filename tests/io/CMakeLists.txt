bodyskin_add_test(test_io SOURCES ply_reader_test.cpp LIBS bodyskin_io)
