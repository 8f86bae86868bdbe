add_library(bodyskin_clean STATIC
  cell_grid.cpp
  clean.cpp
  intensity.cpp
  proximity.cpp
  spatial.cpp
)
target_link_libraries(bodyskin_clean PUBLIC bodyskin_core PRIVATE bodyskin_warnings)
