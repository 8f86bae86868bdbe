// STEP and IGES exporters: the direct B-rep build, round trips through OpenCASCADE's
// own readers (validity, one closed shell, area and volume against measure_surface,
// face counts), and the failures that must leave no file.
#include "exporters/step_iges/step_iges.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <BRepBuilderAPI_Sewing.hxx>
#include <BRepGProp.hxx>
#include <BRep_Tool.hxx>
#include <GProp_GProps.hxx>
#include <IFSelect_ReturnStatus.hxx>
#include <IGESControl_Reader.hxx>
#include <STEPCAFControl_Reader.hxx>
#include <STEPControl_Reader.hxx>
#include <TDocStd_Document.hxx>
#include <TopExp_Explorer.hxx>
#include <TopoDS_Shape.hxx>
#include <XCAFApp_Application.hxx>
#include <XCAFDoc_Area.hxx>
#include <XCAFDoc_DocumentTool.hxx>
#include <XCAFDoc_ShapeTool.hxx>
#include <XCAFDoc_Volume.hxx>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>

#include "exporters/step_iges/brep.h"
#include "io/scan_reader.h"
#include "measure/measure.h"
#include "measure/test_surfaces.h"
#include "patch/hermite_patches.h"
#include "quad_meshes.h"
#include "reconstruct/reconstruct.h"
#include "sample_body.h"
#include "test_files.h"
#include "untangle/untangle.h"

