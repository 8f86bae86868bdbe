#!/usr/bin/env python3
"""The README's reliability table: how many tests check each promise, counted from the
build's own test list (`ctest -N`), so the figures cannot drift from the tests.

  tools/reliability_counts.py BUILD_DIR            print the table (Markdown)
  tools/reliability_counts.py BUILD_DIR --check README.md
                                                   exit 1 if the README's table differs

A test counts once, in the first category whose pattern matches its name.
"""
import re
import subprocess
import sys

CATEGORIES = [
    ("Bad scan files through `reconstruct`, `info` and `batch` (corpus)",
     r"^Cases/Corpus\..*/(files|gen)_"),
    ("Bad batch manifests (corpus)", r"^Cases/Corpus\..*/manifest"),
    ("Readers' errors: truncated, corrupt, huge counts, unknown formats",
     r"^(PlyReaderErrors|PcdReaderErrors|TextReaderErrors|StlPointsErrors|ObjPointsErrors|ReadMeshErrors"
     r"|ReadScanRobustness)\.|^DetectFormat\.(UnknownBinary|MissingDirectory|UnreadableFile)"),
    ("No file destroyed: outputs never an input, written whole and together",
     r"^(AtomicOutput|AtomicPath|OutputSet|ChildJob)\.|^Cli\.(AnOutput|AnUnwritable|OutputIn)"
     r"|^BatchCli\.NeverRemoves"),
    ("Signals, killed workers and limits", r"^TempRegistry\.|^Cli\.Sigterm"
     r"|^BatchCli\.(TwelveScans|WorkerLimits)"),
    ("Batch resume, ids and summaries",
     r"^BatchCli\.(ResumeKeys|AGltfWithout|AFolderLeavesOut|UsageAndInput)|^JobList\."
     r"|^Summary\.|^ScanResult\.|^Shards\."),
    ("Option values: NaN, infinities, ranges, unknown options",
     r"^Cli\.(NanAndInfinity|BadOptionValue|BadPatchLists|UnknownOption|UnknownOutputExtension"
     r"|ATooFineTolerance|NoSubcommand)"),
    ("Special files (FIFOs) and missing inputs",
     r"^(Cli|BatchCli|JobList)\.AFifo|^Cli\.(Missing|ReconstructOfAMissing)"),
    ("File names that are not UTF-8", r"^JsonText\.|^Cli\.NonUtf8"),
    ("Wrong figures refused or warned: intensities, non-bodies, plausibility",
     r"^Clean\.(NonFinite|OneWild|StagesThatRemove|TooFew|Empty|Degenerate)|^CleanIntensity\."
     r"|^SegmentFails\.|^Plausibility\.|^Reconstruct\.(BoxIsNot|SphereIsNot|EmptyScan)"),
    ("Failed runs leave evidence: the report's error and figures, the stages' debug files",
     r"^(FailedRun|ReconstructFailure)\."),
    ("Dense and tall scans: outliers and walls removed at any density, booths for 2.5 m",
     r"^Clean\.(DenseScan|TallBodies|WallNextToTheHands)|^CleanProximity\.OutliersOfADense"
     r"|^Reconstruct\.(TallBodies|ThinSlicesOfADense)|^BodyLineScanner\.BoothGrows"
     r"|^CylinderField\.OutliersOfADense"),
    ("Fuzz targets: seeds and found crashes replayed", r"^Targets/FuzzReplay\."),
]

BEGIN = "<!-- reliability-counts: tools/reliability_counts.py -->"
END = "<!-- /reliability-counts -->"


def test_names(build_dir):
    out = subprocess.run(["ctest", "--test-dir", build_dir, "-N"], check=True,
                         capture_output=True, text=True).stdout
    return [m.group(1).split("  #")[0].strip()
            for m in re.finditer(r"^\s*Test\s+#\d+: (.*)$", out, re.M)]


def table(names):
    counts = [0] * len(CATEGORIES)
    for name in names:
        for i, (_, pattern) in enumerate(CATEGORIES):
            if re.search(pattern, name):
                counts[i] += 1
                break
    empty = [CATEGORIES[i][0] for i, n in enumerate(counts) if n == 0]
    if empty:
        sys.exit("error: reliability_counts: no test matches " + "; ".join(empty))
    rows = ["| what is checked | tests |", "|---|---|"]
    rows += [f"| {title} | {n} |" for (title, _), n in zip(CATEGORIES, counts)]
    rows.append(f"| in all | {sum(counts)} |")
    return "\n".join(rows)


def main():
    if len(sys.argv) not in (2, 4) or (len(sys.argv) == 4 and sys.argv[2] != "--check"):
        sys.exit(__doc__)
    got = table(test_names(sys.argv[1]))
    if len(sys.argv) == 2:
        print(got)
        return
    text = open(sys.argv[3], encoding="utf-8").read()
    m = re.search(re.escape(BEGIN) + r"\n(.*?)\n" + re.escape(END), text, re.S)
    if not m:
        sys.exit(f"error: {sys.argv[3]}: no table between {BEGIN} and {END}")
    if m.group(1) != got:
        sys.exit(f"error: {sys.argv[3]}: the reliability table is out of date; "
                 f"tools/reliability_counts.py {sys.argv[1]} prints:\n{got}")


if __name__ == "__main__":
    main()
