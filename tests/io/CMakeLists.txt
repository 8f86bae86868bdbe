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
# The allocation counter replaces the global operator new and delete: a unit of its own.
set_source_files_properties(alloc_tracker.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