namespace bodyskin {
namespace {

namespace fs = std::filesystem;
using test::files_in;
using test::rel;
using test::scratch_dir;
using test::slurp;

// The figures must agree to this relative error: OCCT's BRepGProp and measure_surface
// integrate the same polynomial patches by different quadratures.
constexpr double kFigureRelTol = 1e-6;

constexpr std::array<StepSchema, 3> kSchemas = {StepSchema::kAP214, StepSchema::kAP242,
                                                StepSchema::kAP203};

int count(const TopoDS_Shape& s, TopAbs_ShapeEnum type) {
  int n = 0;
  for (TopExp_Explorer x(s, type); x.More(); x.Next()) ++n;
  return n;
}

// BRepGProp's default rule, as receivers (FreeCAD's Shape.Area, Shape.Volume) use it.
struct Props {
  double area = 0, volume = 0;
};
Props props_of(const TopoDS_Shape& s) {
  GProp_GProps a, v;
  BRepGProp::SurfaceProperties(s, a);
  BRepGProp::VolumeProperties(s, v);
  return {a.Mass(), v.Mass()};
}

TopoDS_Shape read_step(const std::string& path) {
  STEPControl_Reader reader;
  if (reader.ReadFile(path.c_str()) != IFSelect_RetDone) return {};
  reader.TransferRoots();
  return reader.OneShape();
}

TopoDS_Shape read_iges(const std::string& path) {
  IGESControl_Reader reader;
  if (reader.ReadFile(path.c_str()) != IFSelect_RetDone) return {};
  reader.TransferRoots();
  return reader.OneShape();
}

// One valid solid bounded by one closed shell of `faces` faces, with the surface's area
// and volume.
void expect_solid(const TopoDS_Shape& shape, const SurfaceMeasures& m, int faces) {
  ASSERT_FALSE(shape.IsNull());
  EXPECT_EQ(count(shape, TopAbs_SOLID), 1);
  const Status checked = brep::check_solid(shape);  // valid, closed, no free edges
  EXPECT_TRUE(checked.ok()) << checked.error().message;
  EXPECT_EQ(count(shape, TopAbs_FACE), faces);
  const Props p = props_of(shape);
  EXPECT_LT(rel(p.area, m.area_mm2), kFigureRelTol) << p.area << " vs " << m.area_mm2;
  EXPECT_LT(rel(p.volume, m.volume_mm3), kFigureRelTol) << p.volume << " vs " << m.volume_mm3;
}

PatchSurface test_sphere() {
  return test::bspline_surface(test::sphere_grid(8, 4, 100.0, {10, -20, 900}, 0.1, 7), false)
      .surface;
}
PatchSurface test_torus() {
  return test::bspline_surface(test::torus_grid(12, 8, 300.0, 80.0, 0.1, 3), true).surface;
}

// ---------------------------------------------------------------- direct B-rep

TEST(BuildSolid, CubeSphereAndTorusAreValidClosedSolids) {
  for (const PatchSurface& s : {test::make_cube(50.0, {1, 2, 3}), test_sphere(), test_torus()}) {
    const SurfaceMeasures m = measure_surface(s);
    ASSERT_TRUE(m.watertight);
    Result<TopoDS_Solid> solid = brep::build_solid(s, StepFaces::kPatch);
    ASSERT_TRUE(solid.ok()) << solid.error().message;
    expect_solid(*solid, m, static_cast<int>(s.patches.size()));
  }
}

// Issue 14 point 5: a surface that crosses itself is a solid whose faces interfere, for
// OCCT's boolean checker as for the crossings check (measure/crossings.h); untangled, for
// neither. 8 s, nearly all of it in BOPAlgo_CheckerSI (the body's solid takes 100-120 s:
// tools/check_step_solid).
TEST(BuildSolid, AFoldedSurfaceInterferesWithItselfUntilUntangled) {
  QuadMesh m = test::folded_sphere();
  auto patches = build_patches(m);
  ASSERT_TRUE(patches.ok());
  Result<TopoDS_Solid> folded = brep::build_solid(patches->surface, StepFaces::kPatch);
  ASSERT_TRUE(folded.ok()) << folded.error().message;  // a valid B-rep all the same
  Result<int> before = brep::self_interfering_face_pairs(*folded);
  ASSERT_TRUE(before.ok()) << before.error().message;
  EXPECT_GT(*before, 0);

  SurfaceCrossings left;
  UntangleOptions o;
  o.max_area_change = 1;  // the fold is a large share of this small sphere's area
  ASSERT_TRUE(untangle(m, *patches, left, o).ok());
  ASSERT_TRUE(left.patches.empty());
  Result<TopoDS_Solid> untangled = brep::build_solid(patches->surface, StepFaces::kPatch);
  ASSERT_TRUE(untangled.ok()) << untangled.error().message;
  Result<int> after = brep::self_interfering_face_pairs(*untangled);
  ASSERT_TRUE(after.ok()) << after.error().message;
  EXPECT_EQ(*after, 0);
}

TEST(BuildSolid, TurnedPatchDomainsGiveTheSameSolid) {
  // Neighbours whose parameters meet at any of the four turns (rotate_domain keeps the
  // normals) and walk shared sides the other way: adjacency found from the points.
  PatchSurface s = test_sphere();
  std::mt19937 rng(11);
  for (Patch& p : s.patches) {
    for (int k = std::uniform_int_distribution<int>(0, 3)(rng); k > 0; --k) test::rotate_domain(p);
  }
  test::link_by_points(s);
  const SurfaceMeasures m = measure_surface(s);  // area converged on this coarse sphere
  Result<TopoDS_Solid> solid = brep::build_solid(s, StepFaces::kPatch);
  ASSERT_TRUE(solid.ok()) << solid.error().message;
  expect_solid(*solid, m, static_cast<int>(s.patches.size()));
  Result<TopoDS_Solid> merged = brep::build_solid(s, StepFaces::kSegment);
  ASSERT_TRUE(merged.ok()) << merged.error().message;
  expect_solid(*merged, m, static_cast<int>(brep::face_blocks(s, StepFaces::kSegment).size()));
}

TEST(BuildSolid, InsideOutSurfaceIsRejected) {
  PatchSurface s = test_sphere();
  for (Patch& p : s.patches) test::flip_u(p);
  test::link_by_points(s);
  Result<TopoDS_Solid> solid = brep::build_solid(s, StepFaces::kPatch);
  ASSERT_FALSE(solid.ok());
  EXPECT_EQ(solid.error().code, ExitCode::kInternal);
  EXPECT_NE(solid.error().message.find("inwards"), std::string::npos) << solid.error().message;
}

TEST(BuildSolid, OpenSurfaceIsRejected) {
  PatchSurface s = test_sphere();
  s.adjacency[3][1] = {};  // and its neighbour still links back: asymmetric
  Result<TopoDS_Solid> solid = brep::build_solid(s, StepFaces::kPatch);
  ASSERT_FALSE(solid.ok());
  EXPECT_EQ(solid.error().code, ExitCode::kInternal);
  EXPECT_NE(solid.error().message.find("patch 3 side 1"), std::string::npos)
      << solid.error().message;
}

// ---------------------------------------------------------------- face blocks

// Every patch in exactly one strip, strips within one segment, consecutive cells
// neighbours.
void expect_partition(const PatchSurface& s, const std::vector<brep::FaceBlock>& blocks) {
  std::vector<int> seen(s.patches.size(), 0);
  for (const brep::FaceBlock& b : blocks) {
    ASSERT_EQ(b.patches.size(), b.rotation.size());
    ASSERT_FALSE(b.patches.empty());
    for (std::size_t k = 0; k < b.patches.size(); ++k) {
      const int p = b.patches[k];
      ++seen[static_cast<std::size_t>(p)];
      EXPECT_EQ(s.patches[static_cast<std::size_t>(p)].segment,
                s.patches[static_cast<std::size_t>(b.patches[0])].segment);
      if (k + 1 == b.patches.size()) continue;
      bool linked = false;
      for (const PatchSide& l : s.adjacency[static_cast<std::size_t>(p)]) {
        linked = linked || l.patch == b.patches[k + 1];
      }
      EXPECT_TRUE(linked) << "cells " << k << ", " << k + 1;
    }
  }
  for (int n : seen) EXPECT_EQ(n, 1);
}

TEST(FaceBlocks, TorusStripsNeverCloseARing) {
  const PatchSurface s = test_torus();  // 12 x 8 patches, periodic both ways
  const auto blocks = brep::face_blocks(s, StepFaces::kSegment);
  expect_partition(s, blocks);
  // The longest strips run around the 12-patch rings but stop one short of closing them
  // (the face would meet itself along an edge); the patches left over make shorter ones.
  std::size_t longest = 0;
  for (const auto& b : blocks) longest = std::max(longest, b.patches.size());
  EXPECT_EQ(longest, 11u);
  EXPECT_LE(blocks.size(), 16u);
}

TEST(FaceBlocks, SegmentsAreNotMerged) {
  PatchSurface s = test_torus();
  for (std::size_t p = 0; p < s.patches.size(); ++p) {
    s.patches[p].segment = (p % 12) < 6 ? Segment::kLeftArm : Segment::kRightArm;
  }
  const auto blocks = brep::face_blocks(s, StepFaces::kSegment);
  expect_partition(s, blocks);
  for (const auto& b : blocks) EXPECT_LE(b.patches.size(), 8u);
}

TEST(FaceBlocks, PatchModeIsOneFacePerPatchInOrder) {
  const PatchSurface s = test_sphere();
  const auto blocks = brep::face_blocks(s, StepFaces::kPatch);
  ASSERT_EQ(blocks.size(), s.patches.size());
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    EXPECT_EQ(blocks[i].patches, std::vector<int>{static_cast<int>(i)});
  }
}

// ---------------------------------------------------------------- STEP and IGES files

struct Sample {
  PatchSurface surface;
  SurfaceMeasures measures;
  ExportInput input() const { return {&surface, &measures, "test_body", {}}; }
};

Sample sample_of(PatchSurface s) {
  Sample x{std::move(s), {}};
  x.measures = measure_surface(x.surface);
  return x;
}

TEST(WriteStep, SphereEverySchemaReadsBackAsTheSameSolid) {
  const fs::path d = scratch_dir("sphere_step");
  const Sample x = sample_of(test_sphere());
  const std::array<const char*, 3> identifiers = {"AUTOMOTIVE_DESIGN", "AP242_MANAGED_MODEL",
                                                  "CONFIG_CONTROL_DESIGN"};
  for (std::size_t k = 0; k < kSchemas.size(); ++k) {
    const std::string path = (d / ("sphere" + std::to_string(k) + ".step")).string();
    const Status st = write_step(path, x.input(), kSchemas[k], StepFaces::kPatch);
    ASSERT_TRUE(st.ok()) << st.error().message;
    expect_solid(read_step(path), x.measures, static_cast<int>(x.surface.patches.size()));
    const std::string text = slurp(path);
    EXPECT_NE(text.find(identifiers[k]), std::string::npos) << identifiers[k];
    EXPECT_NE(text.find("MANIFOLD_SOLID_BREP"), std::string::npos);
    EXPECT_NE(text.find("CLOSED_SHELL"), std::string::npos);
    EXPECT_NE(text.find("B_SPLINE_SURFACE_WITH_KNOTS"), std::string::npos);
    EXPECT_EQ(text.find("RATIONAL_B_SPLINE_SURFACE"), std::string::npos);
    EXPECT_NE(text.find("SI_UNIT(.MILLI.,.METRE.)"), std::string::npos);
    EXPECT_NE(text.find("'test_body'"), std::string::npos);
    EXPECT_NE(text.find("volume_mm3="), std::string::npos);
  }
  EXPECT_EQ(files_in(d), kSchemas.size());  // no temporary left
}

TEST(WriteStep, ParameterCurvesOnlyWhenAskedAndTheSameSolidEitherWay) {
  const fs::path d = scratch_dir("pcurves");
  const Sample x = sample_of(test_sphere());
  std::size_t size[2] = {0, 0};
  for (bool pcurves : {false, true}) {
    const std::string path = (d / (pcurves ? "with.step" : "without.step")).string();
    ASSERT_TRUE(write_step(path, x.input(), StepSchema::kAP214, StepFaces::kPatch, pcurves).ok());
    // The reader makes the lines the file leaves out: a valid closed solid either way.
    expect_solid(read_step(path), x.measures, static_cast<int>(x.surface.patches.size()));
    const std::string text = slurp(path);
    EXPECT_EQ(text.find("PCURVE") != std::string::npos, pcurves);
    EXPECT_EQ(text.find("SURFACE_CURVE") != std::string::npos, pcurves);
    size[pcurves] = text.size();
  }
  EXPECT_LT(size[0], size[1]);
  // An IGES file written after a STEP file without them, in the same process, is the
  // one written after a STEP file with them (its trimming curves keep both halves).
  std::string igs[2];
  for (bool pcurves : {false, true}) {
    const std::string step = (d / "before.step").string(), path = (d / "after.igs").string();
    ASSERT_TRUE(write_step(step, x.input(), StepSchema::kAP214, StepFaces::kPatch, pcurves).ok());
    ASSERT_TRUE(write_iges(path, x.input(), IgesForm::kTrimmedFaces).ok());
    igs[pcurves] = slurp(path);
  }
  EXPECT_EQ(igs[0].size(), igs[1].size());  // the same but for the time stamps
}

TEST(WriteStep, AreaAndVolumeAreValidationPropertiesOfTheProduct) {
  const fs::path d = scratch_dir("props");
  const Sample x = sample_of(test_sphere());
  for (StepSchema schema : kSchemas) {
    const std::string path = (d / "props.step").string();
    ASSERT_TRUE(write_step(path, x.input(), schema, StepFaces::kPatch).ok());
    STEPCAFControl_Reader reader;
    reader.SetPropsMode(Standard_True);
    reader.SetNameMode(Standard_True);
    ASSERT_EQ(reader.ReadFile(path.c_str()), IFSelect_RetDone);
    Handle(TDocStd_Document) doc;
    XCAFApp_Application::GetApplication()->NewDocument("MDTV-XCAF", doc);
    ASSERT_TRUE(reader.Transfer(doc));
    TDF_LabelSequence labels;
    XCAFDoc_DocumentTool::ShapeTool(doc->Main())->GetFreeShapes(labels);
    ASSERT_EQ(labels.Length(), 1);
    double area = 0, volume = 0;
    EXPECT_TRUE(XCAFDoc_Area::Get(labels.Value(1), area)) << static_cast<int>(schema);
    EXPECT_TRUE(XCAFDoc_Volume::Get(labels.Value(1), volume)) << static_cast<int>(schema);
    EXPECT_LT(rel(area, x.measures.area_mm2), 1e-12);
    EXPECT_LT(rel(volume, x.measures.volume_mm3), 1e-12);
    XCAFApp_Application::GetApplication()->Close(doc);
  }
}

TEST(WriteStep, SegmentFacesAreFewerAndTheSameSolid) {
  const fs::path d = scratch_dir("torus_step");
  const Sample x = sample_of(test_torus());
  const std::string path = (d / "torus.stp").string();
  ASSERT_TRUE(write_step(path, x.input(), StepSchema::kAP214, StepFaces::kSegment).ok());
  expect_solid(read_step(path), x.measures,
               static_cast<int>(brep::face_blocks(x.surface, StepFaces::kSegment).size()));
}

TEST(WriteIges, SphereTrimmedFacesAndBrepSolid) {
  const fs::path d = scratch_dir("sphere_iges");
  const Sample x = sample_of(test_sphere());
  const int n = static_cast<int>(x.surface.patches.size());

  const std::string faces = (d / "faces.igs").string();
  ASSERT_TRUE(write_iges(faces, x.input(), IgesForm::kTrimmedFaces).ok());
  const TopoDS_Shape loose = read_iges(faces);
  ASSERT_FALSE(loose.IsNull());
  EXPECT_EQ(count(loose, TopAbs_SOLID), 0);
  EXPECT_EQ(count(loose, TopAbs_FACE), n);
  EXPECT_LT(rel(props_of(loose).area, x.measures.area_mm2), kFigureRelTol);
  BRepBuilderAPI_Sewing sewing(1e-6);  // what a receiver does with trimmed faces
  sewing.Add(loose);
  sewing.Perform();
  EXPECT_EQ(count(sewing.SewedShape(), TopAbs_SHELL), 1);
  EXPECT_EQ(sewing.NbFreeEdges(), 0);
  const std::string text = slurp(faces);
  EXPECT_NE(text.find("test_body"), std::string::npos);
  EXPECT_NE(text.find("faces.igs"), std::string::npos);  // file name, not the temporary's
  EXPECT_EQ(text.find(".tmp-"), std::string::npos);

  const std::string solid = (d / "solid.iges").string();
  ASSERT_TRUE(write_iges(solid, x.input(), IgesForm::kBrepSolid).ok());
  expect_solid(read_iges(solid), x.measures, n);
  EXPECT_EQ(files_in(d), 2u);
}

TEST(WriteSelection, PartOfTheSphereIsAnOpenShellOfTheWholesFaces) {
  const fs::path d = scratch_dir("sphere_part");
  const Sample x = sample_of(test_sphere());
  const std::vector<int> part = {0, 1, 2, 9, 10};
  const SurfaceMeasures pm = measure_selection(x.surface, x.measures, part);
  ASSERT_GT(pm.area_mm2, 0);
  ExportInput in{&x.surface, &pm, "part", {}};
  in.selection = part;
  const std::string step = (d / "part.step").string(), iges = (d / "part.igs").string();
  ASSERT_TRUE(write_step(step, in, StepSchema::kAP214, StepFaces::kPatch).ok());
  ASSERT_TRUE(write_iges(iges, in, IgesForm::kTrimmedFaces).ok());
  for (const std::string& path : {step, iges}) {
    const TopoDS_Shape shape = path == step ? read_step(path) : read_iges(path);
    ASSERT_FALSE(shape.IsNull()) << path;
    EXPECT_EQ(count(shape, TopAbs_SOLID), 0) << path;
    ASSERT_EQ(count(shape, TopAbs_FACE), static_cast<int>(part.size())) << path;
    EXPECT_LT(rel(props_of(shape).area, pm.area_mm2), kFigureRelTol) << path;
    // The faces come in selection order and are the patches themselves.
    int k = 0;
    for (TopExp_Explorer f(shape, TopAbs_FACE); f.More(); f.Next(), ++k) {
      EXPECT_LT(rel(props_of(f.Current()).area, pm.patch_area_mm2[static_cast<std::size_t>(k)]),
                kFigureRelTol)
          << path << " face " << k;
    }
  }
  const std::string text = slurp(step);  // an open part: its area, no volume
  EXPECT_NE(text.find("area_mm2="), std::string::npos);
  EXPECT_EQ(text.find("volume_mm3="), std::string::npos);
  EXPECT_EQ(files_in(d), 2u);

  // A patch that is not in the surface is refused, and nothing is written.
  in.selection = {0, static_cast<int>(x.surface.patches.size())};
  const Status bad =
      write_step((d / "bad.step").string(), in, StepSchema::kAP214, StepFaces::kPatch);
  EXPECT_FALSE(bad.ok());
  EXPECT_EQ(files_in(d), 2u);
}

TEST(WriteStep, SourceDateEpochMakesTheFilesReproducible) {
  const fs::path d = scratch_dir("reproducible");
  const Sample x = sample_of(test_sphere());
  {
    const test::ScopedEnv epoch("SOURCE_DATE_EPOCH", "1000000000");
    for (const char* name : {"a", "b"}) {
      ASSERT_TRUE(write_step((d / (std::string(name) + ".step")).string(), x.input(),
                             StepSchema::kAP214, StepFaces::kPatch)
                      .ok());
      ASSERT_TRUE(write_iges((d / (std::string(name) + ".igs")).string(), x.input(),
                             IgesForm::kTrimmedFaces)
                      .ok());
      if (name[0] == 'a') ::sleep(1);  // a clock-dated header would differ
    }
  }
  const std::string step = slurp(d / "a.step");
  EXPECT_NE(step.find("'2001-09-09T01:46:40'"), std::string::npos);
  // The file names are in the headers: compare with the name replaced.
  const auto same_but_name = [](std::string a, std::string b, const std::string& ext) {
    for (std::string* t : {&a, &b}) {
      const std::string from = (t == &a ? "a" : "b") + ext;
      for (std::size_t at; (at = t->find(from)) != std::string::npos;)
        t->replace(at, from.size(), "x" + ext);
    }
    return a == b;
  };
  EXPECT_TRUE(same_but_name(step, slurp(d / "b.step"), ".step"));
  EXPECT_TRUE(same_but_name(slurp(d / "a.igs"), slurp(d / "b.igs"), ".igs"));
  EXPECT_NE(slurp(d / "a.igs").find("20010909.014640"), std::string::npos);
}

// ---------------------------------------------------------------- the sample body

class SampleBody : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    test::SampleSurface sample = test::reconstruct_sample();
    body_ = new Sample{std::move(sample.surface), sample.measures};
    dir_ = new fs::path(scratch_dir("body"));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete body_;
    delete dir_;
  }
  static Sample* body_;
  static fs::path* dir_;
};
Sample* SampleBody::body_ = nullptr;
fs::path* SampleBody::dir_ = nullptr;

