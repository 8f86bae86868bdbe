"""bodyskin FreeCAD workbench.

Layers (STYLE.md, guideline 9):
  cli.py, report.py, scanfile.py   plain Python: command line, process, report; no FreeCAD
  prefs.py, body.py                FreeCAD App (headless): preferences, document objects
  gui/                             FreeCAD Gui: commands, dialogs, task panels
"""

# The six segment names of the report (DESIGN.md, "Report JSON").
SEGMENTS = ("head", "torso", "left_arm", "right_arm", "left_leg", "right_leg")
