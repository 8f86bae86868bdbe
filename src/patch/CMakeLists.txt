add_library(bodyskin_patch STATIC
  hermite_patches.cpp
)
target_link_libraries(bodyskin_patch PUBLIC bodyskin_core PRIVATE bodyskin_warnings)