// The default schema (AP214) on the body as converted; the other two on the body at 50 mm
// patches, a quarter of the faces: the schema changes the file's header and product
// entities, not the geometry (WriteStep.SphereEverySchemaReadsBackAsTheSameSolid), and
// OCCT's reader took 14 s a schema on the full body.
TEST_F(SampleBody, StepPerPatchEverySchema) {
  ASSERT_TRUE(body_);
  test::SampleSurface coarse = test::reconstruct_sample(50);
  const Sample coarse_body{std::move(coarse.surface), coarse.measures};
  ASSERT_LT(coarse_body.surface.patches.size(), body_->surface.patches.size() / 3);
  for (std::size_t k = 0; k < kSchemas.size(); ++k) {
    const Sample& b = kSchemas[k] == StepSchema::kAP214 ? *body_ : coarse_body;
    const std::string path = (*dir_ / ("body" + std::to_string(k) + ".step")).string();
    const Status st = write_step(path, b.input(), kSchemas[k], StepFaces::kPatch);
    ASSERT_TRUE(st.ok()) << st.error().message;
    expect_solid(read_step(path), b.measures, static_cast<int>(b.surface.patches.size()));
  }
}

TEST_F(SampleBody, StepSegmentFaces) {
  ASSERT_TRUE(body_);
  const auto blocks = brep::face_blocks(body_->surface, StepFaces::kSegment);
  expect_partition(body_->surface, blocks);
  EXPECT_LT(blocks.size(), body_->surface.patches.size() / 10);
  // The solid as built: BRepGProp integrates each strip with up to 61 Gauss points, so its
  // area is compared with measure_surface's converged one (32 points per patch; the
  // report's 8 points are 4e-6 short on the body's patches). Volume: exact either way.
  Result<TopoDS_Solid> built = brep::build_solid(body_->surface, StepFaces::kSegment);
  ASSERT_TRUE(built.ok()) << built.error().message;
  SurfaceMeasures converged = body_->measures;
  converged.area_mm2 = measure_surface(body_->surface, {32, 1}).area_mm2;
  expect_solid(*built, converged, static_cast<int>(blocks.size()));

  // Read back by OCCT's STEP reader: one valid closed solid of the same faces. Its figures
  // are not asserted: after the reader's transfer the strips integrate 1.5e-5 (area) and
  // 9e-5 (volume) away from the solid written (measured; the per-patch file reads back to
  // 1e-6), and integrating the strips again took a third of the test's time.
  const std::string path = (*dir_ / "body_segments.step").string();
  ASSERT_TRUE(write_step(path, body_->input(), StepSchema::kAP242, StepFaces::kSegment).ok());
  const TopoDS_Shape back = read_step(path);
  ASSERT_FALSE(back.IsNull());
  EXPECT_EQ(count(back, TopAbs_SOLID), 1);
  const Status checked = brep::check_solid(back);
  EXPECT_TRUE(checked.ok()) << checked.error().message;
  EXPECT_EQ(count(back, TopAbs_FACE), static_cast<int>(blocks.size()));
}

