#include "exporters/step_iges/brep.h"

#include <BOPAlgo_ArgumentAnalyzer.hxx>
#include <BOPAlgo_CheckResult.hxx>
#include <BRepBuilderAPI_MakeFace.hxx>
#include <BRepBuilderAPI_Sewing.hxx>
#include <BRepCheck_Analyzer.hxx>
#include <BRep_Builder.hxx>
#include <BRep_Tool.hxx>
#include <Geom2d_Line.hxx>
#include <Geom_BSplineCurve.hxx>
#include <Geom_BSplineSurface.hxx>
#include <Precision.hxx>
#include <Standard_Failure.hxx>
#include <TColStd_Array1OfInteger.hxx>
#include <TColStd_Array1OfReal.hxx>
#include <TColgp_Array1OfPnt.hxx>
#include <TColgp_Array2OfPnt.hxx>
#include <TopExp.hxx>
#include <TopExp_Explorer.hxx>
#include <TopTools_IndexedDataMapOfShapeListOfShape.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Edge.hxx>
#include <TopoDS_Face.hxx>
#include <TopoDS_Shell.hxx>
#include <TopoDS_Vertex.hxx>
#include <TopoDS_Wire.hxx>
#include <algorithm>
#include <array>
#include <optional>
#include <string>

#include "core/disjoint_set.h"
#include "measure/measure.h"

// How the B-rep is built (the contracts are in brep.h).
//
// Topology, per face (see face_blocks):
//  - one TopoDS_Vertex per corner class: patch corners joined through shared sides and
//    collapsed rows (shared corners are bit-identical points, PatchSurface contract);
//  - one TopoDS_Edge per shared side between two faces: 3D curve the cubic Bezier of
//    the four shared control points, walked as the side of the lower (patch, side); a
//    straight-line pcurve on each of the two faces;
//  - one degenerated edge (no 3D curve, BRep_Builder::Degenerated) per collapsed row;
//  - one face per FaceBlock: a non-rational bicubic Geom_BSplineSurface whose poles are the
//    patches' control points, outer wire counter-clockwise in (u, v) so that the face is
//    FORWARD with Su x Sv pointing out of the body (the PatchSurface convention);
//  - one closed shell, one solid.
// Curves and pcurves agree up to rounding (they are the same polynomials), so every
// tolerance is Precision::Confusion(); vertices at collapsed rows that are equal only to
// kDegenerateSideRelTol get the tolerance that covers their corners.
//
// Face blocks (face_blocks, StepFaces::kSegment). A segment is not one tensor-product
// rectangle of patches: around an extraordinary vertex (valence 3 or 5: armpits, crotch)
// and across the seam of each of its tubes the grid does not continue, so a segment is at
// best a few rectangular blocks (the body: 20 blocks such as 21 x 43). Blocks that are more
// than one span wide in u, though, are integrated wrongly by OpenCASCADE's default
// BRepGProp rule (a fixed Gauss rule over the whole u range, not per knot span), hence by
// FreeCAD's Shape.Volume: 1.8e-3 off in area and 1e-2 in volume on the sample body. Strips
// (one span in u, many in v) integrate like single patches, so kSegment merges strips:
// every patch not yet in a face seeds one, extended back along the grid to the start of its
// run and then forward while the next patch is in the same segment, not yet used,
// continues the grid (its side towards the strip walked the same way) and touches the
// strip only through the cell before it (a strip never closes a ring: it would meet itself
// along an edge); of the seed's four turns the longest strip is kept. The face is the
// B-spline of the cells' Bezier control points with knots {0, 1} (multiplicity 4) in u and
// 0, 1, .., cells in v, interior multiplicity 3: the same surface exactly, C0-joined spans,
// bit-identical poles. The sample body's 5,146 patches become 129 faces (most strips run
// the 42 to 44 patches along a limb or the torso).
//
// build_solid's checks. The orientation test uses the surface's own volume
// (measure_surface, exact for bicubic patches): OCCT's face normals are Su x Sv (faces
// FORWARD), so its sign is the solid's orientation (the tests compare BRepGProp's volume;
// computing that here would cost 1.5 s on the body, against 0.1 s for the build). The
// writers skip BRepCheck_Analyzer (1.5 s on the body, more than the build itself): the
// B-rep is valid by construction, and the tests run the analyzer on every kind of surface
// the builder meets (cube, sphere with poles, torus, turned domains, the body in both face
// modes) with kFull.
//
// self_interfering_face_pairs runs BOPAlgo_ArgumentAnalyzer in its self-interference mode
// (BOPAlgo_CheckerSI): it finds what a boolean, an offset or a shell of the solid stumbles
// on (issue 14 point 5; measure/crossings.h finds the same folds on a tessellation, in a
// fraction of the time).

