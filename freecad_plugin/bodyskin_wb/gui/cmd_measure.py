"""BodySkin_Measure: a task panel with the body's figures and the selected faces' area
(paper section 7: choosing patches for burns or surgery planning)."""

from . import icon


def _selected_body():
    import FreeCAD as App
    import FreeCADGui as Gui
    from .. import body
    for o in Gui.Selection.getSelection():
        b = body.body_of(o)
        if b is not None:
            return b
    found = body.bodies(App.ActiveDocument)
    return found[0] if len(found) == 1 else None


class MeasurePanel:
    """The task panel. `refresh()` re-reads the selection (an observer calls it)."""

    def __init__(self, body_obj):
        from PySide import QtGui
        from .. import SEGMENTS
        self.body = body_obj
        self.form = QtGui.QWidget()
        self.form.setWindowTitle(f"Measure {body_obj.Label}")
        lay = QtGui.QVBoxLayout(self.form)
        self.table = QtGui.QTableWidget(len(SEGMENTS) + 1, 3)
        self.table.setHorizontalHeaderLabels(["", "area m²", "volume L"])
        self.table.verticalHeader().setVisible(False)
        self.table.setEditTriggers(QtGui.QAbstractItemView.NoEditTriggers)
        lay.addWidget(QtGui.QLabel("From the bodyskin report:"))
        lay.addWidget(self.table)
        self.selection = QtGui.QLabel()
        self.selection.setWordWrap(True)
        lay.addWidget(QtGui.QLabel("Selected faces (FreeCAD's own area of each face):"))
        lay.addWidget(self.selection)
        self._fill_report()
        self.refresh()

    def _fill_report(self):
        from PySide import QtGui
        from .. import SEGMENTS, body
        r = body.body_report(self.body)
        rows = [("whole body", r.area_m2, r.volume_m3)] + [
            (n.replace("_", " "), r.segments[n].area_m2, r.segments[n].volume_m3)
            for n in SEGMENTS]
        for i, (name, a, v) in enumerate(rows):
            self.table.setItem(i, 0, QtGui.QTableWidgetItem(name))
            self.table.setItem(i, 1, QtGui.QTableWidgetItem(f"{a:.4f}"))
            self.table.setItem(i, 2, QtGui.QTableWidgetItem(
                "-" if v is None else f"{v * 1000:.2f}"))
        self.table.resizeColumnsToContents()

    def selected(self):
        import FreeCADGui as Gui
        from .. import body
        pairs = [(s.Object, list(s.SubElementNames)) for s in Gui.Selection.getSelectionEx()
                 if body.body_of(s.Object) == self.body]
        return body.selected_face_areas(pairs)

    def refresh(self):
        faces = self.selected()
        self.selected_area_mm2 = sum(a for _, _, _, a in faces)
        if not faces:
            self.selection.setText("none: click faces of the body (Ctrl adds to the selection)")
            return
        by_seg = {}
        for _, _, seg, a in faces:
            by_seg[seg] = by_seg.get(seg, 0.0) + a
        total = self.body.SurfaceArea.Value
        parts = ", ".join(f"{s.replace('_', ' ')} {a / 100:.1f} cm²"
                          for s, a in sorted(by_seg.items()))
        self.selection.setText(
            f"{len(faces)} faces, {self.selected_area_mm2 / 100:.1f} cm² "
            f"({100 * self.selected_area_mm2 / total:.2f} % of the body)\n{parts}")

    # Selection observer callbacks.
    def addSelection(self, *args):
        self.refresh()

    def removeSelection(self, *args):
        self.refresh()

    def clearSelection(self, *args):
        self.refresh()

    def setSelection(self, *args):
        self.refresh()

    def getStandardButtons(self):
        from PySide import QtGui
        return int(QtGui.QDialogButtonBox.Close)

    def reject(self):
        import FreeCADGui as Gui
        Gui.Selection.removeObserver(self)
        Gui.Control.closeDialog()
        return True


class MeasureCommand:
    def GetResources(self):
        return {"Pixmap": icon("BodySkin_Measure.svg"),
                "MenuText": "Measure",
                "ToolTip": "Area and volume of the body and its segments, and the area of "
                           "the selected faces"}

    def IsActive(self):
        import FreeCADGui as Gui
        return _selected_body() is not None and not Gui.Control.activeDialog()

    def Activated(self):
        import FreeCADGui as Gui
        panel = MeasurePanel(_selected_body())
        Gui.Selection.addObserver(panel)
        Gui.Control.showDialog(panel)
        return panel
