add_library(bodyskin_sample STATIC
  surface_sample.cpp
)
target_link_libraries(bodyskin_sample PUBLIC bodyskin_core PRIVATE bodyskin_warnings)
