"""The body in the document: reconstruct a scan with the CLI, load its STEP as a solid
with per-segment faces, measure, export. FreeCAD App only (headless tests use it).

The STEP the CLI writes has one face per patch (`--faces patch`, the default) in patch
order, so face i of the solid is patch i and `report.patch_segments[i]` is its segment.
The importer checks that the face count equals `patch_count` and refuses the file when
it does not.
"""

import contextlib
import json
import os
import shutil
import tempfile

import FreeCAD as App
import Part

from . import SEGMENTS, cli, prefs, scanfile
from .cli import BodySkinError
from .report import Report, parse_report, summary_lines

GROUP = "BodySkin"

# Segment colours (RGB 0..1), for the body's faces and the segment objects.
SEGMENT_COLORS = {
    "head": (0.93, 0.76, 0.62),
    "torso": (0.55, 0.70, 0.90),
    "left_arm": (0.60, 0.85, 0.55),
    "right_arm": (0.95, 0.65, 0.45),
    "left_leg": (0.75, 0.60, 0.90),
    "right_leg": (0.95, 0.85, 0.45),
}


# ---------------------------------------------------------------- loading

def read_step_solid(step_path: str, report: Report):
    """The closed solid of the CLI's STEP, its faces in patch order. Raises
    BodySkinError when the face-per-patch order cannot hold."""
    shape = Part.read(step_path)
    if len(shape.Solids) == 1:
        solid = shape.Solids[0]
    elif not shape.Solids and len(shape.Shells) == 1:
        solid = Part.Solid(shape.Shells[0])
    else:
        raise BodySkinError(f"error: {os.path.basename(step_path)}: expected one solid, found "
                            f"{len(shape.Solids)} solids and {len(shape.Shells)} shells")
    n = len(solid.Faces)
    if n != report.patch_count:
        raise BodySkinError(
            f"error: {os.path.basename(step_path)} has {n} faces but the report "
            f"{report.patch_count} patches: face i = patch i does not hold, the faces "
            f"cannot be grouped by segment")
    return solid


def _add(obj, kind, name, doc, value, hidden=False):
    """A read-only property (attribute Prop_ReadOnly = 1) in the BodySkin group."""
    obj.addProperty(kind, name, GROUP, doc, 1)
    setattr(obj, name, value)
    if hidden:
        obj.setEditorMode(name, 2)


def _set_figures(obj, area_m2, volume_m3):
    _add(obj, "App::PropertyArea", "SurfaceArea", "Area from the bodyskin report",
         area_m2 * 1e6)
    if volume_m3 is not None:
        _add(obj, "App::PropertyVolume", "EnclosedVolume", "Volume from the bodyskin report",
             volume_m3 * 1e9)


