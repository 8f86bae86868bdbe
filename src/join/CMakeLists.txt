add_library(bodyskin_join STATIC
  body_mesh.cpp
)
target_link_libraries(bodyskin_join PUBLIC bodyskin_grid bodyskin_core PRIVATE bodyskin_warnings)
target_include_directories(bodyskin_join PUBLIC ${PROJECT_SOURCE_DIR}/src)