namespace bodyskin::brep {

namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

gp_Pnt to_gp(const Vector3d& p) { return gp_Pnt(p.x(), p.y(), p.z()); }

// (u, v) of the patch for (u, v) of a cell turned k quarter turns: f^k, f(u, v) = (v, 1 - u).
Vector2d turn(int k, Vector2d uv) {
  for (int i = 0; i < k; ++i) uv = Vector2d(uv.y(), 1.0 - uv.x());
  return uv;
}

// The patch side under side `logical` of a cell turned k times, and whether the patch
// walks it the other way.
struct SideMap {
  int side = 0;
  bool reversed = false;
};

std::array<std::array<SideMap, 4>, 4> make_side_table() {
  std::array<std::array<SideMap, 4>, 4> t{};
  for (int k = 0; k < 4; ++k) {
    for (int l = 0; l < 4; ++l) {
      const Vector2d a = turn(k, side_uv(l, 0.0)), b = turn(k, side_uv(l, 1.0));
      for (int s = 0; s < 4; ++s) {  // corners are exactly 0 or 1: exact comparison
        if (side_uv(s, 0.0) == a && side_uv(s, 1.0) == b) t[k][l] = {s, false};
        if (side_uv(s, 0.0) == b && side_uv(s, 1.0) == a) t[k][l] = {s, true};
      }
    }
  }
  return t;
}
const std::array<std::array<SideMap, 4>, 4> kSides = make_side_table();

// Control point (i, j) (row i along v, column j along u) of a cell turned k times.
const Vector3d& turned_cp(const ControlNet& cp, int k, int i, int j) {
  for (int n = 0; n < k; ++n) {
    const int nj = i, ni = 3 - j;  // f on control indices: (j, i) -> (i, 3 - j)
    i = ni;
    j = nj;
  }
  return cp[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
}

struct Cell {
  int patch = -1;
  int rot = 0;
  bool operator==(const Cell&) const = default;
};

// The cell across side `logical` of `c` when the two continue one regular grid (the
// neighbour's opposite side walked the same way in cell parameters); nullopt otherwise.
std::optional<Cell> grid_neighbour(const PatchSurface& s, const Cell& c, int logical) {
  const SideMap m = kSides[static_cast<std::size_t>(c.rot)][static_cast<std::size_t>(logical)];
  const PatchSide& link = s.adjacency[static_cast<std::size_t>(c.patch)][m.side];
  if (link.patch < 0) return std::nullopt;
  const int opposite = (logical + 2) % 4;
  for (int k = 0; k < 4; ++k) {
    const SideMap mq = kSides[static_cast<std::size_t>(k)][static_cast<std::size_t>(opposite)];
    if (mq.side != link.side) continue;
    if (m.reversed != (link.reversed != mq.reversed)) return std::nullopt;
    return Cell{link.patch, k};
  }
  return std::nullopt;
}

// The strip through `seed` (see face_blocks): back along -v to the start of the run of
// free cells, then forward along +v. `mark[p] == stamp`: p is in the strip.
FaceBlock grow_strip(const PatchSurface& s, const Cell& seed, const std::vector<int>& block_of,
                     std::vector<int>& mark, int stamp) {
  const Segment segment = s.patches[static_cast<std::size_t>(seed.patch)].segment;
  auto free_cell = [&](const Cell& c) {
    return block_of[static_cast<std::size_t>(c.patch)] < 0 &&
           s.patches[static_cast<std::size_t>(c.patch)].segment == segment;
  };
  Cell start = seed;
  for (std::size_t steps = 0; steps < s.patches.size(); ++steps) {
    const auto back = grid_neighbour(s, start, 0);
    if (!back || !free_cell(*back) || back->patch == seed.patch) break;
    start = *back;
  }
  // A cell may touch the strip only through the cell before it: anything else would
  // make the face meet itself along an edge (a seam), e.g. a strip closing a ring.
  auto touches_only = [&](const Cell& c, int before) {
    for (int l = 0; l < 4; ++l) {
      const int side = kSides[static_cast<std::size_t>(c.rot)][static_cast<std::size_t>(l)].side;
      const int nb = s.adjacency[static_cast<std::size_t>(c.patch)][side].patch;
      if (nb >= 0 && mark[static_cast<std::size_t>(nb)] == stamp && !(l == 0 && nb == before)) {
        return false;
      }
    }
    return true;
  };
  FaceBlock strip;
  for (std::optional<Cell> c = start;
       c && free_cell(*c) && mark[static_cast<std::size_t>(c->patch)] != stamp &&
       touches_only(*c, strip.patches.empty() ? -1 : strip.patches.back());
       c = grid_neighbour(s, *c, 2)) {
    mark[static_cast<std::size_t>(c->patch)] = stamp;
    strip.patches.push_back(c->patch);
    strip.rotation.push_back(static_cast<std::uint8_t>(c->rot));
  }
  return strip;
}

// Corner index (0..3) where side `side` starts (end = false) or ends, as walked.
int side_corner(int side, bool end) {
  const Vector2d uv = side_uv(side, end ? 1.0 : 0.0);
  return (uv.x() > 0.5 ? 1 : 0) + (uv.y() > 0.5 ? 2 : 0);
}

const Vector3d& corner_point(const ControlNet& cp, int corner) {
  return cp[(corner & 2) ? 3 : 0][(corner & 1) ? 3 : 0];
}

Handle(Geom_BSplineSurface) strip_surface(const PatchSurface& s, const FaceBlock& b) {
  const int cells = static_cast<int>(b.patches.size());
  TColgp_Array2OfPnt poles(1, 4, 1, 3 * cells + 1);  // (u index, v index)
  for (int cell = 0; cell < cells; ++cell) {
    const std::size_t c = static_cast<std::size_t>(cell);
    const ControlNet& cp = s.patches[static_cast<std::size_t>(b.patches[c])].cp;
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) {
        poles.SetValue(j + 1, 3 * cell + i + 1, to_gp(turned_cp(cp, b.rotation[c], i, j)));
      }
    }
  }
  // One span in u; in v the cells' Bezier spans joined C0: interior knots of
  // multiplicity 3 (the degree).
  TColStd_Array1OfReal uk(1, 2), vk(1, cells + 1);
  TColStd_Array1OfInteger um(1, 2), vm(1, cells + 1);
  uk.SetValue(1, 0.0);
  uk.SetValue(2, 1.0);
  um.SetValue(1, 4);
  um.SetValue(2, 4);
  for (int i = 0; i <= cells; ++i) {
    vk.SetValue(i + 1, i);
    vm.SetValue(i + 1, i == 0 || i == cells ? 4 : 3);
  }
  return new Geom_BSplineSurface(poles, uk, vk, um, vm, 3, 3);
}

