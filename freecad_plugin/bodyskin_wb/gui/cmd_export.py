"""BodySkin_Export: the selected body, or its selected faces or segments, through the
CLI (STEP, IGES, STL, GLB, glTF, OBJ)."""

from . import icon

FILTER = ("STEP (*.step *.stp);;IGES (*.iges *.igs);;STL (*.stl);;"
          "glTF binary, Draco (*.glb);;glTF (*.gltf);;OBJ (*.obj)")


def selection_target():
    """(body, None) for a whole body, (body, [face indices of the body]) for its faces or
    segment objects, or None (nothing of a body selected, or parts of two bodies)."""
    import FreeCADGui as Gui
    from .. import body
    return body.export_target([(s.Object, list(s.SubElementNames))
                               for s in Gui.Selection.getSelectionEx()])


class ExportCommand:
    def GetResources(self):
        return {"Pixmap": icon("BodySkin_Export.svg"),
                "MenuText": "Export for manufacturing...",
                "ToolTip": "Write the selected body, or its selected faces or segments, as "
                           "STEP, IGES, STL, GLB, glTF or OBJ through bodyskin (the scan "
                           "reconstructed again with the same options, placed where the "
                           "body is)"}

    def IsActive(self):
        return selection_target() is not None

    def Activated(self):
        import os
        import FreeCAD as App
        import FreeCADGui as Gui
        from PySide import QtGui
        from .. import body, cli
        from ..report import ReportError
        from . import job
        the_body, faces = selection_target()
        what = the_body.Label if faces is None else f"{len(faces)} faces of {the_body.Label}"
        path, flt = QtGui.QFileDialog.getSaveFileName(
            Gui.getMainWindow(), f"Export {what} for manufacturing", "", FILTER)
        if not path:
            return
        if not os.path.splitext(path)[1]:  # the filter's first extension
            path += flt[flt.index("*") + 1:].split()[0].rstrip(")")
        try:
            binary = body.prefs.binary()
            job.run_with_progress(
                f"Exporting {os.path.basename(path)}",
                lambda on_event, cancel: body.export_body(the_body, path, binary, on_event,
                                                          cancel, faces=faces),
                len(cli.RECONSTRUCT_STAGES) + 1)
        except cli.Cancelled:
            return
        except (cli.BodySkinError, ReportError) as e:
            job.show_error(str(e))
            return
        except Exception as e:
            job.show_error(f"error: writing {path} failed: {e}")
            return
        App.Console.PrintMessage(f"BodySkin: wrote {path}\n")
