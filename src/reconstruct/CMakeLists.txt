add_library(bodyskin_reconstruct STATIC
  reconstruct.cpp
  plausibility.cpp
)
target_link_libraries(bodyskin_reconstruct PUBLIC bodyskin_clean bodyskin_segment bodyskin_join bodyskin_patch bodyskin_measure bodyskin_core PRIVATE bodyskin_warnings)
