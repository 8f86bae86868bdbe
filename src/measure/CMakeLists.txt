add_library(bodyskin_measure STATIC
  coverage.cpp
  measure.cpp
)
target_link_libraries(bodyskin_measure PUBLIC bodyskin_core PRIVATE bodyskin_warnings)

# The crossings check (crossings.h): CGAL (Debian's libcgal-dev, header-only, with GMP) in one
# translation unit of its own, outside the unity build.
find_package(CGAL CONFIG REQUIRED)
add_library(bodyskin_crossings STATIC crossings.cpp)
set_target_properties(bodyskin_crossings PROPERTIES UNITY_BUILD OFF)
target_include_directories(bodyskin_crossings PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(bodyskin_crossings PUBLIC bodyskin_core PRIVATE bodyskin_tessellate CGAL::CGAL bodyskin_warnings)
