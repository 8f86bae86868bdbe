"""Headless FreeCAD tests of the workbench (no GUI):

    BODYSKIN_CLI=build/bodyskin HOME=$(mktemp -d) \
        freecadcmd -t TestBodySkin -M freecad_plugin

The import runs the real CLI on the bundled sample scan and loads its STEP. The figures
it is checked against come from the CLI's own report of the same run.
"""

import os
import shutil
import tempfile
import unittest

import FreeCAD as App
import Part

from bodyskin_wb import SEGMENTS, body, cli, prefs
from bodyskin_wb.report import ReportError

HERE = os.path.dirname(os.path.abspath(__file__))
SAMPLE = os.path.normpath(os.path.join(HERE, "..", "..", "samples", "neutral_scan.ply"))

# Area and volume of the loaded solid against the report: the 1e-6 relative.
# FreeCAD (OpenCASCADE GProp) and the CLI integrate the same exact bicubic patches.
REL_TOL = 1e-6
# A segment's faces against the report's segment area: the check that face i is patch i
# (one patch in the wrong segment moves a segment's area by 1e-3 or more). OCCT's face
# integration and the report's 8-point Gauss rule differ by up to 1.2e-6 on one segment
# of the fitted surface (right_leg, 0.35 mm2 of 314,491); the whole solid is held to REL_TOL.
SEGMENT_REL_TOL = 1e-5
# STL of selected faces against their exact area: a 0.1 mm chordal tessellation of
# ~50 mm patches (curvature radius >= ~30 mm) loses well under 0.1 % of the area.
MESH_AREA_REL_TOL = 1e-3
FAST_PATCH_SIZE_MM = 50.0  # ~1,600 patches instead of ~5,000: a fast FreeCAD import


def binary():
    return os.environ.get("BODYSKIN_CLI") or prefs.binary()


def rel(a, b):
    return abs(a - b) / abs(b)


class SampleImport:
    """One import of the sample into a new document, shared by a test class."""

    @classmethod
    def import_sample(cls, options):
        cls.doc = App.newDocument(cls.__name__)
        cls.body = body.import_scan(cls.doc, SAMPLE, options, binary=binary())
        # The figures to check against: the CLI's report of a run of its own (the same
        # scan and options), not the copy the body keeps.
        run = cli.reconstruct(binary(), SAMPLE, options, formats=())
        shutil.rmtree(run.workdir, ignore_errors=True)
        cls.report = run.report

    @classmethod
    def tearDownClass(cls):
        App.closeDocument(cls.doc.Name)

    def check_solid_and_figures(self):
        shape = self.body.Shape
        self.assertEqual(shape.ShapeType, "Solid")
        self.assertTrue(shape.isValid(), "the solid is not valid (BRepCheck)")
        self.assertTrue(shape.isClosed(), "the solid is not closed")
        self.assertEqual(len(shape.Shells), 1)
        self.assertTrue(shape.Shells[0].isClosed())
        self.assertGreater(shape.Volume, 0)
        self.assertLess(rel(shape.Volume, self.report.volume_mm3), REL_TOL,
                        f"volume {shape.Volume} mm3, report {self.report.volume_mm3} mm3")
        self.assertLess(rel(shape.Area, self.report.area_mm2), REL_TOL,
                        f"area {shape.Area} mm2, report {self.report.area_mm2} mm2")
        self.assertEqual(self.body.SurfaceArea.Value, self.report.area_mm2)
        self.assertEqual(self.body.EnclosedVolume.Value, self.report.volume_mm3)
        for prop in ("SurfaceArea", "EnclosedVolume", "PatchCount", "SourceScan"):
            self.assertIn("ReadOnly", self.body.getEditorMode(prop), prop)

    def check_segments(self, wanted):
        # Face i is patch i: the face count must equal the patch count ...
        faces = self.body.Shape.Faces
        self.assertEqual(len(faces), self.report.patch_count,
                         "face count != patch_count: face i = patch i does not hold")
        group = self.body.Segments
        self.assertEqual(sorted(o.Segment for o in group.Group), sorted(wanted))
        for seg in group.Group:
            # ... and the faces grouped by patch_segments must have the report's
            # per-segment area, which a wrong face order would not give.
            area = sum(f.Area for f in seg.Shape.Faces)
            expect = self.report.segments[seg.Segment].area_m2 * 1e6
            self.assertLess(rel(area, expect), SEGMENT_REL_TOL,
                            f"{seg.Segment}: faces {area} mm2, report {expect} mm2")
            self.assertEqual(seg.SurfaceArea.Value, expect)
            self.assertEqual(len(seg.Shape.Faces), self.report.patch_segments.count(seg.Segment))
            self.assertIs(body.body_of(seg), self.body)
            vol = self.report.segments[seg.Segment].volume_m3
            if vol is not None:
                self.assertEqual(seg.EnclosedVolume.Value, vol * 1e9)


