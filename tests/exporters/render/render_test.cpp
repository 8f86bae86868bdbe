#include <gtest/gtest.h>

#include <Image_AlienPixMap.hxx>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>

#include "exporters/render/render_views.h"
#include "io/scan_reader.h"
#include "reconstruct/reconstruct.h"
#include "test_files.h"

namespace bodyskin {
namespace {

namespace fs = std::filesystem;

const Reconstruction& sample() {
  static const Reconstruction r = [] {
    auto scan = read_scan(BODYSKIN_SAMPLES_DIR "/neutral_scan.ply");
    if (!scan.ok()) throw std::runtime_error(scan.error().message);
    auto rec = reconstruct(std::move(scan).value(), {});
    if (!rec.ok()) throw std::runtime_error(rec.error().message);
    return std::move(rec).value();
  }();
  return r;
}

// Share of the picture's pixels that are not the white background, and whether the
// middle one is.
struct Coverage {
  double share = 0;
  bool middle = false;
};
std::optional<Coverage> read_coverage(const fs::path& png, int width, int height) {
  Image_AlienPixMap image;
  if (!image.Load(TCollection_AsciiString(png.string().c_str()))) return std::nullopt;
  if (static_cast<int>(image.SizeX()) != width || static_cast<int>(image.SizeY()) != height)
    return std::nullopt;
  const auto body = [&](int x, int y) {
    const Quantity_Color c = image.PixelColor(x, y).GetRGB();
    return c.Red() < 0.97 || c.Green() < 0.97 || c.Blue() < 0.97;
  };
  Coverage out;
  long n = 0;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) n += body(x, y);
  }
  out.share = static_cast<double>(n) / (static_cast<double>(width) * height);
  out.middle = body(width / 2, height / 2);
  return out;
}

// Every standard view of the sample body: a PNG of the size asked for, the body filling a
// plausible share of it (the whole body 5-45 % of a 4:3 picture; a close-up at least 35 %,
// its middle on the body: the camera looks at the join, not past it).
TEST(RenderViews, EveryStandardViewOfTheSampleBodyShowsTheBody) {
  const Reconstruction& r = sample();
  const fs::path dir = test::scratch_dir("views");
  RenderOptions o;
  o.width = 400;
  o.height = 300;
  const std::vector<RenderView> views = body_views(r.segmentation.landmarks, r.patches.surface);
  ASSERT_EQ(views.size(), std::size(kBodyViewNames));
  const std::vector<std::string> paths = body_view_paths(dir.string());
  const Status s = render_views(r.patches.surface, views, paths, o);
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(test::files_in(dir), views.size());  // no temporary left
  for (std::size_t i = 0; i < views.size(); ++i) {
    SCOPED_TRACE(views[i].name);
    const auto c = read_coverage(paths[i], o.width, o.height);
    ASSERT_TRUE(c.has_value()) << paths[i] << " is not a 400 x 300 picture";
    std::cout << "[ views    ] " << views[i].name << ": " << 100 * c->share << " % body\n";
    if (views[i].name.rfind("body_", 0) == 0) {
      EXPECT_GT(c->share, 0.05);
      EXPECT_LT(c->share, 0.45);
    } else {
      EXPECT_GT(c->share, 0.35);
      EXPECT_TRUE(c->middle);
    }
  }
}

// The patch edges are drawn when asked and not otherwise: the same view differs.
TEST(RenderViews, PatchEdgesChangeThePicture) {
  const Reconstruction& r = sample();
  const fs::path dir = test::scratch_dir("views_edges");
  std::vector<RenderView> views = {body_views(r.segmentation.landmarks, r.patches.surface)[7]};
  RenderOptions o;
  o.width = 320;
  o.height = 240;
  const std::string with = (dir / "with.png").string(), without = (dir / "without.png").string();
  ASSERT_TRUE(render_views(r.patches.surface, views, {with}, o).ok());
  o.patch_edges = false;
  ASSERT_TRUE(render_views(r.patches.surface, views, {without}, o).ok());
  EXPECT_NE(test::slurp(with), test::slurp(without));
}

// With no DISPLAY and no Xvfb to start, the call fails as an output error and writes
// nothing.
TEST(RenderViews, WithoutADisplayOrXvfbItFailsAndWritesNothing) {
  const Reconstruction& r = sample();
  const fs::path dir = test::scratch_dir("views_nodisplay");
  const char* display = std::getenv("DISPLAY");
  const std::string saved_display = display ? display : "";
  const std::string saved_path = std::getenv("PATH") ? std::getenv("PATH") : "";
  ::unsetenv("DISPLAY");
  ::setenv("PATH", (dir / "nothing").c_str(), 1);
  const Status s =
      render_views(r.patches.surface, body_views(r.segmentation.landmarks, r.patches.surface),
                   body_view_paths(dir.string()));
  ::setenv("PATH", saved_path.c_str(), 1);
  if (display) ::setenv("DISPLAY", saved_display.c_str(), 1);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ExitCode::kOutput);
  EXPECT_NE(s.error().message.find("Xvfb"), std::string::npos) << s.error().message;
  EXPECT_EQ(test::files_in(dir), 0u);
}

}  // namespace
}  // namespace bodyskin
