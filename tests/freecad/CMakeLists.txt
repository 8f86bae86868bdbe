# The FreeCAD workbench's three test levels (freecad_plugin/tests). Each gets the built
# CLI in BODYSKIN_CLI and a scratch HOME (FreeCAD writes its config there).
set(BODYSKIN_PLUGIN_DIR ${PROJECT_SOURCE_DIR}/freecad_plugin)
set(BODYSKIN_FC_HOME ${CMAKE_CURRENT_BINARY_DIR}/home)
file(MAKE_DIRECTORY ${BODYSKIN_FC_HOME})

# Debian's python (FreeCAD's own is the same 3.11): the plugin code runs on it.
find_program(BODYSKIN_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(BODYSKIN_FREECADCMD freecadcmd)
find_program(BODYSKIN_FREECAD freecad)
find_program(BODYSKIN_XVFB_RUN xvfb-run)

set(env "BODYSKIN_CLI=$<TARGET_FILE:bodyskin>" "HOME=${BODYSKIN_FC_HOME}")

if(BODYSKIN_SYSTEM_PYTHON)
  # Plain Python: CLI runner and report parser, no FreeCAD.
  add_test(NAME freecad_plugin_unit
           COMMAND ${BODYSKIN_SYSTEM_PYTHON} -m unittest discover -v
                   -s ${BODYSKIN_PLUGIN_DIR}/tests -p "test_*.py")
  set_tests_properties(freecad_plugin_unit PROPERTIES ENVIRONMENT "${env}" TIMEOUT 120)
else()
  # Not a skip: the tests are part of the suite, so their absence fails it, saying why.
  add_test(NAME freecad_plugin_unit
           COMMAND sh -c "echo 'freecad_plugin_unit: /usr/bin/python3 not found' >&2; exit 1")
endif()

if(BODYSKIN_FREECADCMD)
  # Headless: the import on the sample (50 mm and default patches), bad scans.
  # `-t` must come first (FREECAD.md).
  add_test(NAME freecad_plugin_headless
           COMMAND ${BODYSKIN_FREECADCMD} -t TestBodySkin -M ${BODYSKIN_PLUGIN_DIR})
  set_tests_properties(freecad_plugin_headless PROPERTIES ENVIRONMENT "${env}" TIMEOUT 600 COST 45)
else()
  add_test(NAME freecad_plugin_headless
           COMMAND sh -c "echo 'freecad_plugin_headless: freecadcmd not found; tools/install-deps.sh installs it' >&2; exit 1")
endif()

if(BODYSKIN_FREECAD AND BODYSKIN_XVFB_RUN AND BODYSKIN_SYSTEM_PYTHON)
  # GUI under Xvfb: workbench, commands, import with progress, Measure, screenshot.
  add_test(NAME freecad_plugin_gui
           COMMAND ${BODYSKIN_SYSTEM_PYTHON} ${BODYSKIN_PLUGIN_DIR}/tests/run_gui_test.py
                   --patch-size 50
                   --screenshot ${CMAKE_CURRENT_BINARY_DIR}/freecad_body.png)
  # Its own TMPDIR: the test checks that a cancelled import leaves no bodyskin-* folder in
  # the temporary directory, and the headless tests, run beside it by ctest -j, make theirs
  # in /tmp (a false failure seen on a clean clone).
  set(gui_tmp ${CMAKE_CURRENT_BINARY_DIR}/tmp-gui)
  file(MAKE_DIRECTORY ${gui_tmp})
  set_tests_properties(freecad_plugin_gui PROPERTIES ENVIRONMENT "${env};TMPDIR=${gui_tmp}" TIMEOUT 600 COST 20)
else()
  add_test(NAME freecad_plugin_gui
           COMMAND sh -c "echo 'freecad_plugin_gui: freecad, xvfb-run or /usr/bin/python3 not found; tools/install-deps.sh installs them' >&2; exit 1")
endif()
