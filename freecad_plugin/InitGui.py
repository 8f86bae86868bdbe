# bodyskin workbench, GUI part. InitGui.py is exec()'d: names defined here are not visible
# inside the methods below, so they import what they need themselves (lazily: the
# commands load when the workbench is first activated).
import FreeCADGui


class BodySkinWorkbench(FreeCADGui.Workbench):
    MenuText = "BodySkin"
    ToolTip = "Whole-body 3D scans to watertight bicubic B-spline surfaces, measured"

    def __init__(self):
        import os
        import bodyskin_wb
        self.__class__.Icon = os.path.join(os.path.dirname(os.path.dirname(
            bodyskin_wb.__file__)), "icons", "BodySkin.svg")

    def Initialize(self):
        from bodyskin_wb.gui import commands
        commands.register()
        self.appendToolbar("BodySkin", list(commands.NAMES))
        self.appendMenu("BodySkin", list(commands.NAMES))

    def GetClassName(self):
        return "Gui::PythonWorkbench"


FreeCADGui.addWorkbench(BodySkinWorkbench())


def _add_preferences():
    from bodyskin_wb.gui.prefs_page import BodySkinPreferencePage
    FreeCADGui.addPreferencePage(BodySkinPreferencePage, "BodySkin")


_add_preferences()
