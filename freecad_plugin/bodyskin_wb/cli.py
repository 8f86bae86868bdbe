"""Runs the `bodyskin` command line: finds the binary, builds the arguments, runs the
process in the background with progress and cancel, and reads its report.

No FreeCAD imports: plain Python tests cover this module (tests/test_cli.py).
"""

import os
import re
import shutil
import subprocess
import tempfile
import threading
from dataclasses import dataclass, field
from typing import Callable, List, Optional

from .report import Report, read_report

UNITS = ("auto", "mm", "cm", "m")
UP_AXES = ("auto", "z", "y", "-y", "-z")
PATCH_SIZE_RANGE_MM = (5.0, 200.0)  # the CLI's --patch-size range
DEFAULT_PATCH_SIZE_MM = 25.0  # the CLI's default

# Every scan format the CLI reads (bodyskin reconstruct --help, SCAN).
SCAN_EXTENSIONS = (".ply", ".pcd", ".xyz", ".asc", ".pts", ".csv", ".txt", ".obj", ".stl")
# Every format the CLI writes (-o), by extension.
OUTPUT_EXTENSIONS = (".step", ".stp", ".iges", ".igs", ".glb", ".gltf", ".stl", ".obj")

# The pipeline stages `bodyskin reconstruct -v` reports, in order (src/cli Progress);
# used only to scale the progress bar, unknown stages are shown all the same.
RECONSTRUCT_STAGES = ("read", "axes", "clean", "segment", "grid", "join", "fit", "patch", "untangle", "measure")

# Exit codes (bodyskin --help).
EXIT_CODES = {
    0: "success",
    1: "internal error",
    2: "usage error",
    3: "input error",
    4: "output error",
    5: "reconstruction error",
}


class BodySkinError(Exception):
    """Any failure of a bodyskin run; str() is the line to show the user."""


class BinaryNotFound(BodySkinError):
    pass


class CliError(BodySkinError):
    """The CLI exited non-zero. `message` is its `error:` line (or a description)."""

    def __init__(self, exit_code: int, message: str, stderr: str):
        super().__init__(message)
        self.exit_code = exit_code
        self.message = message
        self.stderr = stderr


class Cancelled(BodySkinError):
    def __init__(self):
        super().__init__("cancelled")


@dataclass
class Options:
    """The options of one reconstruction (what the import dialog chooses)."""
    units: str = "auto"
    up: str = "auto"
    patch_size_mm: Optional[float] = None  # None: the CLI's default
    segments: List[str] = field(default_factory=list)  # segments to group; [] = all

    def validate(self):
        if self.units not in UNITS:
            raise ValueError(f"units must be one of {', '.join(UNITS)}: {self.units!r}")
        if self.up not in UP_AXES:
            raise ValueError(f"up must be one of {', '.join(UP_AXES)}: {self.up!r}")
        if self.patch_size_mm is not None:
            lo, hi = PATCH_SIZE_RANGE_MM
            if not lo <= float(self.patch_size_mm) <= hi:
                raise ValueError(f"patch size must be in [{lo:g}, {hi:g}] mm: "
                                 f"{self.patch_size_mm!r}")

    def to_dict(self) -> dict:
        return {"units": self.units, "up": self.up, "patch_size_mm": self.patch_size_mm,
                "segments": list(self.segments)}

    @staticmethod
    def from_dict(d: dict) -> "Options":
        return Options(units=d.get("units", "auto"), up=d.get("up", "auto"),
                       patch_size_mm=d.get("patch_size_mm"),
                       segments=list(d.get("segments", [])))


# ---------------------------------------------------------------- finding the binary

def _executable(path: str) -> bool:
    return os.path.isfile(path) and os.access(path, os.X_OK)


def binary_candidates(plugin_dir: str) -> List[str]:
    """Where the binary may be besides PATH, in order: next to the plugin, the install
    prefix's bin/ (plugin installed in PREFIX/share/freecad/Mod/BodySkin), the build tree
    (plugin_dir is freecad_plugin/ of a source checkout)."""
    plugin_dir = os.path.realpath(plugin_dir)
    parent = os.path.dirname(plugin_dir)
    prefix = plugin_dir
    for _ in ("BodySkin", "Mod", "freecad", "share"):
        prefix = os.path.dirname(prefix)
    out = [os.path.join(plugin_dir, "bodyskin"), os.path.join(plugin_dir, "bin", "bodyskin"),
           os.path.join(prefix, "bin", "bodyskin"), os.path.join(parent, "build", "bodyskin")]
    try:
        builds = sorted(d for d in os.listdir(parent) if d.startswith("build"))
    except OSError:
        builds = []
    out += [os.path.join(parent, d, "bodyskin") for d in builds if d != "build"]
    return out


