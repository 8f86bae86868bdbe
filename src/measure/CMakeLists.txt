add_library(bodyskin_measure STATIC
  coverage.cpp
  measure.cpp
)
target_link_libraries(bodyskin_measure PUBLIC bodyskin_core PRIVATE bodyskin_warnings)
