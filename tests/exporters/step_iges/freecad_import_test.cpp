// The STEP and IGES files as a FreeCAD 0.20 user gets them: written by the library,
// imported headless by freecadcmd (freecad_import_check.py: Part.read, isValid, closed
// shells, Area and Volume within 1e-6 relative of measure_surface's figures, the ones the
// report prints). One freecadcmd run checks every file (its start-up costs ~1 s). The body
// here is the sample at 50 mm patches (~1,200 faces): the sample at the default patch size
// (~5,000 faces, per-patch AP214, as the CLI writes it) is read by FreeCAD in
// freecad_plugin_headless (TestBodySkin.ImportDefaultPatchSizeTest), and importing it
// again here took 35 s of the suite's CPU for the same reader.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "exporters/step_iges/brep.h"
#include "exporters/step_iges/step_iges.h"
#include "io/scan_reader.h"
#include "measure/measure.h"
#include "measure/test_surfaces.h"
#include "reconstruct/reconstruct.h"
#include "sample_body.h"

namespace bodyskin {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(FreeCadImport, StepAndIgesOfSphereAndBodyAreValidClosedSolidsWithTheFigures) {
  ASSERT_TRUE(fs::exists(BODYSKIN_FREECADCMD))
      << "freecadcmd not found (tools/install-deps.sh installs FreeCAD)";
  const fs::path dir =
      fs::temp_directory_path() / ("bodyskin_freecad_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "home");

  const PatchSurface sphere =
      test::bspline_surface(test::sphere_grid(8, 4, 100.0, {10, -20, 900}, 0.1, 7), false).surface;
  const SurfaceMeasures sphere_m = measure_surface(sphere);
  const test::SampleSurface sample = test::reconstruct_sample(50);
  const PatchSurface& body = sample.surface;
  const SurfaceMeasures& body_m = sample.measures;

  nlohmann::json cases = nlohmann::json::array();
  auto add = [&](const std::string& name, const PatchSurface& s, const SurfaceMeasures& m,
                 const char* kind, std::size_t faces, auto write, bool figures = true) {
    const std::string path = (dir / name).string();
    const Status st = write(path, ExportInput{&s, &m, "freecad_check", {}});
    ASSERT_TRUE(st.ok()) << st.error().message;
    cases.push_back({{"file", path},
                     {"kind", kind},
                     {"faces", faces},
                     {"figures", figures},
                     {"area_mm2", m.area_mm2},
                     {"volume_mm3", m.volume_mm3}});
  };
  auto step = [](StepSchema schema, StepFaces faces) {
    return [=](const std::string& p, const ExportInput& in) {
      return write_step(p, in, schema, faces);
    };
  };
  auto iges = [](IgesForm form) {
    return [=](const std::string& p, const ExportInput& in) { return write_iges(p, in, form); };
  };
  const std::size_t n = sphere.patches.size();
  add("sphere_ap214.step", sphere, sphere_m, "solid", n,
      step(StepSchema::kAP214, StepFaces::kPatch));
  add("sphere_ap242.step", sphere, sphere_m, "solid", n,
      step(StepSchema::kAP242, StepFaces::kPatch));
  add("sphere_ap203.step", sphere, sphere_m, "solid", n,
      step(StepSchema::kAP203, StepFaces::kPatch));
  add("sphere_segments.step", sphere, sphere_m, "solid",
      brep::face_blocks(sphere, StepFaces::kSegment).size(),
      step(StepSchema::kAP214, StepFaces::kSegment));
  add("sphere_faces.igs", sphere, sphere_m, "faces", n, iges(IgesForm::kTrimmedFaces));
  add("sphere_solid.igs", sphere, sphere_m, "solid", n, iges(IgesForm::kBrepSolid));
  add("body.step", body, body_m, "solid", body.patches.size(),
      step(StepSchema::kAP214, StepFaces::kPatch));
  // Body strips: valid, closed, the faces; figures not asserted (OCCT's STEP transfer
  // shifts them by 1.5e-5 / 9e-5, see step_iges_test.cpp, SampleBody.StepSegmentFaces).
  add("body_segments.step", body, body_m, "solid",
      brep::face_blocks(body, StepFaces::kSegment).size(),
      step(StepSchema::kAP242, StepFaces::kSegment), false);
  add("body_solid.igs", body, body_m, "solid", body.patches.size(), iges(IgesForm::kBrepSolid));
  const fs::path json = dir / "cases.json";
  std::ofstream(json) << cases.dump(1);

  // freecadcmd writes its configuration under HOME: a scratch one. Inputs go through the
  // environment (extra arguments would be opened as documents).
  const fs::path log = dir / "freecad.log";
  const std::string cmd =
      "HOME='" + (dir / "home").string() + "' BODYSKIN_FREECAD_CASES='" + json.string() +
      "' '" BODYSKIN_FREECADCMD "' '" BODYSKIN_FREECAD_SCRIPT "' < /dev/null > '" + log.string() +
      "' 2>&1";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status)) << cmd;
  EXPECT_EQ(WEXITSTATUS(status), 0) << slurp(log);
  const std::string out = slurp(log);
  std::printf("%s", out.substr(out.find('\n', out.rfind('#')) + 1).c_str());  // past the banner
  for (const auto& c : cases) {
    const std::string name = fs::path(c["file"].get<std::string>()).filename().string();
    EXPECT_NE(out.find(name + ": ok"), std::string::npos) << name << "\n" << out;
  }
  if (!HasFailure()) fs::remove_all(dir);
}

}  // namespace
}  // namespace bodyskin
