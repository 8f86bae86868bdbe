# The FreeCAD workbench: `cmake --install BUILD --component freecad` copies it into
# PREFIX/share/freecad/Mod/BodySkin (FreeCAD's system Mod folder when PREFIX is /usr);
# the targets freecad_link / freecad_unlink link it into the user's Mod folder instead.
include(GNUInstallDirs)
find_package(Python3 COMPONENTS Interpreter)

install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/
        DESTINATION ${CMAKE_INSTALL_DATADIR}/freecad/Mod/BodySkin
        COMPONENT freecad
        PATTERN "tests" EXCLUDE
        PATTERN "__pycache__" EXCLUDE
        PATTERN "CMakeLists.txt" EXCLUDE
        PATTERN "install.py" EXCLUDE)

if(Python3_Interpreter_FOUND)
  add_custom_target(freecad_link
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/install.py
    COMMENT "Linking the BodySkin workbench into FreeCAD's user Mod folder" VERBATIM)
  add_custom_target(freecad_unlink
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/install.py --uninstall
    COMMENT "Removing the BodySkin workbench link" VERBATIM)
endif()
