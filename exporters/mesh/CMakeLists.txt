# STL and OBJ writers of the tessellated surface (no third-party library).
add_library(bodyskin_mesh_export STATIC
  stl_writer.cpp
  obj_writer.cpp
)
target_include_directories(bodyskin_mesh_export PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(bodyskin_mesh_export
  PUBLIC bodyskin_core bodyskin_tessellate
  PRIVATE bodyskin_warnings)
