add_library(bodyskin_segment STATIC
  segment.cpp
)
target_link_libraries(bodyskin_segment PUBLIC bodyskin_core PRIVATE bodyskin_warnings)
