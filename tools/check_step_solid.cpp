// check_step_solid FILE.step...: each file's solids read by OCCT's STEP reader and checked
// as a CAD kernel would before a boolean: the topology and BRepCheck_Analyzer
// (brep::check_solid) and the pairs of faces that interfere (brep::self_interfering_face_pairs,
// BOPAlgo_ArgumentAnalyzer). Prints a line a file; exit 1 when one is not a valid solid or
// its faces interfere. Slow: about two minutes for a body of 5,000 faces.
#include <STEPControl_Reader.hxx>
#include <TopExp_Explorer.hxx>
#include <TopoDS_Shape.hxx>
#include <chrono>
#include <cstdio>

#include "exporters/step_iges/brep.h"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: check_step_solid FILE.step...\n");
    return 2;
  }
  int bad = 0;
  for (int i = 1; i < argc; ++i) {
    STEPControl_Reader reader;
    if (reader.ReadFile(argv[i]) != IFSelect_RetDone || reader.TransferRoots() == 0) {
      std::printf("%s: not read\n", argv[i]);
      ++bad;
      continue;
    }
    const TopoDS_Shape shape = reader.OneShape();
    int faces = 0;
    for (TopExp_Explorer x(shape, TopAbs_FACE); x.More(); x.Next()) ++faces;
    const auto t0 = std::chrono::steady_clock::now();
    const bodyskin::Status valid = bodyskin::brep::check_solid(shape);
    const bodyskin::Result<int> pairs = bodyskin::brep::self_interfering_face_pairs(shape);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%s: %d faces, %s, %s (%.0f s)\n", argv[i], faces,
                valid.ok() ? "valid closed solid" : valid.error().message.c_str(),
                pairs.ok() ? (std::to_string(*pairs) + " interfering face pairs").c_str()
                           : pairs.error().message.c_str(),
                s);
    if (!valid.ok() || !pairs.ok() || *pairs > 0) ++bad;
  }
  return bad > 0 ? 1 : 0;
}
