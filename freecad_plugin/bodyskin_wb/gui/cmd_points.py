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
                           "bodyskin: its points are written to a scan file in FreeCAD's "
                           "cache folder, kept for Export"}

    def IsActive(self):
        return _selected_points() is not None

    def Activated(self):
        import os
        import tempfile
        import FreeCAD as App
        from .. import body
        from . import importing, job, options_dialog
        pts = _selected_points()
        chosen = options_dialog.ask(f"Reconstruct {pts.Label}", with_scan=False)
        if chosen is None:
            return
        _, options = chosen
        # Kept after the import: the body's SourceScan, which Export reconstructs again.
        cache = os.path.join(App.getUserCachePath(), "BodySkin")
        os.makedirs(cache, exist_ok=True)
        folder = tempfile.mkdtemp(prefix="points-", dir=cache)
        try:
            scan = body.write_points_scan(pts, folder)
        except (OSError, ValueError) as e:
            job.show_error(f"error: writing the points of {pts.Label}: {e}")
            return
        importing.import_interactive(scan, options, doc=pts.Document, label=pts.Label + " body")
