<?xml version="1.0" encoding="UTF-8" standalone="no" ?>
<package format="1" xmlns="https://wiki.freecad.org/Package_Metadata">
  <name>BodySkin</name>
  <description>Turns a whole-body 3D scan into a watertight solid of bicubic B-spline
    patches with the bodyskin converter, grouped by body segment and measured (area,
    volume, per segment and for selected faces), and exports it for manufacturing.</description>
  <version>0.2.0</version>
  <date>2026-12-14</date>
  <!-- The Addon Manager reads this file (the repository is the add-on; the workbench is
       in freecad_plugin/); freecad_plugin/package.xml is the same for a linked or CMake
       install of that folder alone (tests/test_package.py keeps the two equal).
       The project has not chosen a licence or a public address yet: fill these in then. -->
  <maintainer email="">bodyskin project</maintainer>
  <license>UNDECIDED</license>
  <icon>freecad_plugin/icons/BodySkin.svg</icon>
  <content>
    <workbench>
      <classname>BodySkinWorkbench</classname>
      <subdirectory>freecad_plugin</subdirectory>
      <icon>freecad_plugin/icons/BodySkin.svg</icon>
      <freecadmin>0.20.0</freecadmin>
      <pythonmin>3.8</pythonmin>
      <tag>scan</tag>
      <tag>reverse engineering</tag>
      <tag>medical</tag>
      <tag>B-spline</tag>
      <depend>Part</depend>
      <depend>Points</depend>
      <depend>Mesh</depend>
    </workbench>
  </content>
</package>