Handle(Geom_BSplineCurve) bezier_curve(const std::array<Vector3d, 4>& pts) {
  TColgp_Array1OfPnt poles(1, 4);
  for (int k = 0; k < 4; ++k) poles.SetValue(k + 1, to_gp(pts[static_cast<std::size_t>(k)]));
  TColStd_Array1OfReal knots(1, 2);
  TColStd_Array1OfInteger mults(1, 2);
  knots.SetValue(1, 0.0);
  knots.SetValue(2, 1.0);
  mults.SetValue(1, 4);
  mults.SetValue(2, 4);
  return new Geom_BSplineCurve(poles, knots, mults, 3);
}

Error internal(const std::string& what) { return {ExitCode::kInternal, "B-rep: " + what}; }

}  // namespace

Status check_closed(const PatchSurface& surface) {
  const int n = static_cast<int>(surface.patches.size());
  if (n == 0) return internal("the surface has no patches");
  if (static_cast<int>(surface.adjacency.size()) != n) {
    return internal("adjacency has " + std::to_string(surface.adjacency.size()) + " entries for " +
                    std::to_string(n) + " patches");
  }
  for (int p = 0; p < n; ++p) {
    for (int s = 0; s < 4; ++s) {
      if (side_is_degenerate(surface.patches[static_cast<std::size_t>(p)], s)) continue;
      const std::string where = "patch " + std::to_string(p) + " side " + std::to_string(s);
      if (check_link(surface, p, s) != LinkState::kShared) {
        return internal(where + " is not shared exactly with another patch: not a closed surface");
      }
      if (surface.adjacency[static_cast<std::size_t>(p)][s].patch == p) {
        return internal(where + " is shared with the same patch (a seam): not supported");
      }
    }
  }
  return ok_status();
}

