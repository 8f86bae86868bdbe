"""GUI test, run inside FreeCAD under Xvfb by tests/run_gui_test.py (not by hand):

    freecad freecad_plugin/tests/gui_test.py -M freecad_plugin

Environment: BODYSKIN_CLI (the binary), BODYSKIN_GUI_RESULT (a JSON file this writes),
BODYSKIN_SCREENSHOT (the PNG to save), BODYSKIN_GUI_PATCH_SIZE (mm, empty: default).
A script given to `freecad` runs before the event loop, so the work is done in a
QTimer callback; documents are closed before quitting so that no dialog waits.
"""

import json
import os
import random
import tempfile
import traceback

import FreeCAD as App
import FreeCADGui as Gui
from PySide import QtCore, QtGui

HERE = os.path.dirname(os.path.abspath(__file__))
SAMPLE = os.path.normpath(os.path.join(HERE, "..", "..", "samples", "neutral_scan.ply"))
RESULT = os.environ["BODYSKIN_GUI_RESULT"]
SHOT = os.environ["BODYSKIN_SCREENSHOT"]
PATCH = os.environ.get("BODYSKIN_GUI_PATCH_SIZE", "")

# A shaded curved body shows hundreds of grey levels; a blank or flat image a handful.
MIN_DISTINCT_COLOURS = 200
# Share of the body's projected bounding box that is not background: a standing body
# with its arms out covers about a fifth of it (0.21 seen at 50 mm patches); blank is 0.
MIN_BODY_PIXEL_SHARE = 0.05


class Check:
    def __init__(self):
        self.failures, self.facts = [], {}

    def that(self, ok, what):
        if not ok:
            self.failures.append(what)
        return ok


def screen_box(view, shape, w, h):
    """The pixel box (x0, y0, x1, y1; y down, as in the image) of the shape's bounding
    box corners projected with the view's camera."""
    bb = shape.BoundBox
    xs, ys = [], []
    for x in (bb.XMin, bb.XMax):
        for y in (bb.YMin, bb.YMax):
            for z in (bb.ZMin, bb.ZMax):
                px, py = view.getPointOnScreen(App.Vector(x, y, z))
                xs.append(px)
                ys.append(h - 1 - py)  # Coin's y is up
    clamp = lambda v, hi: max(0, min(hi - 1, int(v)))  # noqa: E731
    return clamp(min(xs), w), clamp(min(ys), h), clamp(max(xs), w), clamp(max(ys), h)


def image_stats(path, box):
    img = QtGui.QImage(path)
    x0, y0, x1, y1 = box
    background = img.pixel(0, 0)
    colours, body, total = set(), 0, 0
    for y in range(y0, y1 + 1):
        for x in range(x0, x1 + 1):
            p = img.pixel(x, y)
            colours.add(p)
            total += 1
            body += p != background
    return {"distinct_colours": len(colours), "body_share": body / max(total, 1),
            "box": box, "size": [img.width(), img.height()]}


def cancel_test(check):
    """The progress dialog's Cancel stops the job and raises Cancelled."""
    from bodyskin_wb import cli
    from bodyskin_wb.gui import job

    def slow(on_event, cancel):
        on_event(cli.Event("begin", "waiting"))
        cancel.wait(20)
        if cancel.is_set():
            raise cli.Cancelled()
        return "finished"

    def press_cancel():
        dlg = QtGui.QApplication.activeModalWidget()
        if isinstance(dlg, QtGui.QProgressDialog):
            dlg.cancel()
    QtCore.QTimer.singleShot(700, press_cancel)
    try:
        job.run_with_progress("cancel test", slow, 1)
        check.that(False, "Cancel did not stop the job")
    except cli.Cancelled:
        check.facts["cancel"] = "ok"


