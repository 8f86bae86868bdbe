# STEP and IGES exporters: round trips through OpenCASCADE's readers, and the same files
# imported by FreeCAD (freecadcmd, installed by tools/install-deps.sh).
bodyskin_add_test(test_step_iges SOURCES step_iges_test.cpp
  LIBS bodyskin_step_iges bodyskin_occt bodyskin_reconstruct bodyskin_io COST 20)
target_include_directories(test_step_iges PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/tests/patch)

# FreeCAD is not instrumented: the sanitizer suite leaves these out (tools/run-sanitizers.sh),
# so its build does not compile them.
if(BODYSKIN_SANITIZED)
  return()
endif()
find_program(BODYSKIN_FREECADCMD freecadcmd)
bodyskin_add_test(test_step_iges_freecad SOURCES freecad_import_test.cpp
  LIBS bodyskin_step_iges bodyskin_occt bodyskin_reconstruct bodyskin_io nlohmann_json::nlohmann_json
  COST 15)
target_include_directories(test_step_iges_freecad PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(test_step_iges_freecad PRIVATE
  BODYSKIN_FREECADCMD="${BODYSKIN_FREECADCMD}"
  BODYSKIN_FREECAD_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/freecad_import_check.py")
