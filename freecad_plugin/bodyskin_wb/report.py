"""The report JSON of `bodyskin reconstruct --report`, read and checked.

No FreeCAD imports: plain Python tests cover this module.
"""

import json
import math
from dataclasses import dataclass, field
from typing import Dict, List, Optional

from . import SEGMENTS


class ReportError(Exception):
    """The report is missing, not JSON, or a key is absent or of the wrong type."""


@dataclass
class SegmentFigures:
    area_m2: float
    volume_m3: Optional[float]  # None when the CLI does not report it


@dataclass
class Selection:
    """The part written with --patches: its patches and their area."""
    patches: List[int]
    area_m2: float


@dataclass
class Report:
    area_m2: float
    volume_m3: float
    patch_count: int
    watertight: bool
    g1_max_deg: float
    segments: Dict[str, SegmentFigures]
    patch_segments: Optional[List[str]]  # one segment name per patch, in patch order
    units_in: str
    up_in: str
    input_points: int
    body_points: int
    timings_ms: Dict[str, float]
    raw: dict = field(repr=False, default_factory=dict)
    selection: Optional[Selection] = None  # only when written with --patches

    @property
    def area_mm2(self) -> float:
        return self.area_m2 * 1e6

    @property
    def volume_mm3(self) -> float:
        return self.volume_m3 * 1e9


def _number(obj, key, where, positive=False):
    if key not in obj:
        raise ReportError(f"report: '{where}{key}' is missing")
    v = obj[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ReportError(f"report: '{where}{key}' is not a finite number: {v!r}")
    if positive and v <= 0:
        raise ReportError(f"report: '{where}{key}' is not positive: {v!r}")
    return float(v)


def _integer(obj, key, minimum=0):
    v = obj.get(key)
    if isinstance(v, bool) or not isinstance(v, int) or v < minimum:
        raise ReportError(f"report: '{key}' is not an integer >= {minimum}: {v!r}")
    return v


def _string(obj, key):
    v = obj.get(key)
    if not isinstance(v, str):
        raise ReportError(f"report: '{key}' is not a string: {v!r}")
    return v


def parse_report(text: str) -> Report:
    """Parses and checks a report. Raises ReportError naming the first bad key."""
    try:
        obj = json.loads(text)
    except ValueError as e:
        raise ReportError(f"report: not valid JSON ({e})") from None
    if not isinstance(obj, dict):
        raise ReportError("report: not a JSON object")

    segs = obj.get("segments")
    if not isinstance(segs, dict):
        raise ReportError("report: 'segments' is not an object")
    segments = {}
    for name in SEGMENTS:
        s = segs.get(name)
        if not isinstance(s, dict):
            raise ReportError(f"report: segment '{name}' is missing")
        where = f"segments.{name}."
        vol = _number(s, "volume_m3", where) if "volume_m3" in s else None
        segments[name] = SegmentFigures(_number(s, "area_m2", where, positive=True), vol)

    patch_count = _integer(obj, "patch_count", minimum=1)
    patch_segments = obj.get("patch_segments")
    if patch_segments is not None:
        if not isinstance(patch_segments, list) or len(patch_segments) != patch_count:
            n = len(patch_segments) if isinstance(patch_segments, list) else patch_segments
            raise ReportError(
                f"report: 'patch_segments' has {n!r} entries, 'patch_count' is {patch_count}")
        for i, name in enumerate(patch_segments):
            if name not in segments:
                raise ReportError(f"report: 'patch_segments[{i}]' is not a segment: {name!r}")

    watertight = obj.get("watertight")
    if not isinstance(watertight, bool):
        raise ReportError(f"report: 'watertight' is not a boolean: {watertight!r}")
    timings = obj.get("timings_ms", {})
    if not isinstance(timings, dict):
        raise ReportError("report: 'timings_ms' is not an object")

    selection = None
    if "selection" in obj:
        sel = obj["selection"]
        if not isinstance(sel, dict):
            raise ReportError("report: 'selection' is not an object")
        patches = sel.get("patches")
        if (not isinstance(patches, list) or not patches or
                not all(isinstance(p, int) and not isinstance(p, bool) and 0 <= p < patch_count
                        for p in patches)):
            raise ReportError(f"report: 'selection.patches' is not a list of patch indices "
                              f"below {patch_count}")
        selection = Selection(patches, _number(sel, "area_m2", "selection.", positive=True))

    return Report(
        area_m2=_number(obj, "area_m2", "", positive=True),
        volume_m3=_number(obj, "volume_m3", "", positive=True),
        patch_count=patch_count,
        watertight=watertight,
        g1_max_deg=_number(obj, "g1_max_deg", ""),
        segments=segments,
        patch_segments=patch_segments,
        units_in=_string(obj, "units_in"),
        up_in=_string(obj, "up_in"),
        input_points=_integer(obj, "input_points"),
        body_points=_integer(obj, "body_points"),
        timings_ms={k: float(v) for k, v in timings.items()},
        raw=obj,
        selection=selection,
    )


def read_report(path: str) -> Report:
    """Reads and checks the report at `path` (ReportError when missing or bad)."""
    try:
        with open(path, "r", encoding="utf-8") as f:
            text = f.read()
    except OSError as e:
        raise ReportError(f"report: cannot read {path}: {e.strerror}") from None
    return parse_report(text)


def summary_lines(report: Report) -> List[str]:
    """Human-readable lines for the Report view and the Measure panel."""
    lines = [
        f"area {report.area_m2:.4f} m2, volume {report.volume_m3 * 1000:.2f} L, "
        f"{report.patch_count} patches, watertight {'yes' if report.watertight else 'NO'}, "
        f"G1 max {report.g1_max_deg:.3g} deg"
    ]
    for name in SEGMENTS:
        s = report.segments[name]
        vol = f", volume {s.volume_m3 * 1000:.2f} L" if s.volume_m3 is not None else ""
        lines.append(f"  {name:<10} area {s.area_m2:.4f} m2{vol}")
    return lines
