"""A CLI run in a background thread behind a progress dialog with a Cancel button, and
the message box for failures."""

import queue
import threading

import FreeCAD as App
import FreeCADGui as Gui
from PySide import QtCore, QtGui

from .. import cli


def show_error(message: str):
    """The CLI's `error:` line (or ours) in a message box. Tests replace this function."""
    App.Console.PrintError(f"BodySkin: {message}\n")
    QtGui.QMessageBox.critical(Gui.getMainWindow(), "BodySkin", message)


def run_with_progress(title: str, fn, steps: int):
    """Runs fn(on_event, cancel) in a thread while a modal progress dialog shows the
    CLI's stages (`steps` of them scale the bar). Returns fn's value; re-raises its
    exception; raises cli.Cancelled when the user cancels."""
    dlg = QtGui.QProgressDialog(title, "Cancel", 0, steps + 1, Gui.getMainWindow())
    dlg.setWindowTitle("BodySkin")
    dlg.setWindowModality(QtCore.Qt.WindowModal)
    dlg.setMinimumDuration(0)
    dlg.setValue(0)
    events: "queue.Queue[cli.Event]" = queue.Queue()
    cancel = threading.Event()
    out = {}

    def work():
        try:
            out["value"] = fn(events.put, cancel)
        except BaseException as e:  # handed to the GUI thread
            out["error"] = e

    worker = threading.Thread(target=work, daemon=True)
    worker.start()
    done = 0
    try:
        while worker.is_alive() or not events.empty():
            while not events.empty():
                ev = events.get()
                if ev.kind == "begin":
                    dlg.setLabelText(f"{title}\n{ev.text} ...")
                elif ev.kind == "end":
                    done += 1
                    dlg.setValue(min(done, steps))
                    App.Console.PrintLog(f"BodySkin: {ev.text} {ev.ms:.0f} ms\n")
                else:
                    App.Console.PrintMessage(f"BodySkin: {ev.text}\n")
            if dlg.wasCanceled():
                cancel.set()
            QtGui.QApplication.processEvents(QtCore.QEventLoop.AllEvents, 50)
            worker.join(0.02)
    finally:
        dlg.setValue(steps + 1)
        dlg.close()
        dlg.deleteLater()
    if "error" in out:
        raise out["error"]
    return out["value"]
