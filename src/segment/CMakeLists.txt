# segment_body (segment.cpp) runs the steps of segment_steps.h, a private header shared
# by these files and tests/segment only.
add_library(bodyskin_segment STATIC
  segment.cpp
  slices.cpp
  clusters.cpp
  merge_tree.cpp
  limbs.cpp
  refine.cpp
  held_out.cpp
  landmarks.cpp
  labels.cpp
)
target_link_libraries(bodyskin_segment PUBLIC bodyskin_core PRIVATE bodyskin_warnings)