TEST_F(SampleBody, IgesBothForms) {
  ASSERT_TRUE(body_);
  const int n = static_cast<int>(body_->surface.patches.size());
  const std::string faces = (*dir_ / "body_faces.igs").string();
  ASSERT_TRUE(write_iges(faces, body_->input(), IgesForm::kTrimmedFaces).ok());
  const TopoDS_Shape loose = read_iges(faces);
  EXPECT_EQ(count(loose, TopAbs_FACE), n);
  EXPECT_LT(rel(props_of(loose).area, body_->measures.area_mm2), kFigureRelTol);
  const std::string solid = (*dir_ / "body_solid.igs").string();
  ASSERT_TRUE(write_iges(solid, body_->input(), IgesForm::kBrepSolid).ok());
  expect_solid(read_iges(solid), body_->measures, n);
}

// ---------------------------------------------------------------- failures

using Writer = std::function<Status(const std::string&, const ExportInput&)>;
const std::array<std::pair<const char*, Writer>, 3> kWriters = {{
    {"step",
     [](const std::string& p, const ExportInput& in) {
       return write_step(p, in, StepSchema::kAP214, StepFaces::kPatch);
     }},
    {"igs", [](const std::string& p,
               const ExportInput& in) { return write_iges(p, in, IgesForm::kTrimmedFaces); }},
    {"iges", [](const std::string& p,
                const ExportInput& in) { return write_iges(p, in, IgesForm::kBrepSolid); }},
}};

