# STEP and IGES writers (OpenCASCADE 7.6). OCCT stays private: step_iges.h has no OCCT
# type. brep.h (the B-rep builder) has; its users (tests, bench) link bodyskin_occt too.
find_package(OpenCASCADE REQUIRED)
add_library(bodyskin_occt INTERFACE)
target_include_directories(bodyskin_occt SYSTEM INTERFACE ${OpenCASCADE_INCLUDE_DIR})
target_link_libraries(bodyskin_occt INTERFACE
  TKernel TKMath TKG2d TKG3d TKGeomBase TKBRep TKGeomAlgo TKTopAlgo TKShHealing
  TKBO TKXSBase TKSTEPBase TKSTEPAttr TKSTEP209 TKSTEP TKIGES
  TKCDF TKLCAF TKCAF TKXCAF TKXDESTEP)

add_library(bodyskin_step_iges STATIC
  brep.cpp
  step_iges.cpp
)
target_include_directories(bodyskin_step_iges PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(bodyskin_step_iges
  PUBLIC bodyskin_core bodyskin_measure
  PRIVATE bodyskin_occt bodyskin_warnings)
