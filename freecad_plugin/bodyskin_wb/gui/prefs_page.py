"""Preferences > BodySkin: the bodyskin binary and the default options."""

from .. import cli, prefs


class BodySkinPreferencePage:
    """A Python preference page (FreeCADGui.addPreferencePage(class, group))."""

    def __init__(self, parent=None):
        from PySide import QtGui
        from .options_dialog import OptionsForm
        self.form = QtGui.QWidget()
        self.form.setWindowTitle("BodySkin")
        lay = QtGui.QVBoxLayout(self.form)
        box = QtGui.QGroupBox("bodyskin binary")
        bl = QtGui.QVBoxLayout(box)
        row = QtGui.QHBoxLayout()
        self.binary = QtGui.QLineEdit()
        self.binary.setPlaceholderText("empty: found on PATH, next to the workbench or in "
                                       "the build tree")
        browse = QtGui.QPushButton("Browse...")
        browse.clicked.connect(self._browse)
        row.addWidget(self.binary)
        row.addWidget(browse)
        bl.addLayout(row)
        self.found = QtGui.QLabel()
        self.found.setWordWrap(True)
        bl.addWidget(self.found)
        self.binary.textChanged.connect(self._update_found)
        lay.addWidget(box)
        defaults = QtGui.QGroupBox("Default options")
        dl = QtGui.QVBoxLayout(defaults)
        self.options = OptionsForm()
        dl.addWidget(self.options)
        lay.addWidget(defaults)
        lay.addStretch()

    def _browse(self):
        from PySide import QtGui
        path, _ = QtGui.QFileDialog.getOpenFileName(self.form, "bodyskin binary")
        if path:
            self.binary.setText(path)

    def _update_found(self, *args):
        try:
            path = cli.find_binary(preferred=self.binary.text().strip(),
                                   plugin_dir=prefs.PLUGIN_DIR)
            self.found.setText(f"Uses {path}")
        except cli.BinaryNotFound as e:
            self.found.setText(str(e))

    def loadSettings(self):
        self.binary.setText(prefs.params().GetString("BinaryPath", ""))
        self.options.set_options(prefs.default_options())
        self._update_found()

    def saveSettings(self):
        prefs.params().SetString("BinaryPath", self.binary.text().strip())
        try:
            prefs.save_default_options(self.options.options())
        except ValueError:
            pass  # the widgets' ranges allow only valid values
