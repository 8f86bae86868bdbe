"""BodySkin_FromPoints: reconstruct a Points object of the document."""

from . import icon


def _selected_points():
    import FreeCADGui as Gui
    from .. import body
    sel = [o for o in Gui.Selection.getSelection() if body.is_points(o)]
    return sel[0] if len(sel) == 1 else None


class FromPointsCommand:
    def GetResources(self):
        return {"Pixmap": icon("BodySkin_Points.svg"),
                "MenuText": "Reconstruct from Points",
                "ToolTip": "Reconstruct the selected Points object (Points workbench) with "
                           "bodyskin: its points (mm, Z up) go to a temporary scan file; "
                           "the body links to the Points object, which Export reads again"}

    def IsActive(self):
        return _selected_points() is not None

    def Activated(self):
        from . import importing, options_dialog
        pts = _selected_points()
        chosen = options_dialog.ask(f"Reconstruct {pts.Label}", with_scan=False,
                                    fixed_axes=True)
        if chosen is None:
            return
        importing.import_interactive(None, chosen[1], doc=pts.Document,
                                     label=pts.Label + " body", points=pts)
