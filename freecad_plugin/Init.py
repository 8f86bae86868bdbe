# bodyskin workbench: runs in freecadcmd and the GUI. Nothing heavy is imported here.
import os
import sys

import FreeCAD

import bodyskin_wb

# The headless tests (freecad_plugin/tests/TestBodySkin.py) for FreeCAD's Test framework:
# `freecadcmd -t TestBodySkin` or the Test workbench.
_tests = os.path.join(os.path.dirname(os.path.dirname(bodyskin_wb.__file__)), "tests")
if os.path.isdir(_tests) and _tests not in sys.path:
    sys.path.append(_tests)
    FreeCAD.__unit_test__ += ["TestBodySkin"]
