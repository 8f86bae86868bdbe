"""The workbench's preferences (Preferences > BodySkin), read with defaults.

FreeCAD App only: works headless (freecadcmd) as well as in the GUI.
"""

import os

import FreeCAD as App

from . import SEGMENTS, cli

PARAM_PATH = "User parameter:BaseApp/Preferences/Mod/BodySkin"
PLUGIN_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def params():
    return App.ParamGet(PARAM_PATH)


def binary() -> str:
    """The bodyskin binary: the preference when set, else PATH / plugin / build tree."""
    return cli.find_binary(preferred=params().GetString("BinaryPath", ""),
                           plugin_dir=PLUGIN_DIR)


def default_options() -> cli.Options:
    p = params()
    size = p.GetFloat("PatchSize", 0.0)
    segs = [s for s in p.GetString("Segments", "").split(",") if s in SEGMENTS]
    opts = cli.Options(units=p.GetString("Units", "auto"), up=p.GetString("Up", "auto"),
                       patch_size_mm=size if size > 0 else None, segments=segs)
    try:
        opts.validate()
    except ValueError:  # a hand-edited preference: fall back to the CLI's defaults
        opts = cli.Options()
    return opts


def save_default_options(opts: cli.Options):
    opts.validate()
    p = params()
    p.SetString("Units", opts.units)
    p.SetString("Up", opts.up)
    p.SetFloat("PatchSize", float(opts.patch_size_mm or 0.0))
    p.SetString("Segments", ",".join(opts.segments))
