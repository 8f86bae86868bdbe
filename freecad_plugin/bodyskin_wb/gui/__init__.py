"""FreeCAD GUI of the workbench: one module per command, dialogs, task panels."""
import os

ICONS = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__)))), "icons")


def icon(name: str) -> str:
    return os.path.join(ICONS, name)
