# liblzf (Debian's liblzf-dev: <liblzf/lzf.h>, -llzf) decompresses PCD's binary_compressed.
find_path(LZF_INCLUDE_DIR lzf.h PATH_SUFFIXES liblzf REQUIRED)
find_library(LZF_LIBRARY lzf REQUIRED)

add_library(bodyskin_io STATIC
  byte_source.cpp
  detect_format.cpp
  ply_reader.cpp
  ply_writer.cpp
  text_reader.cpp
  obj_reader.cpp
  stl_reader.cpp
  pcd_reader.cpp
  mesh_reader.cpp
)
target_include_directories(bodyskin_io PRIVATE ${LZF_INCLUDE_DIR})
target_link_libraries(bodyskin_io PUBLIC bodyskin_core PRIVATE bodyskin_warnings ${LZF_LIBRARY})
