bodyskin_add_test(test_io
  SOURCES
    alloc_tracker.cpp
    ply_reader_test.cpp
    pcd_reader_test.cpp
    text_reader_test.cpp
    obj_stl_reader_test.cpp
    detect_format_test.cpp
    mesh_reader_test.cpp
    ply_writer_test.cpp
  LIBS bodyskin_io)
# The allocation counter replaces the global operator new and delete: a unit of its own.
set_source_files_properties(alloc_tracker.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
# pcd_reader_test writes binary_compressed files with liblzf (src/io finds it) and reads two
# files PCL wrote from tests/data/pcd.
target_include_directories(test_io PRIVATE ${LZF_INCLUDE_DIR})
target_link_libraries(test_io PRIVATE ${LZF_LIBRARY})
target_compile_definitions(test_io PRIVATE BODYSKIN_PCD_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data/pcd")