std::vector<FaceBlock> face_blocks(const PatchSurface& surface, StepFaces faces) {
  const std::size_t n = surface.patches.size();
  std::vector<FaceBlock> blocks;
  if (faces == StepFaces::kPatch) {
    blocks.reserve(n);
    for (std::size_t p = 0; p < n; ++p) blocks.push_back({{static_cast<int>(p)}, {0}});
    return blocks;
  }
  std::vector<int> block_of(n, -1), mark(n, 0);
  int stamp = 0;
  for (std::size_t p = 0; p < n;) {
    if (block_of[p] >= 0) {
      ++p;
      continue;
    }
    // The strip may start behind p and stop before reaching it; p then seeds again.
    FaceBlock best;
    for (int k = 0; k < 4; ++k) {
      FaceBlock b = grow_strip(surface, {static_cast<int>(p), k}, block_of, mark, ++stamp);
      if (b.patches.size() > best.patches.size()) best = std::move(b);
    }
    for (int q : best.patches) {
      block_of[static_cast<std::size_t>(q)] = static_cast<int>(blocks.size());
    }
    blocks.push_back(std::move(best));
  }
  return blocks;
}

namespace {

// Edges on block boundaries, indexed 4 * patch + side; `flipped`: the edge runs
// against that side's walk (it was made from the neighbour's side).
struct SideEdge {
  TopoDS_Edge edge;
  bool flipped = false;
};

// What the steps of build_solid share: the surface and its faces, then the topology in
// the order it is built (vertices, edges, the shell).
struct SolidBuild {
  explicit SolidBuild(const PatchSurface& s) : surface(s), n(s.patches.size()) {}

