"""The options of a reconstruction: scan file (for Import), units, up axis, patch size,
segments to group."""

import os

import FreeCADGui as Gui
from PySide import QtGui

from .. import SEGMENTS, cli, prefs, scanfile


class OptionsForm(QtGui.QWidget):
    """Units, up axis, patch size and segments; used by the dialog and the preferences."""

    def __init__(self, parent=None):
        super().__init__(parent)
        lay = QtGui.QFormLayout(self)
        self.units = QtGui.QComboBox()
        self.units.addItems(list(cli.UNITS))
        self.up = QtGui.QComboBox()
        self.up.addItems(list(cli.UP_AXES))
        self.patch = QtGui.QDoubleSpinBox()
        lo, hi = cli.PATCH_SIZE_RANGE_MM
        self.patch.setRange(lo - 1, hi)  # the bottom value means "the CLI's default"
        self.patch.setSpecialValueText(f"default ({cli.DEFAULT_PATCH_SIZE_MM:g} mm)")
        self.patch.setSuffix(" mm")
        self.patch.setToolTip("Target patch edge length: larger gives fewer patches")
        seg_box = QtGui.QWidget()
        grid = QtGui.QGridLayout(seg_box)
        grid.setContentsMargins(0, 0, 0, 0)
        self.segments = {}
        for i, name in enumerate(SEGMENTS):
            cb = QtGui.QCheckBox(name.replace("_", " "))
            self.segments[name] = cb
            grid.addWidget(cb, i // 3, i % 3)
        lay.addRow("Units of the scan", self.units)
        lay.addRow("Up axis", self.up)
        lay.addRow("Patch size", self.patch)
        lay.addRow("Group faces of", seg_box)

    def set_options(self, o: cli.Options):
        self.units.setCurrentIndex(cli.UNITS.index(o.units))
        self.up.setCurrentIndex(cli.UP_AXES.index(o.up))
        self.patch.setValue(o.patch_size_mm if o.patch_size_mm else self.patch.minimum())
        for name, cb in self.segments.items():
            cb.setChecked(not o.segments or name in o.segments)

    def options(self) -> cli.Options:
        size = self.patch.value()
        chosen = [n for n, cb in self.segments.items() if cb.isChecked()]
        return cli.Options(units=self.units.currentText(), up=self.up.currentText(),
                           patch_size_mm=None if size < cli.PATCH_SIZE_RANGE_MM[0] else size,
                           segments=[] if len(chosen) == len(SEGMENTS) else chosen)


class OptionsDialog(QtGui.QDialog):
    def __init__(self, title, with_scan=True, parent=None, fixed_axes=False):
        super().__init__(parent or Gui.getMainWindow())
        self.setWindowTitle(title)
        lay = QtGui.QVBoxLayout(self)
        self.scan = None
        if with_scan:
            row = QtGui.QHBoxLayout()
            self.scan = QtGui.QLineEdit()
            self.scan.setPlaceholderText("scan file: " + " ".join(cli.SCAN_EXTENSIONS))
            browse = QtGui.QPushButton("Browse...")
            browse.clicked.connect(self._browse)
            row.addWidget(QtGui.QLabel("Scan"))
            row.addWidget(self.scan)
            row.addWidget(browse)
            lay.addLayout(row)
        self.form = OptionsForm()
        self.form.set_options(prefs.default_options())
        self.fixed_axes = fixed_axes
        if fixed_axes:  # a Points object: the document's mm and Z up
            self.form.units.setCurrentIndex(cli.UNITS.index("mm"))
            self.form.up.setCurrentIndex(cli.UP_AXES.index("z"))
            for w in (self.form.units, self.form.up):
                w.setEnabled(False)
                w.setToolTip("Points in the document are in mm with Z up")
        lay.addWidget(self.form)
        self.remember = QtGui.QCheckBox("Use these options as the defaults")
        lay.addWidget(self.remember)
        buttons = QtGui.QDialogButtonBox(QtGui.QDialogButtonBox.Ok |
                                         QtGui.QDialogButtonBox.Cancel)
        buttons.accepted.connect(self._accept)
        buttons.rejected.connect(self.reject)
        lay.addWidget(buttons)

    def _browse(self):
        path, _ = QtGui.QFileDialog.getOpenFileName(self, "Body scan", "",
                                                    scanfile.file_filter())
        if path:
            self.scan.setText(path)

    def _accept(self):
        if self.scan is not None and not os.path.isfile(self.scan.text()):
            QtGui.QMessageBox.warning(self, "BodySkin", "Choose a scan file.")
            return
        if not self.form.options().segments and not any(
                cb.isChecked() for cb in self.form.segments.values()):
            QtGui.QMessageBox.warning(self, "BodySkin", "Choose at least one segment.")
            return
        if self.remember.isChecked():
            chosen = self.form.options()
            if self.fixed_axes:  # the scans' defaults stay what they were
                chosen.units, chosen.up = prefs.default_options().units, prefs.default_options().up
            prefs.save_default_options(chosen)
        self.accept()


def ask(title, with_scan=True, fixed_axes=False):
    """(scan path or None, Options), or None when cancelled."""
    dlg = OptionsDialog(title, with_scan, fixed_axes=fixed_axes)
    if dlg.exec_() != QtGui.QDialog.Accepted:
        return None
    return (dlg.scan.text() if dlg.scan is not None else None), dlg.form.options()
