"""Registers the workbench's commands (imported by Workbench.Initialize)."""

import FreeCADGui as Gui

from .cmd_export import ExportCommand
from .cmd_import import ImportScanCommand
from .cmd_measure import MeasureCommand
from .cmd_points import FromPointsCommand

COMMANDS = {
    "BodySkin_ImportScan": ImportScanCommand,
    "BodySkin_FromPoints": FromPointsCommand,
    "BodySkin_Measure": MeasureCommand,
    "BodySkin_Export": ExportCommand,
}
NAMES = tuple(COMMANDS)


def register():
    for name, cls in COMMANDS.items():
        if name not in Gui.listCommands():
            Gui.addCommand(name, cls())
