"""The interactive import shared by "Import body scan" and "Reconstruct from Points":
CLI in the background, then the STEP loaded into the document in one transaction."""

import os
import shutil

import FreeCAD as App
import FreeCADGui as Gui
from PySide import QtCore, QtGui

from .. import body as bodymod
from .. import cli, prefs
from ..report import ReportError
from . import job


def import_interactive(scan, options: cli.Options, doc=None, label=None, points=None):
    """Reconstructs `scan` (or the Points object `points`, through a temporary scan) and
    adds the body to `doc` (the active or a new document). Returns the body, or None
    after a failure (shown in a message box; the document is unchanged, and a document
    opened for it is closed again) or a cancel."""
    if points is None:
        return _import(scan, options, doc, label, None)
    try:
        with bodymod.points_scan(points) as scan:
            return _import(scan, bodymod.fixed_axes(options), doc, label, points)
    except (OSError, ValueError) as e:  # writing the points (the import handles its own)
        job.show_error(f"error: writing the points of {points.Label}: {e}")
        return None


def _import(scan, options, doc, label, points):
    try:
        binary = prefs.binary()
        steps = len(cli.RECONSTRUCT_STAGES) + 1  # + the STEP output
        rec = job.run_with_progress(
            f"Reconstructing {os.path.basename(scan)}",
            lambda on_event, cancel: cli.reconstruct(binary, scan, options,
                                                     on_event=on_event, cancel=cancel),
            steps)
    except cli.Cancelled:
        App.Console.PrintWarning("BodySkin: cancelled, nothing imported\n")
        return None
    except (cli.BodySkinError, ReportError, ValueError) as e:
        job.show_error(str(e))
        return None
    opened = None
    if doc is None and App.ActiveDocument is None:
        opened = doc = App.newDocument()
    doc = doc or App.ActiveDocument
    QtGui.QApplication.setOverrideCursor(QtCore.Qt.WaitCursor)
    try:
        doc.openTransaction("Import body scan")
        try:
            body = bodymod.load_reconstruction(doc, rec, scan, options, label, points)
        except BaseException:
            doc.abortTransaction()
            raise
        doc.commitTransaction()
    except Exception as e:  # OpenCASCADE reading the STEP (Part.OCCError) and the like
        if opened is not None:
            App.closeDocument(opened.Name)
        job.show_error(str(e) if isinstance(e, (cli.BodySkinError, ReportError))
                       else f"error: loading the STEP failed: {e}")
        return None
    finally:
        QtGui.QApplication.restoreOverrideCursor()
        shutil.rmtree(rec.workdir, ignore_errors=True)
    if Gui.ActiveDocument and Gui.ActiveDocument.ActiveView:
        Gui.ActiveDocument.ActiveView.viewIsometric()
        Gui.SendMsgToActiveView("ViewFit")
    Gui.Selection.clearSelection()
    Gui.Selection.addSelection(body)
    return body
