"""Points written as a scan file the CLI reads. No FreeCAD imports."""

from typing import Iterable, Sequence


def write_xyz(points: Iterable[Sequence[float]], path: str) -> int:
    """Writes `points` (x, y, z in the document's units, mm) one per line as "x y z"
    with full precision (repr). Returns the number written; raises ValueError if none."""
    n = 0
    with open(path, "w", encoding="ascii") as f:
        for p in points:
            f.write(f"{float(p[0])!r} {float(p[1])!r} {float(p[2])!r}\n")
            n += 1
    if n == 0:
        raise ValueError("the Points object has no points")
    return n


def file_filter() -> str:
    """A Qt file-dialog filter of every scan format the CLI reads."""
    from .cli import SCAN_EXTENSIONS
    pats = " ".join("*" + e for e in SCAN_EXTENSIONS)
    return f"Body scans ({pats});;PLY (*.ply);;Point columns (*.xyz *.asc *.pts *.csv *.txt);;" \
           f"OBJ (*.obj);;STL (*.stl);;All files (*)"
