add_library(bodyskin_measure STATIC
  coverage.cpp
  measure.cpp
)
target_link_libraries(bodyskin_measure PUBLIC bodyskin_core PRIVATE bodyskin_warnings)

# The crossings check (crossings.h): CGAL (Debian's libcgal-dev, header-only, with GMP) in one
# translation unit of its own (cgal_self_intersections.cpp), outside the unity build.
find_package(CGAL CONFIG REQUIRED)
add_library(bodyskin_crossings STATIC crossings.cpp cgal_self_intersections.cpp)
if(BODYSKIN_SANITIZED)
  # Third-party code, not instrumented (as OCCT and FreeCAD are not): CGAL's box intersection
  # and triangle tests instrumented took 4 of an instrumented reconstruction's 10 s. The file
  # holds only the call into CGAL; the code around it (crossings.cpp) stays instrumented.
  set_source_files_properties(cgal_self_intersections.cpp PROPERTIES
    COMPILE_OPTIONS "-fno-sanitize=address,undefined,fuzzer-no-link;-O2")
endif()
set_target_properties(bodyskin_crossings PROPERTIES UNITY_BUILD OFF)
target_include_directories(bodyskin_crossings PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(bodyskin_crossings PUBLIC bodyskin_core PRIVATE bodyskin_tessellate CGAL::CGAL bodyskin_warnings)