void expect_output_error(const Status& s, const std::string& path) {
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ExitCode::kOutput);
  EXPECT_NE(s.error().message.find(path), std::string::npos) << s.error().message;
}

TEST(WriteFailures, MissingDirectory) {
  const fs::path d = scratch_dir("missing");
  const Sample x = sample_of(test_sphere());
  for (const auto& [ext, write] : kWriters) {
    const std::string path = (d / "no" / (std::string("out.") + ext)).string();
    expect_output_error(write(path, x.input()), path);
    EXPECT_FALSE(fs::exists(path));
  }
  EXPECT_EQ(files_in(d), 0u);
}

TEST(WriteFailures, ReadOnlyDirectory) {
  // Root writes through permission bits: sysfs refuses new files to everyone (as in
  // tests/core/atomic_file_test.cpp); otherwise a directory made read-only here.
  const fs::path d = scratch_dir("readonly");
  const Sample x = sample_of(test_sphere());
  const fs::path dir = ::geteuid() == 0 ? fs::path("/sys") : d;
  if (::geteuid() != 0) fs::permissions(d, fs::perms::owner_read | fs::perms::owner_exec);
  for (const auto& [ext, write] : kWriters) {
    const std::string path = (dir / (std::string("bodyskin_out.") + ext)).string();
    expect_output_error(write(path, x.input()), path);
    EXPECT_FALSE(fs::exists(path));
  }
  fs::permissions(d, fs::perms::owner_all);
  EXPECT_EQ(files_in(d), 0u);
}

TEST(WriteFailures, DiskFull) {
  // A file-size limit fails writes past 16 KiB (EFBIG) as a full disk fails them
  // (ENOSPC): the writer must report it and nothing may be left. Every file here is
  // larger than the limit.
  const fs::path d = scratch_dir("full");
  const Sample x = sample_of(test_sphere());
  std::vector<std::pair<std::string, Status>> results;
  {
    const test::FileSizeLimit limit(16 << 10);
    ASSERT_TRUE(limit.ok());
    for (const auto& [ext, write] : kWriters) {
      const std::string path = (d / (std::string("full.") + ext)).string();
      results.emplace_back(path, write(path, x.input()));
    }
  }
  for (const auto& [path, status] : results) expect_output_error(status, path);
  EXPECT_EQ(files_in(d), 0u);
}

TEST(WriteFailures, SurfaceThatIsNotClosedLeavesNoFile) {
  const fs::path d = scratch_dir("open");
  Sample x = sample_of(test_sphere());
  x.surface.adjacency[0][1] = {};
  for (const auto& [ext, write] : kWriters) {
    const Status s = write((d / (std::string("open.") + ext)).string(), x.input());
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().code, ExitCode::kInternal);
  }
  EXPECT_EQ(files_in(d), 0u);
}

}  // namespace
}  // namespace bodyskin