class ImportSampleTest(SampleImport, unittest.TestCase):
    """The sample at a large patch size (fast)."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="bodyskin-fc-")
        cls.import_sample(cli.Options(patch_size_mm=FAST_PATCH_SIZE_MM))

    @classmethod
    def tearDownClass(cls):
        super().tearDownClass()
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_solid_is_valid_closed_and_measures_as_the_report(self):
        self.check_solid_and_figures()

    def test_all_segment_groups_present_in_face_order(self):
        self.check_segments(SEGMENTS)

    def test_body_keeps_its_scan_and_options(self):
        self.assertEqual(self.body.SourceScan, SAMPLE)
        self.assertEqual(cli.Options.from_dict(__import__("json").loads(self.body.Options)),
                         cli.Options(patch_size_mm=FAST_PATCH_SIZE_MM))
        self.assertEqual(self.report.raw.get("patch_size_mm"), FAST_PATCH_SIZE_MM)

    def test_selected_faces_are_counted_once(self):
        torso = next(o for o in self.body.Segments.Group if o.Segment == "torso")
        i = torso.BodyFaces[0]
        sel = [(self.body, [f"Face{i + 1}", f"Face{i + 2}"]), (torso, ["Face1", "Edge3"])]
        got = body.selected_face_areas(sel)
        self.assertEqual(len(got), 2)  # torso Face1 is body face i: the same face
        faces = self.body.Shape.Faces
        self.assertAlmostEqual(sum(a for *_, a in got), faces[i].Area + faces[i + 1].Area,
                               delta=1e-9 * faces[i].Area)
        self.assertEqual(got[0][2], self.report.patch_segments[i])

    def test_export_body_through_the_cli_gives_the_same_solid(self):
        out = os.path.join(self.tmp, "again.step")
        body.export_body(self.body, out, binary=binary())
        again = Part.read(out)
        self.assertEqual(len(again.Faces), self.report.patch_count)
        self.assertLess(rel(again.Volume, self.body.Shape.Volume), 1e-9)
        glb = os.path.join(self.tmp, "again.glb")  # (an STL at 0.1 mm is ~100 MB)
        body.export_body(self.body, glb, binary=binary())
        with open(glb, "rb") as f:
            self.assertEqual(f.read(4), b"glTF")
        self.assertEqual([f for f in os.listdir(self.tmp) if f.startswith(".bodyskin-")], [])

    def test_export_selected_faces_through_the_cli(self):
        picked = [3, 4, 5, 40, 41, 200]
        exact = sum(self.body.Shape.Faces[i].Area for i in picked)
        step = body.export_body(self.body, os.path.join(self.tmp, "faces.step"),
                                binary=binary(), faces=picked)
        back = Part.read(step)
        self.assertEqual(len(back.Faces), len(picked))
        self.assertEqual(len(back.Solids), 0)
        self.assertLess(rel(back.Area, exact), REL_TOL)
        for f, i in zip(back.Faces, picked):  # the same faces, in index order
            self.assertLess(rel(f.Area, self.body.Shape.Faces[i].Area), REL_TOL)
        import Mesh
        stl = body.export_body(self.body, os.path.join(self.tmp, "faces.stl"),
                               binary=binary(), faces=picked)
        self.assertLess(rel(Mesh.Mesh(stl).Area, exact), MESH_AREA_REL_TOL)
        glb = body.export_body(self.body, os.path.join(self.tmp, "faces.glb"),
                               binary=binary(), faces=picked)
        with open(glb, "rb") as f:
            self.assertEqual(f.read(4), b"glTF")
        self.assertEqual([f for f in os.listdir(self.tmp) if f.startswith(".bodyskin-")], [])

    def test_export_target_of_faces_and_segments(self):
        torso = next(o for o in self.body.Segments.Group if o.Segment == "torso")
        self.assertEqual(body.export_target([(self.body, [])]), (self.body, None))
        self.assertEqual(body.export_target([(self.body, ["Face3", "Face1", "Edge2"])]),
                         (self.body, [0, 2]))
        self.assertEqual(body.export_target([(torso, ["Face2"])]),
                         (self.body, [torso.BodyFaces[1]]))
        self.assertEqual(body.export_target([(torso, [])]),
                         (self.body, sorted(torso.BodyFaces)))
        self.assertIsNone(body.export_target([]))

    def test_export_applies_the_bodys_placement(self):
        saved = App.Placement(self.body.Placement)
        self.body.Placement = App.Placement(App.Vector(120, -40, 300),
                                            App.Rotation(App.Vector(0, 0, 1), 30))
        try:
            step = body.export_body(self.body, os.path.join(self.tmp, "moved.step"),
                                    binary=binary())
            back, here = Part.read(step).BoundBox, self.body.Shape.BoundBox
            for a, b in ((back.XMin, here.XMin), (back.YMax, here.YMax),
                         (back.ZMin, here.ZMin), (back.ZMax, here.ZMax)):
                self.assertAlmostEqual(a, b, delta=1e-3)  # mm
        finally:
            self.body.Placement = saved

    def test_export_refuses_a_changed_scan(self):
        # The same scan reconstructed with other options is another surface: refused.
        changed = cli.Options(patch_size_mm=FAST_PATCH_SIZE_MM + 10)
        saved = self.body.Options
        self.body.setEditorMode("Options", 0)
        self.body.Options = __import__("json").dumps(changed.to_dict())
        try:
            out = os.path.join(self.tmp, "changed.step")
            with self.assertRaisesRegex(cli.BodySkinError, "no longer gives the imported"):
                body.export_body(self.body, out, binary=binary())
            self.assertFalse(os.path.exists(out))
        finally:
            self.body.Options = saved


class ImportDefaultPatchSizeTest(SampleImport, unittest.TestCase):
    """The sample at the CLI's default patch size (~5,000 patches, slower)."""

    @classmethod
    def setUpClass(cls):
        cls.import_sample(cli.Options())

    def test_solid_is_valid_closed_and_measures_as_the_report(self):
        self.check_solid_and_figures()

    def test_all_segment_groups_present_in_face_order(self):
        self.check_segments(SEGMENTS)


