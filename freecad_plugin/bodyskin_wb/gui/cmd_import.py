"""BodySkin_ImportScan: pick a scan, choose options, reconstruct, load the body."""

from . import icon


class ImportScanCommand:
    def GetResources(self):
        return {"Pixmap": icon("BodySkin_Import.svg"),
                "MenuText": "Import body scan...",
                "ToolTip": "Reconstruct a whole-body scan (PLY, PCD, XYZ/ASC/PTS/CSV/TXT, OBJ, STL) "
                           "with bodyskin and load it as a solid grouped by segment"}

    def IsActive(self):
        return True

    def Activated(self):
        from . import importing, options_dialog
        chosen = options_dialog.ask("Import body scan")
        if chosen is None:
            return
        scan, options = chosen
        importing.import_interactive(scan, options)