  const PatchSurface& surface;
  const double tol = Precision::Confusion();
  const std::size_t n;
  std::vector<FaceBlock> blocks;
  std::vector<int> block_of;                   // per patch: its block
  std::vector<std::array<bool, 4>> collapsed;  // per patch side: side_is_degenerate
  DisjointSet classes;                         // of patch corners (join_corners)
  std::vector<double> spread;                  // per class root: farthest corner from the root's
  BRep_Builder builder;
  std::vector<TopoDS_Vertex> vertex;  // per class root, made on first use (vertex_at)
  std::vector<SideEdge> edge_of;
  std::vector<TopoDS_Edge> edges;
  TopoDS_Shell shell;
};

// The faces, the block of each patch, and which sides are collapsed.
void index_blocks(SolidBuild& sb, StepFaces faces) {
  const std::size_t n = sb.n;
  sb.blocks = face_blocks(sb.surface, faces);
  sb.block_of.assign(n, -1);
  for (std::size_t b = 0; b < sb.blocks.size(); ++b) {
    for (int p : sb.blocks[b].patches)
      sb.block_of[static_cast<std::size_t>(p)] = static_cast<int>(b);
  }
  sb.collapsed.resize(n);
  for (std::size_t p = 0; p < n; ++p) {
    for (int s = 0; s < 4; ++s) sb.collapsed[p][s] = side_is_degenerate(sb.surface.patches[p], s);
  }
}

// Vertices: corners joined through shared sides and collapsed rows.
void join_corners(SolidBuild& sb) {
  const std::size_t n = sb.n;
  const PatchSurface& surface = sb.surface;
  // Classes over patch corners 4 * patch + (u ? 1 : 0) + (v ? 2 : 0); a's set joins b's.
  sb.classes = DisjointSet(4 * n);
  auto unite = [&](int a, int b) { sb.classes.unite_into(b, a); };
  for (std::size_t p = 0; p < n; ++p) {
    const int base = 4 * static_cast<int>(p);
    for (int s = 0; s < 4; ++s) {
      const int first = base + side_corner(s, false), last = base + side_corner(s, true);
      if (sb.collapsed[p][s]) {
        unite(first, last);
        continue;
      }
      const PatchSide& link = surface.adjacency[p][s];
      const int qbase = 4 * link.patch;
      unite(first, qbase + side_corner(link.side, link.reversed));
      unite(last, qbase + side_corner(link.side, !link.reversed));
    }
  }
  sb.spread.assign(4 * n, 0.0);
  for (std::size_t c = 0; c < 4 * n; ++c) {
    const std::size_t r = static_cast<std::size_t>(sb.classes.find(static_cast<int>(c)));
    const double d = (corner_point(surface.patches[c / 4].cp, static_cast<int>(c % 4)) -
                      corner_point(surface.patches[r / 4].cp, static_cast<int>(r % 4)))
                         .norm();
    sb.spread[r] = std::max(sb.spread[r], d);
  }
  sb.vertex.resize(4 * n);
}

const TopoDS_Vertex& vertex_at(SolidBuild& sb, std::size_t patch, int corner) {
  const std::size_t r =
      static_cast<std::size_t>(sb.classes.find(4 * static_cast<int>(patch) + corner));
  if (sb.vertex[r].IsNull()) {
    sb.builder.MakeVertex(
        sb.vertex[r], to_gp(corner_point(sb.surface.patches[r / 4].cp, static_cast<int>(r % 4))),
        sb.tol + sb.spread[r]);
  }
  return sb.vertex[r];
}

// The edges of block boundaries and of collapsed rows (degenerated), with their vertices.
void make_edges(SolidBuild& sb) {
  const std::size_t n = sb.n;
  const PatchSurface& surface = sb.surface;
  sb.edge_of.resize(4 * n);
  for (std::size_t p = 0; p < n; ++p) {
    for (int s = 0; s < 4; ++s) {
      SideEdge& se = sb.edge_of[4 * p + static_cast<std::size_t>(s)];
      if (!se.edge.IsNull()) continue;
      const TopoDS_Vertex& v0 = vertex_at(sb, p, side_corner(s, false));
      const TopoDS_Vertex& v1 = vertex_at(sb, p, side_corner(s, true));
      if (sb.collapsed[p][s]) {
        sb.builder.MakeEdge(se.edge);
        sb.builder.Degenerated(se.edge, true);
      } else {
        const PatchSide& link = surface.adjacency[p][s];
        if (sb.block_of[static_cast<std::size_t>(link.patch)] == sb.block_of[p])
          continue;  // inside a face
        sb.builder.MakeEdge(se.edge, bezier_curve(side_points(surface.patches[p], s)), sb.tol);
        sb.edge_of[4 * static_cast<std::size_t>(link.patch) + static_cast<std::size_t>(link.side)] =
            {se.edge, link.reversed};
      }
      sb.builder.Add(se.edge, v0.Oriented(TopAbs_FORWARD));
      sb.builder.Add(se.edge, v1.Oriented(TopAbs_REVERSED));
      sb.edges.push_back(se.edge);
    }
  }
}

// Side `logical` of cell `cell` of block `b` into `wire`, with its pcurve on `face`.
void add_side(SolidBuild& sb, const FaceBlock& b, const TopoDS_Face& face, TopoDS_Wire& wire,
              int cell, int logical) {
  const std::size_t c = static_cast<std::size_t>(cell);
  const std::size_t p = static_cast<std::size_t>(b.patches[c]);
  const SideMap m = kSides[b.rotation[c]][static_cast<std::size_t>(logical)];
  const SideEdge& se = sb.edge_of[4 * p + static_cast<std::size_t>(m.side)];
  // The edge parameter t runs along the cell's side (logical walk) unless flipped.
  const bool flip = m.reversed != se.flipped;
  const Vector2d at = Vector2d(0, cell) + side_uv(logical, flip ? 1.0 : 0.0);
  const Vector2d to = Vector2d(0, cell) + side_uv(logical, flip ? 0.0 : 1.0);
  sb.builder.UpdateEdge(
      se.edge,
      new Geom2d_Line(gp_Pnt2d(at.x(), at.y()), gp_Dir2d(to.x() - at.x(), to.y() - at.y())), face,
      sb.tol);
  const bool forward = !flip == (logical < 2);  // sides 2 and 3 are walked backwards
  sb.builder.Add(wire, se.edge.Oriented(forward ? TopAbs_FORWARD : TopAbs_REVERSED));
}

// Faces: the strip's boundary counter-clockwise in (u, v): first cell's side 0 along
// +u, the cells' sides 1 along +v, last cell's side 2 along -u, sides 3 along -v.
void make_faces(SolidBuild& sb) {
  sb.builder.MakeShell(sb.shell);
  for (const FaceBlock& b : sb.blocks) {
    TopoDS_Face face;
    sb.builder.MakeFace(face, strip_surface(sb.surface, b), sb.tol);
    TopoDS_Wire wire;
    sb.builder.MakeWire(wire);
    const int cells = static_cast<int>(b.patches.size());
    add_side(sb, b, face, wire, 0, 0);
    for (int cell = 0; cell < cells; ++cell) add_side(sb, b, face, wire, cell, 1);
    add_side(sb, b, face, wire, cells - 1, 2);
    for (int cell = cells - 1; cell >= 0; --cell) add_side(sb, b, face, wire, cell, 3);
    wire.Closed(true);
    sb.builder.Add(face, wire);
    sb.builder.Add(sb.shell, face);
  }
}

// The closed shell made a solid.
TopoDS_Solid make_solid(SolidBuild& sb) {
  // Every representation (3D curve, both pcurves) on the edge's parameter range.
  for (const TopoDS_Edge& e : sb.edges) sb.builder.Range(e, 0.0, 1.0);
  sb.shell.Closed(true);
  TopoDS_Solid solid;
  sb.builder.MakeSolid(solid);
  sb.builder.Add(solid, sb.shell);
  return solid;
}

}  // namespace