class ChosenSegmentsTest(SampleImport, unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.import_sample(cli.Options(patch_size_mm=FAST_PATCH_SIZE_MM,
                                      segments=["left_arm", "torso"]))

    def test_only_the_chosen_segments_are_grouped(self):
        self.check_segments(["left_arm", "torso"])


class FromPointsTest(unittest.TestCase):
    def test_points_object_reconstructs_as_its_scan(self):
        import Points
        doc = App.newDocument("FromPoints")
        tmp = tempfile.mkdtemp(prefix="bodyskin-fc-")
        scratch = lambda: {n for n in os.listdir(tempfile.gettempdir())  # noqa: E731
                           if n.startswith("bodyskin-points-")}
        before = scratch()
        try:
            Points.insert(SAMPLE, doc.Name)
            pts = doc.Objects[0]
            self.assertTrue(body.is_points(pts))
            opts = cli.Options(units="cm", up="y", patch_size_mm=FAST_PATCH_SIZE_MM)
            b = body.import_points(doc, pts, opts, binary=binary())
            self.assertEqual(scratch(), before, "the temporary scan was left behind")
            self.assertIs(b.SourcePoints, pts)
            self.assertEqual(b.SourceScan, "")
            # Points are in the document's mm, Z up: the chosen units and axis do not apply.
            self.assertEqual(body.body_report(b).units_in, "mm")
            self.assertEqual(body.body_report(b).up_in, "z")
            direct = cli.reconstruct(binary(), SAMPLE, cli.Options(patch_size_mm=FAST_PATCH_SIZE_MM),
                                     formats=())
            shutil.rmtree(direct.workdir)
            r = body.body_report(b)
            # The same points and intensities as the PLY (written with repr), so the
            # same surface as the scan file itself.
            self.assertEqual(r.input_points, direct.report.input_points)
            self.assertEqual(r.patch_count, direct.report.patch_count)
            self.assertLess(rel(r.area_m2, direct.report.area_m2), 1e-6)
            self.assertTrue(b.Shape.isClosed())
            # Export writes the Points object's scan anew, and removes it again.
            out = body.export_body(b, os.path.join(tmp, "points.step"), binary=binary())
            self.assertEqual(len(Part.read(out).Faces), r.patch_count)
            self.assertEqual(scratch(), before)
            doc.removeObject(pts.Name)
            with self.assertRaisesRegex(cli.BodySkinError, "is gone"):
                body.export_body(b, os.path.join(tmp, "gone.step"), binary=binary())
        finally:
            App.closeDocument(doc.Name)
            shutil.rmtree(tmp, ignore_errors=True)


class BadScanTest(unittest.TestCase):
    def setUp(self):
        self.doc = App.newDocument("BadScan")
        self.doc.addObject("Part::Box", "Box")
        self.doc.recompute()
        self.before = self.state()
        self.tmp = tempfile.mkdtemp(prefix="bodyskin-fc-")

    def state(self):
        """What "unchanged" compares: every object's name, label, type and shape size."""
        return [(o.Name, o.Label, o.TypeId, len(o.Shape.Faces) if hasattr(o, "Shape") else -1)
                for o in self.doc.Objects]

    def tearDown(self):
        App.closeDocument(self.doc.Name)
        shutil.rmtree(self.tmp, ignore_errors=True)

    def write(self, name, text):
        path = os.path.join(self.tmp, name)
        with open(path, "w") as f:
            f.write(text)
        return path

    def assert_cli_error(self, scan, codes):
        with self.assertRaises(cli.CliError) as c:
            body.import_scan(self.doc, scan, cli.Options(), binary=binary())
        self.assertIn(c.exception.exit_code, codes)
        msg = str(c.exception)
        self.assertTrue(msg.startswith("error:"), msg)
        self.assertEqual(msg, cli.error_line(c.exception.stderr))  # the CLI's own line
        self.assertEqual(self.state(), self.before)
        return msg

    def test_empty_file(self):
        self.assert_cli_error(self.write("empty.xyz", ""), (3,))

    def test_a_few_random_points(self):
        import random
        rnd = random.Random(42)
        rows = "".join(f"{rnd.uniform(0, 500)} {rnd.uniform(0, 500)} {rnd.uniform(0, 1800)}\n"
                       for _ in range(40))
        self.assert_cli_error(self.write("few.xyz", rows), (3, 5))

    def test_missing_binary(self):
        with self.assertRaises(cli.BinaryNotFound):
            body.import_scan(self.doc, SAMPLE, cli.Options(),
                             binary=os.path.join(self.tmp, "no-bodyskin"))
        self.assertEqual(self.state(), self.before)

    def test_step_with_other_face_count_is_refused(self):
        # A STEP whose faces are not one per patch (here a box) must not be grouped.
        rec = cli.reconstruct(binary(), SAMPLE, cli.Options(patch_size_mm=FAST_PATCH_SIZE_MM),
                              formats=(".step",))
        try:
            Part.makeBox(10, 10, 10).exportStep(rec.outputs[0])
            with self.assertRaisesRegex(cli.BodySkinError, "face i = patch i does not hold"):
                body.load_reconstruction(self.doc, rec, SAMPLE, cli.Options())
        finally:
            shutil.rmtree(rec.workdir)
        self.assertEqual(self.state(), self.before)

    def test_malformed_report_leaves_document_unchanged(self):
        fake = os.path.join(self.tmp, "bodyskin")
        with open(fake, "w") as f:
            f.write("#!/bin/sh\nshift 2\nwhile [ $# -gt 0 ]; do case \"$1\" in\n"
                    "-o) echo x > \"$2\"; shift 2;; --report) echo '{\"area' > \"$2\"; "
                    "shift 2;; *) shift;; esac; done\n")
        os.chmod(fake, 0o755)
        with self.assertRaises(ReportError):
            body.import_scan(self.doc, SAMPLE, cli.Options(), binary=fake)
        self.assertEqual(self.state(), self.before)

    def test_failure_half_way_through_adding_the_body_removes_what_it_added(self):
        from unittest import mock
        real, calls = Part.Compound, []

        def compound(faces):  # the third segment object fails
            calls.append(1)
            if len(calls) == 3:
                raise RuntimeError("injected failure")
            return real(faces)
        with mock.patch.object(body.Part, "Compound", side_effect=compound):
            with self.assertRaisesRegex(RuntimeError, "injected"):
                body.import_scan(self.doc, SAMPLE, cli.Options(patch_size_mm=FAST_PATCH_SIZE_MM),
                                 binary=binary())
        self.assertEqual(len(calls), 3)
        self.assertEqual(self.state(), self.before)
