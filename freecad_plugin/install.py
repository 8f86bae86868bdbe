#!/usr/bin/env python3
"""Installs the BodySkin workbench for the current user by linking this folder into
FreeCAD's user Mod folder, or removes that link.

    python3 freecad_plugin/install.py              # install (link)
    python3 freecad_plugin/install.py --uninstall  # remove the link
    python3 freecad_plugin/install.py --mod-dir DIR  # another Mod folder

The Mod folder is asked of FreeCAD itself (FreeCAD.getUserAppDataDir() + "Mod"), else
~/.local/share/FreeCAD/Mod (FreeCAD 0.20 on Linux).
"""

import argparse
import os
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.realpath(__file__))
NAME = "BodySkin"


def user_mod_dir():
    exe = shutil.which("freecadcmd") or shutil.which("FreeCADCmd")
    if exe:
        try:
            out = subprocess.run(
                [exe, "-c", "import FreeCAD; print('MODDIR=' + FreeCAD.getUserAppDataDir())"],
                capture_output=True, text=True, timeout=60).stdout
            for line in out.splitlines():
                if line.startswith("MODDIR="):
                    return os.path.join(line[len("MODDIR="):], "Mod")
        except (OSError, subprocess.SubprocessError):
            pass
    data = os.environ.get("XDG_DATA_HOME") or os.path.expanduser("~/.local/share")
    return os.path.join(data, "FreeCAD", "Mod")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--uninstall", action="store_true")
    ap.add_argument("--mod-dir", default="")
    a = ap.parse_args()
    mod = a.mod_dir or user_mod_dir()
    link = os.path.join(mod, NAME)
    if a.uninstall:
        if not os.path.lexists(link):
            print(f"not installed: {link}")
            return 0
        if not os.path.islink(link) or os.path.realpath(link) != HERE:
            print(f"error: {link} is not a link to {HERE}: not removed")
            return 1
        os.remove(link)
        print(f"removed {link}")
        return 0
    os.makedirs(mod, exist_ok=True)
    if os.path.lexists(link):
        if os.path.islink(link) and os.path.realpath(link) == HERE:
            print(f"already installed: {link} -> {HERE}")
            return 0
        print(f"error: {link} exists and is not a link to {HERE}: remove it first")
        return 1
    os.symlink(HERE, link)
    print(f"installed: {link} -> {HERE}\nrestart FreeCAD and choose the BodySkin workbench")
    return 0


if __name__ == "__main__":
    sys.exit(main())