def add_body(doc, solid, report: Report, scan: str, options: cli.Options, label=None,
             points=None):
    """Adds the body (a Part::Feature holding `solid`) and a group of one object per
    chosen segment to `doc`. Either all of them are added or none (on an exception the
    objects made so far are removed). Returns the body object. `points`: the Points
    object the body was made from (`scan` was its temporary scan file): the body links
    to it instead of keeping a scan path."""
    if report.patch_segments is None:
        raise BodySkinError("error: the report has no 'patch_segments': the faces cannot "
                            "be grouped by segment (a bodyskin older than the workbench?)")
    wanted = [s for s in SEGMENTS if not options.segments or s in options.segments]
    label = label or os.path.splitext(os.path.basename(scan))[0]
    faces = solid.Faces
    created = []
    try:
        body = doc.addObject("Part::Feature", "BodySkin")
        created.append(body)
        body.Label = label
        body.Shape = solid
        _set_figures(body, report.area_m2, report.volume_m3)
        _add(body, "App::PropertyInteger", "PatchCount", "Bicubic patches (= faces)",
             report.patch_count)
        _add(body, "App::PropertyBool", "Watertight", "Every patch edge shared",
             report.watertight)
        _add(body, "App::PropertyFloat", "G1MaxDeg", "Largest normal angle across shared "
             "edges, degrees", report.g1_max_deg)
        _add(body, "App::PropertyFile", "SourceScan", "The scan it was reconstructed from",
             "" if points is not None else os.path.abspath(scan))
        if points is not None:
            _add(body, "App::PropertyLink", "SourcePoints",
                 "The Points object it was reconstructed from", points)
        _add(body, "App::PropertyString", "Options", "bodyskin options used (JSON)",
             json.dumps(options.to_dict()))
        _add(body, "App::PropertyString", "Report", "The bodyskin report (JSON)",
             json.dumps(report.raw), hidden=True)
        _add(body, "App::PropertyStringList", "PatchSegments", "Segment of each face",
             list(report.patch_segments), hidden=True)

        group = doc.addObject("App::DocumentObjectGroup", "BodySkinSegments")
        created.append(group)
        group.Label = f"{label} segments"
        for name in wanted:
            idx = [i for i, s in enumerate(report.patch_segments) if s == name]
            seg = doc.addObject("Part::Feature", "BodySkinSegment")
            created.append(seg)
            seg.Label = f"{label} {name}"
            seg.Shape = Part.Compound([faces[i] for i in idx])
            _add(seg, "App::PropertyString", "Segment", "Segment name", name)
            f = report.segments[name]
            _set_figures(seg, f.area_m2, f.volume_m3)
            _add(seg, "App::PropertyIntegerList", "BodyFaces",
                 "Indices (0-based) of these faces in the body", idx, hidden=True)
            group.addObject(seg)
        _add(body, "App::PropertyLink", "Segments", "The per-segment face groups", group)
        doc.recompute()
        if App.GuiUp:
            _colour(body, group)
    except BaseException:
        for o in reversed(created):
            try:
                doc.removeObject(o.Name)
            except Exception:
                pass
        raise
    for line in [f"BodySkin: {label} from {scan}"] + summary_lines(report):
        App.Console.PrintMessage(line + "\n")
    return body


def _colour(body, group):
    segs = body.PatchSegments
    body.ViewObject.DiffuseColor = [SEGMENT_COLORS[s] + (0.0,) for s in segs]
    for seg in group.Group:
        seg.ViewObject.ShapeColor = SEGMENT_COLORS[seg.Segment]
        seg.ViewObject.Visibility = False  # the coloured body shows them; toggle to isolate


def import_scan(doc, scan: str, options=None, binary=None, on_event=None, cancel=None,
                label=None, points=None):
    """Reconstructs `scan` with the CLI and adds the body to `doc`. On any failure
    (BodySkinError / ReportError with the CLI's `error:` line) `doc` is unchanged."""
    options = options or prefs.default_options()
    rec = cli.reconstruct(binary or prefs.binary(), scan, options, formats=(".step",),
                          on_event=on_event, cancel=cancel)
    try:
        return load_reconstruction(doc, rec, scan, options, label, points)
    finally:
        shutil.rmtree(rec.workdir, ignore_errors=True)


def load_reconstruction(doc, rec: cli.Reconstruction, scan, options, label=None, points=None):
    solid = read_step_solid(rec.outputs[0], rec.report)
    return add_body(doc, solid, rec.report, scan, options, label, points)


def import_points(doc, pts, options=None, binary=None, on_event=None, cancel=None,
                  label=None):
    """Reconstructs a Points object: its points go to a temporary .xyz scan (mm, Z up:
    the document's own frame, so the body lands on the points), removed afterwards."""
    with points_scan(pts) as scan:
        return import_scan(doc, scan, fixed_axes(options or prefs.default_options()), binary,
                           on_event, cancel, label or pts.Label + " body", points=pts)


@contextlib.contextmanager
def points_scan(pts):
    """A temporary .xyz scan of a Points object, removed on leaving the block."""
    folder = tempfile.mkdtemp(prefix="bodyskin-points-")
    try:
        yield write_points_scan(pts, folder)
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def fixed_axes(options: cli.Options) -> cli.Options:
    """Points in a FreeCAD document are in mm with Z up: no guessing, no turning."""
    return cli.Options(units="mm", up="z", patch_size_mm=options.patch_size_mm,
                       segments=list(options.segments))


