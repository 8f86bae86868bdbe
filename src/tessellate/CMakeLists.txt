add_library(bodyskin_tessellate STATIC
  tessellate.cpp
)
# bodyskin_measure: the shared side / link / normal tolerances (side_is_degenerate,
# check_link, kNormalSteps), so both stages agree on what is collapsed and shared.
target_link_libraries(bodyskin_tessellate PUBLIC bodyskin_core PRIVATE bodyskin_measure bodyskin_warnings)
