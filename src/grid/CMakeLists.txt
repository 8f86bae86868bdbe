add_library(bodyskin_grid STATIC
  body_fields.cpp
  cylinder_field.cpp
)
target_link_libraries(bodyskin_grid PUBLIC bodyskin_core PRIVATE bodyskin_warnings)