# ---------------------------------------------------------------- points

def points_of(obj):
    """The points of a Points object (Points::Feature) in document coordinates (the
    kernel's points have the object's Placement applied already) and its intensities
    (the Intensity property of an imported scan) or None."""
    pts = [(p.x, p.y, p.z) for p in obj.Points.Points]
    inten = list(getattr(obj, "Intensity", []) or [])
    return pts, (inten if len(inten) == len(pts) else None)


def write_points_scan(obj, folder: str) -> str:
    """Writes a Points object as an .xyz scan in `folder`; returns its path."""
    path = os.path.join(folder, (obj.Name or "points") + ".xyz")
    pts, inten = points_of(obj)
    scanfile.write_xyz(pts, path, inten)
    return path


def is_points(obj) -> bool:
    return obj is not None and obj.isDerivedFrom("Points::Feature")


# ---------------------------------------------------------------- finding and measuring

def is_body(obj) -> bool:
    return (obj is not None and obj.isDerivedFrom("Part::Feature")
            and hasattr(obj, "PatchSegments") and hasattr(obj, "SourceScan"))


def is_segment(obj) -> bool:
    return obj is not None and obj.isDerivedFrom("Part::Feature") and hasattr(obj, "BodyFaces")


def body_of(obj):
    """The body an object belongs to: itself, or the body whose segment group holds it."""
    if is_body(obj):
        return obj
    if is_segment(obj):
        for parent in obj.InList:
            for o in parent.InList:
                if is_body(o) and o.Segments == parent:
                    return o
    return None


def bodies(doc):
    return [o for o in doc.Objects if is_body(o)] if doc else []


def body_report(body) -> Report:
    return parse_report(body.Report)


def face_segment(obj, face_name: str):
    """(face, segment name) of a sub-element "FaceN" of a body or segment object."""
    if not face_name.startswith("Face"):
        return None, None
    i = int(face_name[4:]) - 1
    face = obj.Shape.Faces[i]
    if is_body(obj):
        return face, obj.PatchSegments[i]
    if is_segment(obj):
        return face, obj.Segment
    return face, None


def body_face_index(obj, face_name: str) -> int:
    """The 0-based index in its body of sub-element "FaceN" of a body or segment object."""
    i = int(face_name[4:]) - 1
    return obj.BodyFaces[i] if is_segment(obj) else i


def export_target(selection):
    """What Export writes for `selection`, a list of (object, [sub-element names]):
    (body, [0-based body face indices]) for faces picked on a body or its segment
    objects and for whole segment objects, else (body, None) for the whole body; None
    when nothing of a body is selected or parts of more than one body are."""
    target, faces = None, []
    for obj, subs in selection:
        b = body_of(obj)
        if b is None:
            continue
        if target is not None and b is not target:
            return None
        target = b
        names = [n for n in subs if n.startswith("Face")]
        if names:
            faces += [body_face_index(obj, n) for n in names]
        elif is_segment(obj):
            faces += list(obj.BodyFaces)
    if target is None:
        return None
    return (target, sorted(set(faces))) if faces else (target, None)


def selected_face_areas(selection):
    """[(object label, face name, segment, area mm2)] of the faces in `selection`, a list
    of (object, [sub-element names]) pairs. Faces are counted once per body face."""
    out, seen = [], set()
    for obj, subs in selection:
        body = body_of(obj)
        for sub in subs:
            face, seg = face_segment(obj, sub)
            if face is None:
                continue
            if body is None:
                key = (obj.Name, int(sub[4:]) - 1)
            else:  # a face picked on the body and on its segment object is one face
                key = (body.Name, body_face_index(obj, sub))
            if key in seen:
                continue
            seen.add(key)
            out.append((obj.Label, sub, seg, face.Area))
    return out


# ---------------------------------------------------------------- exporting