def find_binary(preferred: str = "", plugin_dir: Optional[str] = None,
                env: Optional[dict] = None) -> str:
    """The bodyskin binary: `preferred` (the preference) when set, else $BODYSKIN_CLI,
    else PATH, else next to the plugin or in the build tree. Raises BinaryNotFound."""
    env = os.environ if env is None else env
    if preferred:
        if _executable(preferred):
            return preferred
        raise BinaryNotFound(f"error: the bodyskin binary set in the preferences is not an "
                             f"executable file: {preferred}")
    from_env = env.get("BODYSKIN_CLI", "")
    if from_env:
        if _executable(from_env):
            return from_env
        raise BinaryNotFound(f"error: BODYSKIN_CLI is not an executable file: {from_env}")
    on_path = shutil.which("bodyskin", path=env.get("PATH", os.defpath))
    if on_path:
        return on_path
    if plugin_dir is None:
        plugin_dir = os.path.dirname(os.path.dirname(os.path.realpath(__file__)))
    for c in binary_candidates(plugin_dir):
        if _executable(c):
            return c
    raise BinaryNotFound("error: the bodyskin binary was not found: set its path in "
                         "Preferences > BodySkin, put it on PATH or build it "
                         "(cmake --build build --target bodyskin)")


# ---------------------------------------------------------------- the command line

def patch_list(patches) -> str:
    """Patch indices as the CLI's --patches list: sorted, each once, runs as ranges
    ([0, 1, 2, 7] -> "0-2,7")."""
    idx = sorted(set(int(p) for p in patches))
    if not idx or idx[0] < 0:
        raise ValueError("patches: give one or more indices >= 0")
    runs, start = [], idx[0]
    for a, b in zip(idx, idx[1:] + [None]):
        if b != a + 1:
            runs.append(str(start) if start == a else f"{start}-{a}")
            start = b
    return ",".join(runs)


def reconstruct_args(binary: str, scan: str, outputs: List[str], report: Optional[str],
                     options: Options, verbose: bool = True, patches=None,
                     transform: Optional[List[float]] = None) -> List[str]:
    """The argument list of `bodyskin reconstruct` (no shell: paths need no quoting).
    `patches`: write only these patches (--patches); `transform`: 12 numbers, the rows of
    a rigid [R | t] applied to what is written (--transform)."""
    options.validate()
    if not outputs and not report:
        raise ValueError("nothing to write: give an output or a report")
    for o in outputs:
        if os.path.splitext(o)[1].lower() not in OUTPUT_EXTENSIONS:
            raise ValueError(f"unknown output format: {o} (one of "
                             f"{' '.join(OUTPUT_EXTENSIONS)})")
    args = [binary, "reconstruct", scan]
    for o in outputs:
        args += ["-o", o]
    if report:
        args += ["--report", report]
    args += ["--units", options.units, "--up", options.up]
    if options.patch_size_mm is not None:
        args += ["--patch-size", repr(float(options.patch_size_mm))]
    if patches is not None:
        args += ["--patches", patch_list(patches)]
    if transform is not None:
        if len(transform) != 12:
            raise ValueError(f"transform: 12 numbers (3 x 4, row-major), got {len(transform)}")
        args += ["--transform", ",".join(repr(float(x)) for x in transform)]
    if verbose:
        args.append("-v")
    return args


# ---------------------------------------------------------------- progress on stderr

@dataclass
class Event:
    kind: str  # "begin" (stage started), "end" (stage done, ms), "message" (other line)
    text: str
    ms: Optional[float] = None


# "  clean                        ...       13 ms" (Progress::begin, then Progress::end)
_BEGIN = re.compile(r"^  (\S.*?)\s*\.\.\.(.*)$")
_END = re.compile(r"^\s*(\d+(?:\.\d+)?) ms\s*$")


class ProgressParser:
    """Turns the CLI's stderr, fed in chunks of any size, into Events. A stage's
    "begin" comes as soon as its "  name ..." is seen, before the line is complete."""

    def __init__(self):
        self._buf = ""
        self._stage = None  # the stage begun and not yet ended

    def feed(self, text: str) -> List[Event]:
        events = []
        self._buf += text
        while True:
            if self._stage is None:
                m = _BEGIN.match(self._buf.split("\n", 1)[0])
                if m:
                    self._stage = m.group(1)
                    events.append(Event("begin", self._stage))
                    self._buf = self._buf[m.end(1):].lstrip(" ")[3:]  # drop the "..."
                    continue
            if "\n" not in self._buf:
                break
            line, self._buf = self._buf.split("\n", 1)
            if self._stage is not None:
                m = _END.match(line)
                if m:
                    events.append(Event("end", self._stage, float(m.group(1))))
                    self._stage = None
                    continue
            if line.strip():
                events.append(Event("message", line.strip()))
        return events

    def flush(self) -> List[Event]:
        rest, self._buf = self._buf.strip(), ""
        return [Event("message", rest)] if rest else []


def error_line(stderr: str) -> Optional[str]:
    """The CLI's `error:` line (DESIGN.md: one line on stderr starting `error:`)."""
    for line in stderr.splitlines():
        line = line.strip()
        if line.startswith("error:"):
            return line
    return None


# ---------------------------------------------------------------- running it

@dataclass
class RunResult:
    args: List[str]
    stdout: str
    stderr: str
    events: List[Event]