def run():
    check = Check()
    try:
        # Workbench and commands.
        Gui.activateWorkbench("BodySkinWorkbench")
        check.facts["workbench"] = Gui.activeWorkbench().name()
        check.that(check.facts["workbench"] == "BodySkinWorkbench", "workbench not active")
        from bodyskin_wb import cli
        from bodyskin_wb.gui import commands, importing, job
        from bodyskin_wb.gui.cmd_measure import MeasureCommand
        from bodyskin_wb.gui.prefs_page import BodySkinPreferencePage
        missing = [n for n in commands.NAMES if n not in Gui.listCommands()]
        check.that(not missing, f"commands not registered: {missing}")
        check.facts["commands"] = list(commands.NAMES)
        page = BodySkinPreferencePage()
        page.loadSettings()
        check.facts["prefs_page"] = page.found.text()
        check.that(page.found.text().startswith("Uses "), "preferences page finds no binary")

        # The options dialog round-trips what it is given.
        from bodyskin_wb.gui.options_dialog import OptionsDialog
        dlg = OptionsDialog("options test")
        want = cli.Options(units="cm", up="y", patch_size_mm=40.0, segments=["head", "torso"])
        dlg.form.set_options(want)
        check.that(dlg.form.options() == want, f"options dialog gives {dlg.form.options()}")
        dlg.form.set_options(cli.Options())
        check.that(dlg.form.options() == cli.Options(), "options dialog: defaults differ")
        dlg.deleteLater()

        errors = []
        job.show_error = errors.append  # no modal message box in the test

        cancel_test(check)

        # Import the sample.
        doc = App.newDocument("GuiTest")
        opts = cli.Options(patch_size_mm=float(PATCH) if PATCH else None)
        body = importing.import_interactive(SAMPLE, opts, doc=doc)
        check.that(body is not None, f"import failed: {errors}")
        if body is not None:
            check.facts["patch_count"] = body.PatchCount
            check.that(len(body.Shape.Faces) == body.PatchCount, "face count != patch_count")
            check.that(len(body.Segments.Group) == 6, "segment groups missing")
            check.that(Gui.Selection.getSelection() == [body], "the body is not selected")

            # Measure panel: selected faces' area.
            Gui.Selection.clearSelection()
            panel = MeasureCommand().Activated()
            Gui.Selection.addSelection(body, ["Face1", "Face2", "Face3"])
            QtGui.QApplication.processEvents()
            expect = sum(body.Shape.Faces[i].Area for i in range(3))
            check.facts["measure_selected_mm2"] = panel.selected_area_mm2
            check.that(abs(panel.selected_area_mm2 - expect) <= 1e-9 * expect,
                       f"Measure shows {panel.selected_area_mm2} mm2 selected, faces {expect}")
            check.that(panel.table.item(0, 1).text() == f"{body.SurfaceArea.Value / 1e6:.4f}",
                       "Measure's total area is not the report's")
            label = panel.selection.text()
            check.facts["measure_label"] = label
            check.that(label.startswith(f"3 faces, {expect / 100:.1f} cm²"),  # 100 mm² = 1 cm²
                       f"Measure's selection label says {label!r}")
            from bodyskin_wb import SEGMENTS
            report = json.loads(body.Report)
            for row, name in enumerate(SEGMENTS, start=1):
                want = (name.replace("_", " "), f"{report['segments'][name]['area_m2']:.4f}",
                        f"{report['segments'][name]['volume_m3'] * 1000:.2f}")
                got = tuple(panel.table.item(row, c).text() for c in range(3))
                check.that(got == want, f"Measure's {name} row is {got}, report {want}")
            panel.reject()
            Gui.Selection.clearSelection()

            # Screenshot of the body.
            view = Gui.ActiveDocument.ActiveView
            view.viewIsometric()
            view.fitAll()
            QtGui.QApplication.processEvents()
            w, h = view.getSize()
            view.saveImage(SHOT, w, h, "White")
            stats = image_stats(SHOT, screen_box(view, body.Shape, w, h))
            check.facts["screenshot"] = stats
            check.that(stats["distinct_colours"] >= MIN_DISTINCT_COLOURS,
                       f"screenshot looks blank: {stats['distinct_colours']} colours")
            check.that(stats["body_share"] >= MIN_BODY_PIXEL_SHARE,
                       f"body covers only {stats['body_share']:.0%} of its box")

        # The commands themselves, their dialogs answered by stand-ins.
        from bodyskin_wb import body as bodymod
        from bodyskin_wb.gui import options_dialog
        tmp = tempfile.mkdtemp(prefix="bodyskin-gui-")
        fast = cli.Options(patch_size_mm=50.0)
        if body is not None:
            save_as = []
            QtGui.QFileDialog.getSaveFileName = staticmethod(
                lambda *a, **k: (save_as[-1], ""))
            save_as.append(os.path.join(tmp, "body.step"))
            Gui.Selection.clearSelection()
            Gui.Selection.addSelection(body)
            Gui.runCommand("BodySkin_Export")
            check.that(os.path.isfile(save_as[-1]), f"Export of the body wrote nothing {errors}")
            save_as.append(os.path.join(tmp, "faces.glb"))
            Gui.Selection.clearSelection()
            Gui.Selection.addSelection(body, ["Face1", "Face2"])
            Gui.runCommand("BodySkin_Export")
            check.that(os.path.isfile(save_as[-1]), f"Export of faces wrote nothing {errors}")
            if os.path.isfile(save_as[-1]):
                with open(save_as[-1], "rb") as f:
                    head = f.read(4096)
                check.that(head[:4] == b"glTF", "the faces' GLB is not glTF")
            check.facts["exported"] = [os.path.basename(p) for p in save_as
                                       if os.path.isfile(p)]

        import Points
        Points.insert(SAMPLE, doc.Name)
        pts = [o for o in doc.Objects if bodymod.is_points(o)][-1]
        Gui.Selection.clearSelection()
        Gui.Selection.addSelection(pts)
        options_dialog.ask = lambda *a, **k: (None, fast)
        n_bodies = len(bodymod.bodies(doc))
        Gui.runCommand("BodySkin_FromPoints")
        check.that(len(bodymod.bodies(doc)) == n_bodies + 1,
                   f"Reconstruct from Points added no body {errors}")

        # Cancel of a real run: a fine patch size (several seconds), Cancel after 1 s. The
        # CLI is stopped, the document and the temporary folders are as before.
        before = [o.Name for o in doc.Objects]
        scratch_before = set(os.listdir(tempfile.gettempdir()))
        QtCore.QTimer.singleShot(1000, lambda: (
            isinstance(QtGui.QApplication.activeModalWidget(), QtGui.QProgressDialog)
            and QtGui.QApplication.activeModalWidget().cancel()))
        started = __import__("time").monotonic()
        got = importing.import_interactive(SAMPLE, cli.Options(patch_size_mm=5.0), doc=doc)
        check.facts["real_cancel_s"] = round(__import__("time").monotonic() - started, 2)
        check.that(got is None, "Cancel of a real import still gave a body")
        check.that([o.Name for o in doc.Objects] == before, "a cancelled import changed the doc")
        left = {n for n in set(os.listdir(tempfile.gettempdir())) - scratch_before
                if n.startswith("bodyskin-")}
        check.that(not left, f"a cancelled import left {sorted(left)}")

        # A bad scan through the Import command: the CLI's error line in the message
        # box, document unchanged.
        before = [o.Name for o in doc.Objects]
        bad = os.path.join(tmp, "few.xyz")
        rnd = random.Random(7)
        with open(bad, "w") as f:
            for _ in range(30):
                f.write(f"{rnd.uniform(0, 400)} {rnd.uniform(0, 400)} {rnd.uniform(0, 1700)}\n")
        errors.clear()
        options_dialog.ask = lambda *a, **k: (bad, cli.Options())
        Gui.runCommand("BodySkin_ImportScan")
        check.that(len(bodymod.bodies(doc)) == n_bodies + 1, "a bad scan gave a body")
        check.that(len(errors) == 1 and errors[0].startswith("error:"),
                   f"bad scan: message box text {errors}")
        check.facts["bad_scan_error"] = errors[:1]
        check.that([o.Name for o in doc.Objects] == before, "a bad scan changed the document")
    except Exception:
        check.failures.append(traceback.format_exc())
    finish(check)


def finish(check):
    with open(RESULT, "w") as f:
        json.dump({"failures": check.failures, "facts": check.facts}, f, indent=2)
    for name in list(App.listDocuments()):
        App.closeDocument(name)
    os._exit(1 if check.failures else 0)  # no "save changes?" dialog can wait


QtCore.QTimer.singleShot(0, run)
