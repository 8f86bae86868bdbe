add_library(bodyskin_io STATIC
  byte_source.cpp
  detect_format.cpp
  ply_reader.cpp
  ply_writer.cpp
  text_reader.cpp
  obj_reader.cpp
  stl_reader.cpp
  mesh_reader.cpp
)
target_link_libraries(bodyskin_io PUBLIC bodyskin_core PRIVATE bodyskin_warnings)
