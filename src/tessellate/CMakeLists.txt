add_library(bodyskin_tessellate STATIC
  tessellate.cpp
)
# The side / link / normal tolerances it shares with measure and the B-rep builder
# (side_is_degenerate, check_link, kNormalSteps) are core's (core/patch_surface.h).
target_link_libraries(bodyskin_tessellate PUBLIC bodyskin_core PRIVATE bodyskin_warnings)
