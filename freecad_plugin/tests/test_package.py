"""The workbench's metadata and the Addon Manager's layout (plain Python + freecadcmd).

The repository's package.xml is what FreeCAD's Addon Manager reads when it installs the
repository (the workbench is its subdirectory freecad_plugin/); freecad_plugin/package.xml
is the same metadata for the folder installed alone (install.py, cmake --install).
"""

import os
import shutil
import subprocess
import tempfile
import unittest
import xml.etree.ElementTree as ET

HERE = os.path.dirname(os.path.abspath(__file__))
PLUGIN = os.path.dirname(HERE)
REPO = os.path.dirname(PLUGIN)
NS = {"p": "https://wiki.freecad.org/Package_Metadata"}


def metadata(path):
    root = ET.parse(path).getroot()
    wb = root.find("p:content/p:workbench", NS)
    return root, wb


class PackageTest(unittest.TestCase):
    def test_the_two_package_files_agree(self):
        top, top_wb = metadata(os.path.join(REPO, "package.xml"))
        own, own_wb = metadata(os.path.join(PLUGIN, "package.xml"))
        for tag in ("name", "description", "version", "date", "license", "maintainer"):
            self.assertEqual(top.findtext(f"p:{tag}", namespaces=NS),
                             own.findtext(f"p:{tag}", namespaces=NS), tag)
        self.assertEqual(top_wb.findtext("p:subdirectory", namespaces=NS), "freecad_plugin")
        self.assertEqual(own_wb.findtext("p:subdirectory", namespaces=NS), "./")
        self.assertEqual(top_wb.findtext("p:classname", namespaces=NS), "BodySkinWorkbench")
        self.assertEqual([d.text for d in top_wb.findall("p:depend", NS)],
                         [d.text for d in own_wb.findall("p:depend", NS)])
        # Icons exist where each file says.
        self.assertTrue(os.path.isfile(os.path.join(REPO, top.findtext("p:icon", namespaces=NS))))
        self.assertTrue(os.path.isfile(os.path.join(PLUGIN, own.findtext("p:icon", namespaces=NS))))
        version = own.findtext("p:version", namespaces=NS)
        self.assertRegex(version, r"^\d+\.\d+\.\d+$")
        self.assertRegex(own.findtext("p:date", namespaces=NS), r"^\d{4}-\d{2}-\d{2}$")

    def test_freecad_loads_the_repository_as_an_addon(self):
        # The Addon Manager clones the repository into Mod/<name>: FreeCAD must find the
        # workbench through the top package.xml's subdirectory.
        exe = shutil.which("freecadcmd")
        self.assertIsNotNone(exe, "freecadcmd not found (tools/install-deps.sh installs it)")
        home = tempfile.mkdtemp(prefix="bodyskin-addon-")
        self.addCleanup(shutil.rmtree, home, True)
        mod = os.path.join(home, ".local", "share", "FreeCAD", "Mod")
        os.makedirs(mod)
        os.symlink(REPO, os.path.join(mod, "BodySkin"))
        script = os.path.join(home, "probe.py")
        with open(script, "w") as f:
            f.write("import bodyskin_wb, FreeCAD\n"
                    "print('LOADED=' + bodyskin_wb.__file__)\n"
                    "print('TESTS=' + str('TestBodySkin' in FreeCAD.__unit_test__))\n")
        env = dict(os.environ, HOME=home)
        env.pop("XDG_DATA_HOME", None)
        out = subprocess.run([exe, script], env=env, capture_output=True, text=True,
                             timeout=120).stdout
        loaded = [line[7:] for line in out.splitlines() if line.startswith("LOADED=")]
        self.assertEqual(len(loaded), 1, out[-2000:])
        self.assertEqual(os.path.realpath(loaded[0]),
                         os.path.realpath(os.path.join(PLUGIN, "bodyskin_wb", "__init__.py")))
        self.assertIn("TESTS=True", out)  # Init.py ran


if __name__ == "__main__":
    unittest.main()
