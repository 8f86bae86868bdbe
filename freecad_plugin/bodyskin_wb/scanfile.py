"""Points written as a scan file the CLI reads. No FreeCAD imports."""

from typing import Iterable, Optional, Sequence


def write_xyz(points: Iterable[Sequence[float]], path: str,
              intensity: Optional[Sequence[float]] = None) -> int:
    """Writes `points` (x, y, z in the document's units, mm) one per line as "x y z"
    with full precision (repr), and the intensity as a fourth column when given (the
    CLI's text reader: column 3 is the intensity). Returns the number written; raises
    ValueError if there are none or the intensities do not match the points."""
    points = list(points)
    if not points:
        raise ValueError("the Points object has no points")
    if intensity is not None and len(intensity) != len(points):
        raise ValueError(f"{len(intensity)} intensities for {len(points)} points")
    with open(path, "w", encoding="ascii") as f:
        for n, p in enumerate(points):
            line = f"{float(p[0])!r} {float(p[1])!r} {float(p[2])!r}"
            if intensity is not None:
                line += f" {float(intensity[n])!r}"
            f.write(line + "\n")
    return len(points)


def file_filter() -> str:
    """A Qt file-dialog filter of every scan format the CLI reads."""
    from .cli import SCAN_EXTENSIONS
    pats = " ".join("*" + e for e in SCAN_EXTENSIONS)
    return f"Body scans ({pats});;PLY (*.ply);;PCD (*.pcd);;" \
           f"Point columns (*.xyz *.asc *.pts *.csv *.txt);;OBJ (*.obj);;STL (*.stl);;All files (*)"
