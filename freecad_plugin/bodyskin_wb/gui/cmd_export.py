"""BodySkin_Export: the selected body through the CLI (STEP, IGES, STL, GLB, ...), or
the selected faces with FreeCAD's own writers."""

from . import icon

BODY_FILTER = ("STEP (*.step *.stp);;IGES (*.iges *.igs);;STL (*.stl);;"
               "glTF binary, Draco (*.glb);;glTF (*.gltf);;OBJ (*.obj)")
FACES_FILTER = "STEP (*.step *.stp);;IGES (*.iges *.igs);;STL (*.stl);;OBJ (*.obj)"


def selection_target():
    """("body", body) for a whole body, ("faces", [faces], body) for faces or segment
    objects selected, or None."""
    import FreeCADGui as Gui
    from .. import body
    faces, whole = [], None
    for s in Gui.Selection.getSelectionEx():
        b = body.body_of(s.Object)
        if b is None:
            continue
        if s.SubElementNames:
            faces += [f for f in s.SubObjects if f.ShapeType == "Face"]
        elif body.is_segment(s.Object):
            faces += s.Object.Shape.Faces
        else:
            whole = b
    if faces:
        return ("faces", faces)
    if whole is not None:
        return ("body", whole)
    return None


class ExportCommand:
    def GetResources(self):
        return {"Pixmap": icon("BodySkin_Export.svg"),
                "MenuText": "Export for manufacturing...",
                "ToolTip": "Write the selected body as STEP, IGES, STL or GLB through "
                           "bodyskin (the scan reconstructed again with the same options), or "
                           "the selected faces with FreeCAD's STEP/IGES/mesh writers"}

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
        target = selection_target()
        kind = target[0]
        path, flt = QtGui.QFileDialog.getSaveFileName(
            Gui.getMainWindow(), "Export for manufacturing", "",
            BODY_FILTER if kind == "body" else FACES_FILTER)
        if not path:
            return
        if not os.path.splitext(path)[1]:  # the filter's first extension
            path += flt[flt.index("*") + 1:].split()[0].rstrip(")")
        try:
            if kind == "body":
                binary = body.prefs.binary()
                job.run_with_progress(
                    f"Exporting {os.path.basename(path)}",
                    lambda on_event, cancel: body.export_body(target[1], path, binary,
                                                              on_event, cancel),
                    len(cli.RECONSTRUCT_STAGES) + 1)
            else:
                body.export_faces(target[1], path)
        except cli.Cancelled:
            return
        except (cli.BodySkinError, ReportError) as e:
            job.show_error(str(e))
            return
        except Exception as e:
            job.show_error(f"error: writing {path} failed: {e}")
            return
        App.Console.PrintMessage(f"BodySkin: wrote {path}\n")