Result<TopoDS_Solid> build_solid(const PatchSurface& surface, StepFaces faces, SolidCheck check) {
  BODYSKIN_RETURN_IF_ERROR(check_closed(surface));
  try {
    SolidBuild sb(surface);
    index_blocks(sb, faces);
    join_corners(sb);
    make_edges(sb);
    make_faces(sb);
    TopoDS_Solid solid = make_solid(sb);
    if (check != SolidCheck::kNone) {
      BODYSKIN_RETURN_IF_ERROR(check_solid(solid, check == SolidCheck::kFull));
      const double volume = measure_surface(surface, {4, 1}).volume_mm3;  // 4 points: exact
      if (!(volume > 0)) {
        return internal("the surface encloses " + std::to_string(volume) +
                        " mm3: its normals point inwards (Su x Sv must point out of the body)");
      }
    }
    return solid;
  } catch (const Standard_Failure& e) {
    return internal(std::string("OpenCASCADE: ") + e.GetMessageString());
  }
}

Status check_solid(const TopoDS_Shape& solid, bool analyzer) {
  try {
    if (analyzer && !BRepCheck_Analyzer(solid).IsValid()) {
      return internal("BRepCheck_Analyzer reports an invalid shape");
    }
    int shells = 0;
    for (TopExp_Explorer x(solid, TopAbs_SHELL); x.More(); x.Next()) {
      ++shells;
      if (!BRep_Tool::IsClosed(x.Current())) return internal("the shell is not closed");
    }
    if (shells != 1) return internal(std::to_string(shells) + " shells, expected one");
    TopTools_IndexedDataMapOfShapeListOfShape faces_of;
    TopExp::MapShapesAndAncestors(solid, TopAbs_EDGE, TopAbs_FACE, faces_of);
    for (int i = 1; i <= faces_of.Extent(); ++i) {
      if (BRep_Tool::Degenerated(TopoDS::Edge(faces_of.FindKey(i)))) continue;
      if (faces_of.FindFromIndex(i).Extent() != 2) {
        return internal("an edge used by " + std::to_string(faces_of.FindFromIndex(i).Extent()) +
                        " faces");
      }
    }
    return ok_status();
  } catch (const Standard_Failure& e) {
    return internal(std::string("OpenCASCADE: ") + e.GetMessageString());
  }
}

Result<int> self_interfering_face_pairs(const TopoDS_Shape& solid) {
  try {
    BOPAlgo_ArgumentAnalyzer a;
    a.SetShape1(solid);
    // Self-interference only: the other modes check what check_solid does, or suit two
    // arguments of a boolean.
    a.ArgumentTypeMode() = false;
    a.SelfInterMode() = true;
    a.SmallEdgeMode() = false;
    a.RebuildFaceMode() = false;
    a.TangentMode() = false;
    a.MergeVertexMode() = false;
    a.MergeEdgeMode() = false;
    a.ContinuityMode() = false;
    a.CurveOnSurfaceMode() = false;
    a.Perform();
    int pairs = 0;
    for (const BOPAlgo_CheckResult& r : a.GetCheckResult()) {
      if (r.GetCheckStatus() == BOPAlgo_SelfIntersect) ++pairs;
    }
    if (a.HasFaulty() && pairs == 0) {
      return internal("BOPAlgo_ArgumentAnalyzer found the solid faulty, not by self-interference");
    }
    return pairs;
  } catch (const Standard_Failure& e) {
    return internal(std::string("OpenCASCADE: ") + e.GetMessageString());
  }
}

TopoDS_Shape sew_faces_baseline(const PatchSurface& surface) {
  BRepBuilderAPI_Sewing sewing(1e-6);
  for (std::size_t p = 0; p < surface.patches.size(); ++p) {
    const FaceBlock one{{static_cast<int>(p)}, {0}};
    sewing.Add(BRepBuilderAPI_MakeFace(strip_surface(surface, one), Precision::Confusion()).Face());
  }
  sewing.Perform();
  return sewing.SewedShape();
}

}  // namespace bodyskin::brep