# The figures of the export's reconstruction against the body's own report. The CLI is
# deterministic (the same scan and options give the same bits); 1e-9 relative leaves room
# for a rebuilt binary's rounding only: another scan or option moves them by far more.
SAME_BODY_REL_TOL = 1e-9
# Selected faces: the CLI's area of the part against FreeCAD's area of the same faces
# (the same exact patches, two quadratures, as for the whole body's REL_TOL in the tests).
PART_AREA_REL_TOL = 1e-6


def placement_transform(placement):
    """The 12 numbers of --transform for a Placement ([R | t] rows), None for identity."""
    if placement.isIdentity():
        return None
    m = placement.toMatrix()
    return [m.A11, m.A12, m.A13, m.A14, m.A21, m.A22, m.A23, m.A24,
            m.A31, m.A32, m.A33, m.A34]


def _rel(a, b):
    return abs(a - b) / abs(b) if b else abs(a)


def export_body(body, path: str, binary=None, on_event=None, cancel=None, faces=None):
    """Writes the body, or only its faces `faces` (0-based indices of body faces, which
    are its patches), in the format of `path`'s extension through the CLI: the scan is
    reconstructed again with the options of the import (deterministic: the same
    surface), `--patches` picks the faces, `--transform` applies the body's Placement.
    The result is checked against the body's report (and the part's area against
    FreeCAD's area of those faces) before it is put in place."""
    ext = os.path.splitext(path)[1].lower()
    if ext not in cli.OUTPUT_EXTENSIONS:
        raise BodySkinError(f"error: unknown format '{ext}' (one of "
                            f"{' '.join(cli.OUTPUT_EXTENSIONS)})")
    patches = sorted(set(int(i) for i in faces)) if faces is not None else None
    if patches is not None and not patches:
        raise BodySkinError("error: no faces selected")
    options = cli.Options.from_dict(json.loads(body.Options))
    with _source_scan(body) as scan:
        rec = cli.reconstruct(binary or prefs.binary(), scan, options, formats=(ext,),
                              on_event=on_event, cancel=cancel, patches=patches,
                              transform=placement_transform(body.Placement))
    try:
        old = body_report(body)
        new = rec.report
        if (new.patch_count != old.patch_count
                or _rel(new.area_m2, old.area_m2) > SAME_BODY_REL_TOL
                or _rel(new.volume_m3, old.volume_m3) > SAME_BODY_REL_TOL):
            raise BodySkinError(
                f"error: {body.SourceScan or 'Points object ' + body.SourcePoints.Label} no "
                f"longer gives the imported body "
                f"({new.patch_count} patches, {new.area_m2:.6f} m2; the body has "
                f"{old.patch_count}, {old.area_m2:.6f} m2): the scan changed since the "
                f"import; import it again")
        if patches is not None:
            exact = sum(body.Shape.Faces[i].Area for i in patches)
            if new.selection is None or _rel(new.selection.area_m2 * 1e6, exact) > PART_AREA_REL_TOL:
                got = new.selection.area_m2 * 1e6 if new.selection else float("nan")
                raise BodySkinError(f"error: the exported faces measure {got:.6g} mm2, the "
                                    f"selected faces {exact:.6g} mm2: not the same faces")
        _move_into_place(rec.outputs[0], path)
    finally:
        shutil.rmtree(rec.workdir, ignore_errors=True)
    return path


@contextlib.contextmanager
def _source_scan(body):
    """The body's scan file, or for a body made from a Points object, its points written
    anew to a temporary scan (removed on leaving the block)."""
    pts = getattr(body, "SourcePoints", None)
    if pts is not None:
        with points_scan(pts) as scan:
            yield scan
        return
    scan = body.SourceScan
    if not scan or not os.path.isfile(scan):
        if hasattr(body, "SourcePoints"):
            raise BodySkinError(f"error: the Points object {body.Label} was made from is gone")
        raise BodySkinError(f"error: the source scan of {body.Label} is gone: {scan}")
    yield scan


def _move_into_place(src, path):
    """Copies `src` beside `path` under a temporary name, then renames it into place,
    so that a failed copy leaves no partial file at `path`."""
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix=".bodyskin-", dir=folder)
    os.close(fd)
    try:
        shutil.copyfile(src, tmp)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise
