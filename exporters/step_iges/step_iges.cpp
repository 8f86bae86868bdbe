#include "exporters/step_iges/step_iges.h"

#include <APIHeaderSection_MakeHeader.hxx>
#include <BRep_Builder.hxx>
#include <BRep_Tool.hxx>
#include <IFSelect_ReturnStatus.hxx>
#include <IGESControl_Controller.hxx>
#include <IGESControl_Writer.hxx>
#include <IGESData_GlobalSection.hxx>
#include <IGESData_IGESModel.hxx>
#include <Interface_HArray1OfHAsciiString.hxx>
#include <Interface_Static.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Message_Printer.hxx>
#include <STEPCAFControl_Controller.hxx>
#include <STEPCAFControl_Writer.hxx>
#include <STEPControl_Writer.hxx>
#include <Standard_Failure.hxx>
#include <TCollection_HAsciiString.hxx>
#include <TDataStd_Name.hxx>
#include <TDocStd_Document.hxx>
#include <TopExp.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Shell.hxx>
#include <XCAFApp_Application.hxx>
#include <XCAFDoc_Area.hxx>
#include <XCAFDoc_DocumentTool.hxx>
#include <XCAFDoc_ShapeTool.hxx>
#include <XCAFDoc_Volume.hxx>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <vector>

#include "core/atomic_file.h"
#include "core/source_date.h"
#include "exporters/step_iges/brep.h"

// How the STEP and IGES files are made (the contracts are in step_iges.h).
//
// Both write one solid: the closed B-rep built directly from the patch adjacency
// (exporters/step_iges/brep.h), checked (one closed shell, every edge in two faces,
// positive volume) before anything is written; BRepCheck_Analyzer runs in the tests. Faces
// are exact: non-rational bicubic B-spline surfaces whose poles are the patches' control
// points. Units are millimetres. Both write under a temporary name beside `path` and rename
// it into place only when the writer reports success and the file is complete. The area
// and volume in the STEP file are in.measures' (measure_surface's result for in.surface).
//
// STEP: schema AP214 (AUTOMOTIVE_DESIGN), AP242 or AP203 (CONFIG_CONTROL_DESIGN). One
// MANIFOLD_SOLID_BREP over a CLOSED_SHELL of B_SPLINE_SURFACE_WITH_KNOTS faces:
//  - StepFaces::kPatch: one face per patch (knots {0, 1}, multiplicity 4);
//  - StepFaces::kSegment: a few faces per body segment, each a maximal regular block of
//    that segment's patches merged into one multi-span B-spline with interior knots of
//    multiplicity 3 (the same surface exactly; the head of brep.cpp says how blocks are
//    chosen and why a segment is not a single face).
// The area (mm2) and volume (mm3) are STEP validation properties of the solid
// (PROPERTY_DEFINITION 'geometric validation property', written by STEPCAFControl_Writer
// from XCAFDoc_Area / XCAFDoc_Volume), and the header's FILE_DESCRIPTION repeats them in
// words. Edges carry their 3D curve only (EDGE_CURVE over a B_SPLINE_CURVE_WITH_KNOTS)
// unless `pcurves`: then each is a SURFACE_CURVE with its line in the parameter plane of
// both faces as well (one third of the file and of the write time, measured by
// bench_step_iges; OCCT's and FreeCAD's readers make the same lines when they are missing,
// and read both files as the same valid solid).
//
// IGES: the global section names the product (in.product_name) and the file.
//
// CadWriter keeps each solid it builds for the next output, so that
// `-o body.step -o body.igs` builds the B-rep once.

namespace bodyskin {

namespace {

namespace fs = std::filesystem;

const char* schema_name(StepSchema s) {  // values of "write.step.schema" in OCCT 7.6
  switch (s) {
    case StepSchema::kAP242:
      return "AP242DIS";
    case StepSchema::kAP203:
      return "AP203";
    case StepSchema::kAP214:
      break;
  }
  return "AP214IS";
}

// OCCT's translators report statistics through the default messenger, on stdout, where
// the CLI may be writing its report: only failures get through during a write.
class QuietTranslators {
 public:
  QuietTranslators() {
    const Message_SequenceOfPrinters& printers = Message::DefaultMessenger()->Printers();
    for (int i = 1; i <= printers.Length(); ++i) {
      levels_.push_back(printers.Value(i)->GetTraceLevel());
      printers.Value(i)->SetTraceLevel(Message_Fail);
    }
  }
  ~QuietTranslators() {
    const Message_SequenceOfPrinters& printers = Message::DefaultMessenger()->Printers();
    for (int i = 1; i <= printers.Length() && i <= static_cast<int>(levels_.size()); ++i) {
      printers.Value(i)->SetTraceLevel(levels_[static_cast<std::size_t>(i - 1)]);
    }
  }
  QuietTranslators(const QuietTranslators&) = delete;
  QuietTranslators& operator=(const QuietTranslators&) = delete;

 private:
  std::vector<Message_Gravity> levels_;
};

Status check_input(const std::string& path, const ExportInput& in) {
  if (!in.surface || !in.measures) {
    return Error{ExitCode::kInternal, path + ": export input without a surface or measures"};
  }
  if (Status s = check_selection(in); !s.ok())
    return Error{s.error().code, path + ": " + s.error().message};
  return ok_status();
}

std::string figures(const ExportInput& in) {
  std::ostringstream s;
  s.precision(17);
  if (!in.selection.empty()) {
    s << "bodyskin patch surface, " << in.selection.size()
      << " of its patches; area_mm2=" << in.measures->area_mm2;
  } else {
    s << "bodyskin patch surface; area_mm2=" << in.measures->area_mm2
      << "; volume_mm3=" << in.measures->volume_mm3;
  }
  return s.str();
}

// OCCT's writers report some stream failures only through the stream, and a STEP file
// cut short by a full disk can still come back IFSelect_RetDone from a buffered writer:
// a complete file ends with `tail` (a few trailing blanks allowed).
Status check_complete(const std::string& path, const std::string& written,
                      const std::string& tail) {
  std::ifstream in(written, std::ios::binary);
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (!in || size < static_cast<std::streamoff>(tail.size())) {
    return output_error(path + ": the writer left an empty or unreadable file");
  }
  const std::streamoff keep = std::min<std::streamoff>(size, 256);
  std::string end(static_cast<std::size_t>(keep), '\0');
  in.seekg(size - keep);
  in.read(end.data(), keep);
  const auto last = end.find_last_not_of(" \r\n");
  if (in && last != std::string::npos) end.resize(last + 1);
  if (!in || last == std::string::npos || end.size() < tail.size() ||
      end.compare(end.size() - tail.size(), tail.size(), tail) != 0) {
    return output_error(path + ": the file is incomplete (disk full?)");
  }
  return ok_status();
}

// A file buffer that ignores flush requests (std::endl, std::flush): it writes when its
// 1 MiB buffer is full and when closed, where an error shows.
class LineBufferedFile : public std::filebuf {
 public:
  LineBufferedFile() : buffer_(std::size_t{1} << 20) {
    pubsetbuf(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
  }
  bool open(const std::string& path) {
    return std::filebuf::open(path, std::ios::binary | std::ios::out | std::ios::trunc) != nullptr;
  }

 protected:
  int sync() override { return 0; }

 private:
  std::vector<char> buffer_;
};

}  // namespace

struct CadWriter::Solids {
  std::optional<Result<TopoDS_Solid>> by_faces[2];  // StepFaces::kPatch, kSegment
  std::optional<Result<TopoDS_Shape>> part;         // ExportInput::selection's faces
};

CadWriter::CadWriter(const ExportInput& in) : in_(in), solids_(std::make_unique<Solids>()) {}
CadWriter::~CadWriter() = default;

namespace {

// The solid with `faces`, built on first use.
Result<TopoDS_Solid>& solid_of(CadWriter::Solids& solids, const PatchSurface& surface,
                               StepFaces faces) {
  auto& slot = solids.by_faces[faces == StepFaces::kPatch ? 0 : 1];
  if (!slot) slot = brep::build_solid(surface, faces, brep::SolidCheck::kTopology);
  return *slot;
}

// What is written: the solid with `faces`, or, for a selection (checked by check_input),
// the selected patches' faces of the per-patch solid (its i-th face is patch i) in one
// open shell.
Result<TopoDS_Shape> shape_of(CadWriter::Solids& solids, const ExportInput& in, StepFaces faces) {
  if (in.selection.empty()) {
    const Result<TopoDS_Solid>& solid = solid_of(solids, *in.surface, faces);
    BODYSKIN_TRY(solid);
    return TopoDS_Shape(*solid);
  }
  if (faces != StepFaces::kPatch) {
    return usage_error("a selection of patches is written one face per patch (--faces patch)");
  }
  if (!solids.part) {
    const Result<TopoDS_Solid>& solid = solid_of(solids, *in.surface, StepFaces::kPatch);
    BODYSKIN_TRY(solid);
    try {
      TopTools_IndexedMapOfShape face_map;
      TopExp::MapShapes(*solid, TopAbs_FACE, face_map);
      BRep_Builder builder;
      TopoDS_Shell shell;
      builder.MakeShell(shell);
      for (int p : in.selection) builder.Add(shell, TopoDS::Face(face_map(p + 1)));
      shell.Closed(BRep_Tool::IsClosed(shell));
      solids.part = TopoDS_Shape(shell);
    } catch (const Standard_Failure& e) {
      solids.part = Result<TopoDS_Shape>(
          Error{ExitCode::kInternal, std::string("OpenCASCADE: ") + e.GetMessageString()});
    }
  }
  return *solids.part;
}

// SOURCE_DATE_EPOCH as the file's date, when it is set (core/source_date.h; the CLI has
// checked it, a malformed value is left to the clock here). UTC.
std::optional<std::tm> source_date() {
  const auto epoch = source_date_epoch();
  if (!epoch.ok() || !*epoch) return std::nullopt;
  std::tm tm{};
  if (!gmtime_r(&**epoch, &tm)) return std::nullopt;
  return tm;
}

}  // namespace

Status write_step(const std::string& path, const ExportInput& in, StepSchema schema,
                  StepFaces faces, bool pcurves) {
  return CadWriter(in).write_step(path, schema, faces, pcurves);
}

Status write_iges(const std::string& path, const ExportInput& in, IgesForm form) {
  return CadWriter(in).write_iges(path, form);
}

Status CadWriter::prepare(StepFaces faces) {
  BODYSKIN_RETURN_IF_ERROR(check_input("solid", in_));
  const Result<TopoDS_Solid>& solid = solid_of(*solids_, *in_.surface, faces);
  BODYSKIN_TRY(solid);
  if (faces != StepFaces::kPatch) return prepare(StepFaces::kPatch);  // IGES' faces
  return ok_status();
}

Status CadWriter::write_step(const std::string& path, StepSchema schema, StepFaces faces,
                             bool pcurves) {
  const ExportInput& in = in_;
  BODYSKIN_RETURN_IF_ERROR(check_input(path, in));
  const Result<TopoDS_Shape> shape = shape_of(*solids_, in, faces);
  if (!shape.ok()) return Error{shape.error().code, path + ": " + shape.error().message};
  Result<AtomicPath> out = AtomicPath::create(path);
  BODYSKIN_TRY(out);
  const QuietTranslators quiet;
  Handle(TDocStd_Document) doc;
  const Handle(XCAFApp_Application) app = XCAFApp_Application::GetApplication();
  try {
    // The writer's model takes the schema when it is made: statics first.
    STEPCAFControl_Controller::Init();
    Interface_Static::SetCVal("write.step.schema", schema_name(schema));
    Interface_Static::SetCVal("write.step.unit", "MM");
    Interface_Static::SetCVal("xstep.cascade.unit", "MM");
    Interface_Static::SetIVal("write.surfacecurve.mode", pcurves ? 1 : 0);
    STEPCAFControl_Writer writer;
    app->NewDocument("MDTV-XCAF", doc);
    XCAFDoc_DocumentTool::SetLengthUnit(doc, 1.0, UnitsMethods_LengthUnit_Millimeter);
    const Handle(XCAFDoc_ShapeTool) shapes = XCAFDoc_DocumentTool::ShapeTool(doc->Main());
    const TDF_Label label = shapes->AddShape(*shape, Standard_False);
    TDataStd_Name::Set(label, TCollection_ExtendedString(in.product_name.c_str(), true));
    XCAFDoc_Area::Set(label, in.measures->area_mm2);
    if (in.selection.empty()) XCAFDoc_Volume::Set(label, in.measures->volume_mm3);
    writer.SetNameMode(Standard_True);
    writer.SetPropsMode(Standard_True);
    if (!writer.Transfer(doc, STEPControl_AsIs)) {
      app->Close(doc);
      return output_error(path + ": the STEP translation of the solid failed");
    }
    APIHeaderSection_MakeHeader header(writer.ChangeWriter().Model());
    header.SetName(new TCollection_HAsciiString(fs::path(path).filename().string().c_str()));
    header.SetOriginatingSystem(new TCollection_HAsciiString("bodyskin"));
    Handle(Interface_HArray1OfHAsciiString) description = new Interface_HArray1OfHAsciiString(1, 1);
    description->SetValue(1, new TCollection_HAsciiString(figures(in).c_str()));
    header.SetDescription(description);
    if (const std::optional<std::tm> date = source_date()) {
      char stamp[32];
      std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%S", &*date);
      header.SetTimeStamp(new TCollection_HAsciiString(stamp));
    }
    const IFSelect_ReturnStatus status = writer.ChangeWriter().Write(out->temp_path().c_str());
    app->Close(doc);
    if (status != IFSelect_RetDone) {
      return output_error(path + ": the STEP writer failed (status " + std::to_string(status) +
                          ")");
    }
  } catch (const Standard_Failure& e) {
    if (!doc.IsNull()) app->Close(doc);
    return output_error(path + ": OpenCASCADE: " + e.GetMessageString());
  }
  BODYSKIN_RETURN_IF_ERROR(check_complete(path, out->temp_path(), "END-ISO-10303-21;"));
  return out->commit();
}

Status CadWriter::write_iges(const std::string& path, IgesForm form) {
  const ExportInput& in = in_;
  BODYSKIN_RETURN_IF_ERROR(check_input(path, in));
  const Result<TopoDS_Shape> shape = shape_of(*solids_, in, StepFaces::kPatch);
  if (!shape.ok()) return Error{shape.error().code, path + ": " + shape.error().message};
  Result<AtomicPath> out = AtomicPath::create(path);
  BODYSKIN_TRY(out);
  const QuietTranslators quiet;
  try {
    IGESControl_Controller::Init();
    const int brep_mode = form == IgesForm::kBrepSolid ? 1 : 0;
    Interface_Static::SetCVal("write.iges.unit", "MM");
    Interface_Static::SetIVal("write.iges.brep.mode", brep_mode);
    // A STEP write before this one in the process may have turned them off: trimming
    // curves of IGES faces keep both representations.
    Interface_Static::SetIVal("write.surfacecurve.mode", 1);
    IGESControl_Writer writer("MM", brep_mode);
    if (!writer.AddShape(*shape)) return output_error(path + ": the IGES translation failed");
    writer.ComputeModel();
    IGESData_GlobalSection global = writer.Model()->GlobalSection();
    global.SetFileName(new TCollection_HAsciiString(fs::path(path).filename().string().c_str()));
    global.SetSendName(new TCollection_HAsciiString(in.product_name.c_str()));
    global.SetSystemId(new TCollection_HAsciiString("bodyskin"));
    global.SetIGESVersion(11);  // IGES 5.3
    if (const std::optional<std::tm> d = source_date()) {
      const Handle(TCollection_HAsciiString) date = IGESData_GlobalSection::NewDateString(
          d->tm_year + 1900, d->tm_mon + 1, d->tm_mday, d->tm_hour, d->tm_min, d->tm_sec);
      global.SetDate(date);
      global.SetLastChangeDate(date);
    }
    writer.Model()->SetGlobalSection(global);
    // OCCT's IGES writer ends every 80-column line with std::endl: with a plain
    // ofstream that is one write(2) per line (350,000 on the sample body).
    LineBufferedFile file;
    if (!file.open(out->temp_path())) return output_error(path + ": cannot write the IGES file");
    std::ostream os(&file);
    const bool written = writer.Write(os);
    const bool closed = file.close() != nullptr;
    if (!written || !os || !closed) return output_error(path + ": the IGES writer failed");
  } catch (const Standard_Failure& e) {
    return output_error(path + ": OpenCASCADE: " + e.GetMessageString());
  }
  return out->commit();
}

}  // namespace bodyskin
