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


def import_interactive(scan: str, options: cli.Options, doc=None, label=None):
    """Reconstructs `scan` and adds the body to `doc` (the active or a new document).
    Returns the body, or None after a failure (shown in a message box; the document
    is unchanged) or a cancel."""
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
    doc = doc or App.ActiveDocument or App.newDocument()
    QtGui.QApplication.setOverrideCursor(QtCore.Qt.WaitCursor)
    try:
        doc.openTransaction("Import body scan")
        try:
            body = bodymod.load_reconstruction(doc, rec, scan, options, label)
        except BaseException:
            doc.abortTransaction()
            raise
        doc.commitTransaction()
    except (cli.BodySkinError, ReportError) as e:
        job.show_error(str(e))
        return None
    except Exception as e:  # OpenCASCADE reading the STEP (Part.OCCError) and the like
        job.show_error(f"error: loading the STEP failed: {e}")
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
