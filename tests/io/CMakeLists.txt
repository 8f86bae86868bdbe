bodyskin_add_test(test_io
  SOURCES
    alloc_tracker.cpp
    ply_reader_test.cpp
    text_reader_test.cpp
    obj_stl_reader_test.cpp
    detect_format_test.cpp
    mesh_reader_test.cpp
    ply_writer_test.cpp
  LIBS bodyskin_io)
