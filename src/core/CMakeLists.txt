add_library(bodyskin_core STATIC
  atomic_file.cpp
  child_job.cpp
  json_text.cpp
  temp_registry.cpp
  axes.cpp
  closest_point.cpp
  patch_surface.cpp
  quad_mesh.cpp
  source_date.cpp
  tri_mesh.cpp
)
target_include_directories(bodyskin_core PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(bodyskin_core PUBLIC Eigen3::Eigen PRIVATE bodyskin_warnings)