def run(args: List[str], on_event: Optional[Callable[[Event], None]] = None,
        cancel: Optional[threading.Event] = None, timeout_s: Optional[float] = None,
        poll_s: float = 0.05) -> RunResult:
    """Runs `args`, calling `on_event` (from a reader thread) for each progress event.
    Setting `cancel` terminates the process and raises Cancelled. A non-zero exit raises
    CliError with the `error:` line; a binary that cannot be started, BinaryNotFound."""
    try:
        # Own process group on POSIX, so that cancel stops anything the binary started.
        proc = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, start_new_session=(os.name == "posix"))
    except (FileNotFoundError, PermissionError, NotADirectoryError) as e:
        raise BinaryNotFound(f"error: cannot run {args[0]}: {e.strerror}") from None
    except OSError as e:  # e.g. ENOEXEC: not a program
        raise BinaryNotFound(f"error: cannot run {args[0]}: {e.strerror}") from None

    parser = ProgressParser()
    events: List[Event] = []
    err_chunks: List[bytes] = []
    out_chunks: List[bytes] = []

    def emit(evs):
        for ev in evs:
            events.append(ev)
            if on_event is not None:
                on_event(ev)

    def read_stderr():
        fd = proc.stderr.fileno()
        while True:
            chunk = os.read(fd, 4096)
            if not chunk:
                break
            err_chunks.append(chunk)
            emit(parser.feed(chunk.decode("utf-8", "replace")))
        emit(parser.flush())

    def read_stdout():
        fd = proc.stdout.fileno()
        while True:
            chunk = os.read(fd, 65536)
            if not chunk:
                break
            out_chunks.append(chunk)

    readers = [threading.Thread(target=read_stderr, daemon=True),
               threading.Thread(target=read_stdout, daemon=True)]
    for t in readers:
        t.start()
    waited = 0.0
    try:
        while True:
            try:
                proc.wait(timeout=poll_s)
                break
            except subprocess.TimeoutExpired:
                waited += poll_s
            if cancel is not None and cancel.is_set():
                raise Cancelled()
            if timeout_s is not None and waited >= timeout_s:
                raise CliError(-1, f"error: bodyskin did not finish in {timeout_s:g} s", "")
    except BaseException:
        _stop(proc)
        raise
    finally:
        for t in readers:
            t.join(timeout=5)
        if not any(t.is_alive() for t in readers):  # closing under a reader would block
            proc.stdout.close()
            proc.stderr.close()

    stderr = b"".join(err_chunks).decode("utf-8", "replace")
    stdout = b"".join(out_chunks).decode("utf-8", "replace")
    if proc.returncode != 0:
        line = error_line(stderr)
        if line is None:
            what = (f"was killed by signal {-proc.returncode}" if proc.returncode < 0 else
                    f"exited with code {proc.returncode} "
                    f"({EXIT_CODES.get(proc.returncode, 'unknown')})")
            tail = stderr.strip().splitlines()[-1:] or ["no message"]
            line = f"error: bodyskin {what}: {tail[0]}"
        raise CliError(proc.returncode, line, stderr)
    return RunResult(args, stdout, stderr, events)


def _stop(proc):
    """Terminates the process (and its group on POSIX), killing it after 5 s."""
    def signal_all(sig):
        try:
            if os.name == "posix":
                os.killpg(proc.pid, sig)
            else:
                proc.terminate()
        except (ProcessLookupError, PermissionError):
            pass
    import signal
    signal_all(signal.SIGTERM)
    try:
        proc.wait(timeout=5)
    except subprocess.TimeoutExpired:
        signal_all(getattr(signal, "SIGKILL", signal.SIGTERM))
        proc.wait()


@dataclass
class Reconstruction:
    """What a successful reconstruction left in `workdir` (the caller removes it)."""
    workdir: str
    outputs: List[str]
    report: Report
    result: RunResult


def reconstruct(binary: str, scan: str, options: Options, formats=(".step",),
                on_event=None, cancel=None, workdir: Optional[str] = None,
                timeout_s: Optional[float] = None, patches=None,
                transform: Optional[List[float]] = None) -> Reconstruction:
    """Runs `bodyskin reconstruct` on `scan`, writing one output per format and the
    report into `workdir` (a new temporary folder when None, removed on failure);
    `patches` and `transform` as in reconstruct_args."""
    if not os.path.isfile(scan):
        raise CliError(3, f"error: scan not found: {scan}", "")
    own = workdir is None
    if own:
        workdir = tempfile.mkdtemp(prefix="bodyskin-")
    try:
        stem = os.path.splitext(os.path.basename(scan))[0] or "body"
        outputs = [os.path.join(workdir, stem + ext) for ext in formats]
        report_path = os.path.join(workdir, stem + ".report.json")
        args = reconstruct_args(binary, scan, outputs, report_path, options,
                                patches=patches, transform=transform)
        result = run(args, on_event=on_event, cancel=cancel, timeout_s=timeout_s)
        for o in outputs:
            if not os.path.isfile(o):
                raise CliError(0, f"error: bodyskin exited 0 but did not write {o}",
                               result.stderr)
        report = read_report(report_path)
        return Reconstruction(workdir, outputs, report, result)
    except BaseException:
        if own:
            shutil.rmtree(workdir, ignore_errors=True)
        raise
