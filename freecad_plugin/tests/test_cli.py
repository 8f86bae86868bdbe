"""Plain-Python tests of the CLI runner and the report parser (no FreeCAD).

    /usr/bin/python3 -m unittest discover -s freecad_plugin/tests -p 'test_*.py'

Fake binaries (small shell scripts) stand for the CLI's failure modes; the tests at the
end run the real CLI when BODYSKIN_CLI names it (ctest sets it).
"""

import json
import os
import shutil
import stat
import sys
import tempfile
import textwrap
import threading
import time
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from bodyskin_wb import SEGMENTS, cli  # noqa: E402
from bodyskin_wb.report import ReportError, parse_report, read_report  # noqa: E402

SAMPLE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "samples",
                      "neutral_scan.ply")
# The report's JSON Schema (src/report/report.schema.json), which the C++ tests check the
# CLI's reports against too, and a real report of the sample at 80 mm patches.
SCHEMA = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "src", "report",
                      "report.schema.json")
SAMPLE_REPORT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data",
                             "sample_report.json")


def schema_errors(report):
    """The schema's complaints about `report` (a dict), one line each; [] when valid."""
    import jsonschema  # Debian's python3-jsonschema (tools/install-deps.sh)
    with open(SCHEMA) as f:
        validator = jsonschema.Draft202012Validator(json.load(f))
    return [f"{'/'.join(str(p) for p in e.absolute_path)}: {e.message}"
            for e in validator.iter_errors(report)]


def valid_report(**overrides):
    """The sample's real report with small round figures in place of its own (a report the
    schema takes), and `overrides` on top."""
    with open(SAMPLE_REPORT) as f:
        r = json.load(f)
    for i, n in enumerate(SEGMENTS):
        r["segments"][n].update({"area_m2": 0.1 + i / 100, "volume_m3": 0.01})
    r.update({"area_m2": 1.5, "volume_m3": 0.06, "patch_count": 6, "watertight": True,
              "g1_max_deg": 1e-9, "patch_segments": list(SEGMENTS), "units_in": "mm",
              "up_in": "z", "input_points": 100, "body_points": 80,
              "timings_ms": {"read": 1.5}})
    r.update(overrides)
    return r


class ReportSchemaTest(unittest.TestCase):
    def test_the_fixtures_are_reports_the_schema_takes(self):
        with open(SAMPLE_REPORT) as f:
            self.assertEqual(schema_errors(json.load(f)), [])
        self.assertEqual(schema_errors(valid_report()), [])
        sel = valid_report(selection={"patches": [0, 5], "patch_count": 2, "area_m2": 0.2,
                                      "segment_area_m2": {n: 0.0 for n in SEGMENTS}})
        self.assertEqual(schema_errors(sel), [])

    def test_the_schema_refuses_what_the_parser_refuses(self):
        r = valid_report()
        del r["area_m2"]
        self.assertTrue(schema_errors(r))
        self.assertTrue(schema_errors(valid_report(volume_m3="big")))
        self.assertTrue(schema_errors(valid_report(watertight="yes")))
        self.assertTrue(schema_errors(valid_report(area_m2=-1.0)))

    def test_the_patch_size_range_is_the_schemas(self):
        with open(SCHEMA) as f:
            p = json.load(f)["properties"]["patch_size_mm"]
        self.assertEqual(cli.PATCH_SIZE_RANGE_MM, (p["minimum"], p["maximum"]))


