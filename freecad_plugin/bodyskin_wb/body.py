"""The body in the document: reconstruct a scan with the CLI, load its STEP as a solid
with per-segment faces, measure, export. FreeCAD App only (headless tests use it).

The STEP the CLI writes has one face per patch (`--faces patch`, the default) in patch
order, so face i of the solid is patch i and `report.patch_segments[i]` is its segment.
The importer checks that the face count equals `patch_count` and refuses the file when
it does not.
"""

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


def add_body(doc, solid, report: Report, scan: str, options: cli.Options, label=None):
    """Adds the body (a Part::Feature holding `solid`) and a group of one object per
    chosen segment to `doc`. Either all of them are added or none (on an exception the
    objects made so far are removed). Returns the body object."""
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
             os.path.abspath(scan))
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
                label=None):
    """Reconstructs `scan` with the CLI and adds the body to `doc`. On any failure
    (BodySkinError / ReportError with the CLI's `error:` line) `doc` is unchanged."""
    options = options or prefs.default_options()
    rec = cli.reconstruct(binary or prefs.binary(), scan, options, formats=(".step",),
                          on_event=on_event, cancel=cancel)
    try:
        return load_reconstruction(doc, rec, scan, options, label)
    finally:
        shutil.rmtree(rec.workdir, ignore_errors=True)


def load_reconstruction(doc, rec: cli.Reconstruction, scan, options, label=None):
    solid = read_step_solid(rec.outputs[0], rec.report)
    return add_body(doc, solid, rec.report, scan, options, label)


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
            i = int(sub[4:]) - 1
            if body is None:
                key = (obj.Name, i)
            else:  # a face picked on the body and on its segment object is one face
                key = (body.Name, obj.BodyFaces[i] if is_segment(obj) else i)
            if key in seen:
                continue
            seen.add(key)
            out.append((obj.Label, sub, seg, face.Area))
    return out


# ---------------------------------------------------------------- exporting

def export_body(body, path: str, binary=None, on_event=None, cancel=None):
    """Writes the body in the format of `path`'s extension through the CLI: the scan is
    reconstructed again with the options of the import (deterministic: the same
    surface), and the result is checked against the body's own report."""
    ext = os.path.splitext(path)[1].lower()
    if ext not in cli.OUTPUT_EXTENSIONS:
        raise BodySkinError(f"error: unknown format '{ext}' (one of "
                            f"{' '.join(cli.OUTPUT_EXTENSIONS)})")
    scan = body.SourceScan
    if not os.path.isfile(scan):
        raise BodySkinError(f"error: the source scan of {body.Label} is gone: {scan}")
    options = cli.Options.from_dict(json.loads(body.Options))
    rec = cli.reconstruct(binary or prefs.binary(), scan, options, formats=(ext,),
                          on_event=on_event, cancel=cancel)
    try:
        old = body_report(body)
        if (rec.report.patch_count != old.patch_count or rec.report.area_m2 != old.area_m2
                or rec.report.volume_m3 != old.volume_m3):
            raise BodySkinError(
                f"error: {scan} no longer gives the imported body ({rec.report.patch_count} "
                f"patches, {rec.report.area_m2:.6f} m2; the body has {old.patch_count}, "
                f"{old.area_m2:.6f} m2): the scan changed since the import; import it again")
        _move_into_place(rec.outputs[0], path)
    finally:
        shutil.rmtree(rec.workdir, ignore_errors=True)
    return path


FACE_FORMATS = (".step", ".stp", ".iges", ".igs", ".stl", ".obj")
FACE_TESSELLATION_MM = 0.1  # chordal tolerance of selected faces as STL/OBJ (the CLI's)


def export_faces(faces, path: str):
    """Writes selected faces with FreeCAD's own writers (the CLI reads scans, not
    shapes): STEP/IGES exact B-spline faces, STL/OBJ meshed at FACE_TESSELLATION_MM."""
    ext = os.path.splitext(path)[1].lower()
    if ext not in FACE_FORMATS:
        raise BodySkinError(f"error: selected faces can be written as "
                            f"{' '.join(FACE_FORMATS)}, not '{ext}' (export the whole body "
                            f"for glTF)")
    if not faces:
        raise BodySkinError("error: no faces selected")
    shape = Part.Compound(list(faces))
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix=".bodyskin-", suffix=ext, dir=folder)
    os.close(fd)
    try:
        if ext in (".step", ".stp"):
            shape.exportStep(tmp)
        elif ext in (".iges", ".igs"):
            shape.exportIges(tmp)
        else:
            import MeshPart
            mesh = MeshPart.meshFromShape(Shape=shape, LinearDeflection=FACE_TESSELLATION_MM,
                                          AngularDeflection=0.5, Relative=False)
            mesh.write(tmp)
        if os.path.getsize(tmp) == 0:
            raise BodySkinError(f"error: FreeCAD wrote nothing to {path}")
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise
    return path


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