class ReportParserTest(unittest.TestCase):
    def test_valid_report_is_read_with_its_figures(self):
        r = parse_report(json.dumps(valid_report()))
        self.assertEqual(r.area_m2, 1.5)
        self.assertEqual(r.volume_mm3, 0.06 * 1e9)
        self.assertEqual(r.patch_count, 6)
        self.assertEqual(r.segments["torso"].area_m2, 0.11)
        self.assertEqual(r.patch_segments, list(SEGMENTS))

    def test_not_json(self):
        with self.assertRaisesRegex(ReportError, "not valid JSON"):
            parse_report('{"area_m2": 1.5,')

    def test_not_an_object(self):
        with self.assertRaisesRegex(ReportError, "not a JSON object"):
            parse_report("[1, 2]")

    def test_missing_area(self):
        r = valid_report()
        del r["area_m2"]
        with self.assertRaisesRegex(ReportError, "'area_m2' is missing"):
            parse_report(json.dumps(r))

    def test_volume_not_a_number(self):
        with self.assertRaisesRegex(ReportError, "'volume_m3' is not a finite number"):
            parse_report(json.dumps(valid_report(volume_m3="big")))

    def test_negative_area(self):
        with self.assertRaisesRegex(ReportError, "'area_m2' is not positive"):
            parse_report(json.dumps(valid_report(area_m2=-1.0)))

    def test_missing_segment(self):
        r = valid_report()
        del r["segments"]["left_leg"]
        with self.assertRaisesRegex(ReportError, "segment 'left_leg' is missing"):
            parse_report(json.dumps(r))

    def test_segment_area_missing(self):
        r = valid_report()
        del r["segments"]["head"]["area_m2"]
        with self.assertRaisesRegex(ReportError, "'segments.head.area_m2' is missing"):
            parse_report(json.dumps(r))

    def test_segment_volume_is_optional(self):
        r = valid_report()
        del r["segments"]["head"]["volume_m3"]
        self.assertIsNone(parse_report(json.dumps(r)).segments["head"].volume_m3)

    def test_patch_segments_length_must_equal_patch_count(self):
        with self.assertRaisesRegex(ReportError, "'patch_segments' has 6 entries.*is 7"):
            parse_report(json.dumps(valid_report(patch_count=7)))

    def test_patch_segments_names_a_known_segment(self):
        r = valid_report(patch_segments=["head"] * 5 + ["neck"])
        with self.assertRaisesRegex(ReportError, r"'patch_segments\[5\]'.*'neck'"):
            parse_report(json.dumps(r))

    def test_selection_is_read_and_checked(self):
        r = parse_report(json.dumps(valid_report(selection={"patches": [0, 5], "area_m2": 0.2})))
        self.assertEqual((r.selection.patches, r.selection.area_m2), ([0, 5], 0.2))
        self.assertIsNone(parse_report(json.dumps(valid_report())).selection)
        for bad in ({"patches": [0, 6], "area_m2": 0.2}, {"patches": [], "area_m2": 0.2},
                    {"patches": [1]}, [1, 2]):
            with self.assertRaisesRegex(ReportError, "selection"):
                parse_report(json.dumps(valid_report(selection=bad)))

    def test_watertight_must_be_bool(self):
        with self.assertRaisesRegex(ReportError, "'watertight' is not a boolean"):
            parse_report(json.dumps(valid_report(watertight="yes")))

    def test_missing_file(self):
        with self.assertRaisesRegex(ReportError, "cannot read"):
            read_report("/nonexistent/report.json")


class ProgressParserTest(unittest.TestCase):
    STDERR = ("  read                         ...       18 ms\n"
              "  clean                        ...       13 ms\n"
              "axes: units mm (auto, extent along up 2097 mm), up z\n"
              "  grid                         ...        6 ms\n"
              "  join                         ...        2 ms\n")

    def events(self, chunks):
        p = cli.ProgressParser()
        out = []
        for c in chunks:
            out += p.feed(c)
        return out + p.flush()

    def expected(self):
        return [("begin", "read", None), ("end", "read", 18.0),
                ("begin", "clean", None), ("end", "clean", 13.0),
                ("message", "axes: units mm (auto, extent along up 2097 mm), up z", None),
                ("begin", "grid", None), ("end", "grid", 6.0),
                ("begin", "join", None), ("end", "join", 2.0)]

    def test_whole_text(self):
        got = [(e.kind, e.text, e.ms) for e in self.events([self.STDERR])]
        self.assertEqual(got, self.expected())

    def test_one_character_at_a_time(self):
        got = [(e.kind, e.text, e.ms) for e in self.events(list(self.STDERR))]
        self.assertEqual(got, self.expected())

    def test_begin_is_seen_before_the_line_ends(self):
        p = cli.ProgressParser()
        evs = p.feed("  patch                        ...")
        self.assertEqual([(e.kind, e.text) for e in evs], [("begin", "patch")])
        self.assertEqual([(e.kind, e.ms) for e in p.feed("  21 ms\n")], [("end", 21.0)])

    def test_error_line(self):
        self.assertEqual(cli.error_line("  read ...\nerror: scan.ply: line 3: bad\n"),
                         "error: scan.ply: line 3: bad")
        self.assertIsNone(cli.error_line("warning: x\n"))


class ArgsTest(unittest.TestCase):
    def test_all_options(self):
        o = cli.Options(units="cm", up="y", patch_size_mm=50)
        args = cli.reconstruct_args("/b/bodyskin", "s.ply", ["a.step", "a.stl"], "r.json", o)
        self.assertEqual(args, ["/b/bodyskin", "reconstruct", "s.ply", "-o", "a.step", "-o",
                                "a.stl", "--report", "r.json", "--units", "cm", "--up", "y",
                                "--patch-size", "50.0", "-v"])

    def test_default_patch_size_is_left_to_the_cli(self):
        args = cli.reconstruct_args("b", "s.ply", [], "r.json", cli.Options(), verbose=False)
        self.assertNotIn("--patch-size", args)
        self.assertNotIn("-v", args)

    def test_bad_values(self):
        for o in (cli.Options(units="inch"), cli.Options(up="x"),
                  cli.Options(patch_size_mm=2.0)):
            with self.assertRaises(ValueError):
                cli.reconstruct_args("b", "s.ply", ["a.step"], None, o)
        with self.assertRaisesRegex(ValueError, "unknown output format"):
            cli.reconstruct_args("b", "s.ply", ["a.dwg"], None, cli.Options())

    def test_patches_and_transform(self):
        t = [1.0, 0, 0, 10, 0, 1, 0, 20, 0, 0, 1, 30]
        args = cli.reconstruct_args("b", "s.ply", ["a.glb"], None, cli.Options(),
                                    verbose=False, patches=[7, 0, 1, 2, 2, 9, 10], transform=t)
        self.assertEqual(args[args.index("--patches") + 1], "0-2,7,9-10")
        self.assertEqual(args[args.index("--transform") + 1],
                         "1.0,0.0,0.0,10.0,0.0,1.0,0.0,20.0,0.0,0.0,1.0,30.0")
        self.assertEqual(cli.patch_list([5]), "5")
        for bad in ([], [-1, 2]):
            with self.assertRaises(ValueError):
                cli.patch_list(bad)
        with self.assertRaisesRegex(ValueError, "12 numbers"):
            cli.reconstruct_args("b", "s.ply", ["a.step"], None, cli.Options(), transform=[1, 2])

    def test_paths_with_spaces_are_single_arguments(self):
        args = cli.reconstruct_args("b", "my scan.ply", ["out dir/a.step"], None, cli.Options())
        self.assertIn("my scan.ply", args)
        self.assertIn("out dir/a.step", args)


class FakeBinary:
    """A shell script standing in for bodyskin; `body` is its shell code."""

    def __init__(self, tmp, body, name="bodyskin"):
        self.path = os.path.join(tmp, name)
        with open(self.path, "w") as f:
            f.write("#!/bin/sh\n" + textwrap.dedent(body))
        os.chmod(self.path, os.stat(self.path).st_mode | stat.S_IXUSR)


# A fake that writes every -o file and the report like the real CLI (args in order).
WRITES_OUTPUTS = r"""
shift; shift
while [ $# -gt 0 ]; do
  case "$1" in
    -o) echo solid > "$2"; shift 2;;
    --report) cat "$REPORT_SRC" > "$2"; shift 2;;
    *) shift;;
  esac
done
printf '  read                         ...' >&2
printf '       18 ms\n' >&2
"""


class RunnerTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="bodyskin-test-")
        self.addCleanup(shutil.rmtree, self.tmp, True)
        self.scan = os.path.join(self.tmp, "scan.xyz")
        with open(self.scan, "w") as f:
            f.write("0 0 0\n")

    def set_env(self, name, value):
        """Sets an environment variable for this test only."""
        old = os.environ.get(name)
        os.environ[name] = value
        self.addCleanup(lambda: os.environ.pop(name) if old is None
                        else os.environ.__setitem__(name, old))

    def test_missing_binary(self):
        with self.assertRaisesRegex(cli.BinaryNotFound, "cannot run"):
            cli.run([os.path.join(self.tmp, "no-such-bodyskin"), "--help"])

    def test_binary_not_executable(self):
        path = os.path.join(self.tmp, "bodyskin")
        open(path, "w").close()
        with self.assertRaises(cli.BinaryNotFound):
            cli.run([path])

    def test_find_binary_preference_must_exist(self):
        with self.assertRaisesRegex(cli.BinaryNotFound, "preferences"):
            cli.find_binary(preferred=os.path.join(self.tmp, "nope"))

    def test_find_binary_nowhere(self):
        with self.assertRaisesRegex(cli.BinaryNotFound, "not found"):
            cli.find_binary(env={"PATH": self.tmp}, plugin_dir=os.path.join(self.tmp, "p"))

    def assert_found_beside(self, plugin_rel, binary_rel):
        """A plugin at tmp/plugin_rel (PATH empty) finds the binary in tmp/binary_rel."""
        plugin = os.path.join(self.tmp, *plugin_rel.split("/"))
        bindir = os.path.join(self.tmp, *binary_rel.split("/"))
        os.makedirs(plugin)
        os.makedirs(bindir)
        binary = FakeBinary(bindir, "exit 0\n")
        self.assertEqual(cli.find_binary(env={"PATH": "/nonexistent"}, plugin_dir=plugin),
                         binary.path)

    def test_find_binary_on_path_and_in_build_tree(self):
        fake = FakeBinary(self.tmp, "exit 0\n")
        self.assertEqual(cli.find_binary(env={"PATH": self.tmp}), fake.path)
        self.assert_found_beside("src/freecad_plugin", "src/build-x")

    def test_find_binary_in_the_install_prefix(self):
        # cmake --install: PREFIX/share/freecad/Mod/BodySkin and PREFIX/bin/bodyskin.
        self.assert_found_beside("usr/share/freecad/Mod/BodySkin", "usr/bin")

    def test_nonzero_exit_carries_the_error_line(self):
        fake = FakeBinary(self.tmp, """
            echo '  read                         ...' >&2
            echo 'error: scan.xyz: line 1: 3 columns expected' >&2
            exit 3
        """)
        with self.assertRaises(cli.CliError) as c:
            cli.reconstruct(fake.path, self.scan, cli.Options())
        self.assertEqual(c.exception.exit_code, 3)
        self.assertEqual(str(c.exception), "error: scan.xyz: line 1: 3 columns expected")

    def test_nonzero_exit_without_error_line(self):
        fake = FakeBinary(self.tmp, "echo 'Segmentation fault' >&2\nexit 139\n")
        with self.assertRaisesRegex(cli.CliError, "exited with code 139.*Segmentation fault"):
            cli.run([fake.path])

    def test_failure_leaves_no_workdir(self):
        fake = FakeBinary(self.tmp, "echo 'error: no' >&2\nexit 5\n")
        private = os.path.join(self.tmp, "tmp")  # not the shared /tmp: tests run in parallel
        os.mkdir(private)
        saved, tempfile.tempdir = tempfile.tempdir, private
        try:
            with self.assertRaises(cli.CliError):
                cli.reconstruct(fake.path, self.scan, cli.Options())
        finally:
            tempfile.tempdir = saved
        self.assertEqual(os.listdir(private), [])

    def test_success_reads_report_and_outputs(self):
        src = os.path.join(self.tmp, "src.json")
        with open(src, "w") as f:
            json.dump(valid_report(), f)
        fake = FakeBinary(self.tmp, WRITES_OUTPUTS)
        self.set_env("REPORT_SRC", src)
        seen = []
        r = cli.reconstruct(fake.path, self.scan, cli.Options(), formats=(".step", ".stl"),
                            on_event=seen.append)
        self.addCleanup(shutil.rmtree, r.workdir, True)
        self.assertEqual([os.path.basename(o) for o in r.outputs], ["scan.step", "scan.stl"])
        self.assertTrue(all(os.path.isfile(o) for o in r.outputs))
        self.assertEqual(r.report.patch_count, 6)
        self.assertEqual([(e.kind, e.text) for e in seen], [("begin", "read"), ("end", "read")])

    def test_malformed_report(self):
        src = os.path.join(self.tmp, "src.json")
        with open(src, "w") as f:
            f.write('{"area_m2": 1.5, "volume')
        fake = FakeBinary(self.tmp, WRITES_OUTPUTS)
        self.set_env("REPORT_SRC", src)
        with self.assertRaisesRegex(ReportError, "not valid JSON"):
            cli.reconstruct(fake.path, self.scan, cli.Options())

    def test_exit_zero_without_output(self):
        fake = FakeBinary(self.tmp, "exit 0\n")
        with self.assertRaisesRegex(cli.CliError, "did not write"):
            cli.reconstruct(fake.path, self.scan, cli.Options())

    def test_cancel_terminates_the_process(self):
        marker = os.path.join(self.tmp, "finished")
        fake = FakeBinary(self.tmp, f"sleep 30\ntouch '{marker}'\n")
        cancel = threading.Event()
        threading.Timer(0.3, cancel.set).start()
        t0 = time.monotonic()
        with self.assertRaises(cli.Cancelled):
            cli.run([fake.path], cancel=cancel)
        self.assertLess(time.monotonic() - t0, 10)
        self.assertFalse(os.path.exists(marker))

    def test_missing_scan(self):
        fake = FakeBinary(self.tmp, "exit 0\n")
        with self.assertRaisesRegex(cli.CliError, "scan not found"):
            cli.reconstruct(fake.path, os.path.join(self.tmp, "none.ply"), cli.Options())


class ScanFileTest(unittest.TestCase):
    def tmpdir(self):
        d = tempfile.mkdtemp(prefix="bodyskin-test-")
        self.addCleanup(shutil.rmtree, d, True)
        return d

    def test_points_round_trip_exactly_with_intensity(self):
        from bodyskin_wb import scanfile
        path = os.path.join(self.tmpdir(), "p.xyz")
        pts = [(0.1, -2.5e-7, 1657.123456789), (1e6, 3.0, -4.0)]
        self.assertEqual(scanfile.write_xyz(pts, path, [0.25, 0.75]), 2)
        with open(path) as f:
            rows = [tuple(float(v) for v in line.split()) for line in f]
        self.assertEqual(rows, [p + (i,) for p, i in zip(pts, [0.25, 0.75])])

    def test_no_points_and_mismatched_intensity(self):
        from bodyskin_wb import scanfile
        path = os.path.join(self.tmpdir(), "p.xyz")
        with self.assertRaisesRegex(ValueError, "no points"):
            scanfile.write_xyz([], path)
        with self.assertRaisesRegex(ValueError, "1 intensities for 2 points"):
            scanfile.write_xyz([(0, 0, 0), (1, 1, 1)], path, [0.5])


@unittest.skipUnless(os.environ.get("BODYSKIN_CLI"), "BODYSKIN_CLI names the built CLI")
class RealCliTest(unittest.TestCase):
    def setUp(self):
        self.binary = os.environ["BODYSKIN_CLI"]
        self.tmp = tempfile.mkdtemp(prefix="bodyskin-test-")
        self.addCleanup(shutil.rmtree, self.tmp, True)

    def test_bad_scan_gives_the_cli_error_line(self):
        bad = os.path.join(self.tmp, "few.xyz")
        with open(bad, "w") as f:
            f.write("1 2 3\n4 5 6\n7 8 9\n")
        with self.assertRaises(cli.CliError) as c:
            cli.reconstruct(self.binary, bad, cli.Options(), formats=())
        self.assertIn(c.exception.exit_code, (3, 5))
        self.assertTrue(str(c.exception).startswith("error:"), str(c.exception))

    def test_real_cli_writes_the_selected_patches(self):
        r = cli.reconstruct(self.binary, SAMPLE, cli.Options(patch_size_mm=50),
                            formats=(".stl",), patches=[0, 1, 2, 10])
        try:
            self.assertEqual(r.report.selection.patches, [0, 1, 2, 10])
            self.assertLess(r.report.selection.area_m2, r.report.area_m2)
            with open(r.outputs[0], "rb") as f:
                f.seek(80)
                triangles = int.from_bytes(f.read(4), "little")
            self.assertGreater(triangles, 0)
        finally:
            shutil.rmtree(r.workdir)

    def test_sample_reports_every_stage(self):
        seen = []
        r = cli.reconstruct(self.binary, SAMPLE, cli.Options(patch_size_mm=50), formats=(),
                            on_event=seen.append)
        try:
            self.assertGreater(r.report.patch_count, 0)
            self.assertEqual(schema_errors(r.report.raw), [])
            ended = [e.text for e in seen if e.kind == "end"]
            for stage in cli.RECONSTRUCT_STAGES:
                self.assertIn(stage, ended)
        finally:
            shutil.rmtree(r.workdir)


if __name__ == "__main__":
    unittest.main()
