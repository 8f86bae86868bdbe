#include "exporters/render/render_views.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <AIS_InteractiveContext.hxx>
#include <AIS_Shape.hxx>
#include <Aspect_DisplayConnection.hxx>
#include <BRepBuilderAPI_MakePolygon.hxx>
#include <BRep_Builder.hxx>
#include <Eigen/Geometry>
#include <Graphic3d_Camera.hxx>
#include <Image_AlienPixMap.hxx>
#include <OpenGl_GraphicDriver.hxx>
#include <Poly_Triangulation.hxx>
#include <Prs3d_LineAspect.hxx>
#include <Standard_Failure.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Compound.hxx>
#include <TopoDS_Face.hxx>
#include <V3d_AmbientLight.hxx>
#include <V3d_DirectionalLight.hxx>
#include <V3d_View.hxx>
#include <V3d_Viewer.hxx>
#include <Xw_Window.hxx>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "core/atomic_file.h"
#include "tessellate/tessellate.h"

namespace bodyskin {

namespace {

using Vec3 = Eigen::Vector3d;

// A light tint per segment, left and right alike: the joins show where the colour changes.
Quantity_Color segment_colour(Segment s) {
  switch (s) {
    case Segment::kHead:
      return Quantity_Color(0.93, 0.80, 0.70, Quantity_TOC_RGB);
    case Segment::kTorso:
      return Quantity_Color(0.78, 0.84, 0.93, Quantity_TOC_RGB);
    case Segment::kLeftArm:
    case Segment::kRightArm:
      return Quantity_Color(0.78, 0.91, 0.78, Quantity_TOC_RGB);
    case Segment::kLeftLeg:
    case Segment::kRightLeg:
      return Quantity_Color(0.95, 0.90, 0.70, Quantity_TOC_RGB);
  }
  return Quantity_Color(Quantity_NOC_GRAY80);
}

// An Xvfb of our own while alive, when the process has no DISPLAY: started with
// -displayfd (it writes the display number it took to the pipe once it accepts clients),
// stopped by the destructor. The child is killed with its parent.
class OwnXServer {
 public:
  static Result<std::unique_ptr<OwnXServer>> start(int width, int height) {
    int fds[2];
    if (::pipe(fds) != 0) return output_error("views: cannot start Xvfb (no pipe)");
    const std::string fd = std::to_string(fds[1]);
    const std::string screen =
        std::to_string(width + 64) + "x" + std::to_string(height + 64) + "x24";
    const pid_t pid = ::fork();
    if (pid < 0) {
      ::close(fds[0]);
      ::close(fds[1]);
      return output_error("views: cannot start Xvfb (fork failed)");
    }
    if (pid == 0) {
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);
      ::close(fds[0]);
      const int null = ::open("/dev/null", O_RDWR);
      if (null >= 0) {
        ::dup2(null, 1);
        ::dup2(null, 2);
      }
      ::execlp("Xvfb", "Xvfb", "-displayfd", fd.c_str(), "-screen", "0", screen.c_str(),
               "-nolisten", "tcp", "-noreset", static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::close(fds[1]);
    auto server = std::unique_ptr<OwnXServer>(new OwnXServer(pid));
    std::string number;
    for (;;) {
      pollfd p{fds[0], POLLIN, 0};
      if (::poll(&p, 1, 20000) <= 0) break;  // 20 s: a server that does not come up
      char c;
      if (::read(fds[0], &c, 1) != 1 || c == '\n') break;
      number += c;
    }
    ::close(fds[0]);
    if (number.empty()) {
      return output_error(
          "views: no X display (DISPLAY is not set) and Xvfb did not start (Debian: apt-get "
          "install xvfb)");
    }
    server->display_ = ":" + number;
    return server;
  }
  ~OwnXServer() {
    ::kill(pid_, SIGTERM);
    int st = 0;
    ::waitpid(pid_, &st, 0);
  }
  const std::string& display() const { return display_; }

 private:
  explicit OwnXServer(pid_t pid) : pid_(pid) {}
  pid_t pid_;
  std::string display_;
};

// One face per segment holding that segment's triangles of the tessellation, with the
// surface's own normals.
std::array<TopoDS_Face, kSegmentCount> segment_faces(const PatchSurface& surface,
                                                     const Tessellation& tess) {
  std::array<TopoDS_Face, kSegmentCount> faces;
  BRep_Builder builder;
  for (Segment g : kAllSegments) {
    std::vector<int> tris, node_of(tess.mesh.vertices.size(), -1), nodes;
    for (std::size_t t = 0; t < tess.mesh.triangles.size(); ++t) {
      if (surface.patches[tess.triangle_patch[t]].segment != g) continue;
      tris.push_back(static_cast<int>(t));
      for (int v : tess.mesh.triangles[t]) {
        if (node_of[v] < 0) {
          node_of[v] = static_cast<int>(nodes.size());
          nodes.push_back(v);
        }
      }
    }
    if (tris.empty()) continue;
    Handle(Poly_Triangulation) poly = new Poly_Triangulation(
        static_cast<int>(nodes.size()), static_cast<int>(tris.size()), false, true);
    for (std::size_t k = 0; k < nodes.size(); ++k) {
      const Vec3& p = tess.mesh.vertices[nodes[k]];
      const Vec3& n = tess.normals[nodes[k]];
      poly->SetNode(static_cast<int>(k) + 1, gp_Pnt(p.x(), p.y(), p.z()));
      poly->SetNormal(static_cast<int>(k) + 1, gp_Dir(n.x(), n.y(), n.z()));
    }
    for (std::size_t k = 0; k < tris.size(); ++k) {
      const auto& t = tess.mesh.triangles[tris[k]];
      poly->SetTriangle(static_cast<int>(k) + 1,
                        Poly_Triangle(node_of[t[0]] + 1, node_of[t[1]] + 1, node_of[t[2]] + 1));
    }
    TopoDS_Face f;
    builder.MakeFace(f, poly);
    faces[index_of(g)] = f;
  }
  return faces;
}

// The patches' sides as polylines, each shared side once.
TopoDS_Compound patch_edges(const PatchSurface& surface, int steps) {
  TopoDS_Compound c;
  BRep_Builder builder;
  builder.MakeCompound(c);
  for (std::size_t i = 0; i < surface.patches.size(); ++i) {
    const Patch& p = surface.patches[i];
    for (int side = 0; side < 4; ++side) {
      const PatchSide& link = surface.adjacency[i][side];
      if (side_is_degenerate(p, side)) continue;
      if (link.patch >= 0 && link.patch < static_cast<int>(i)) continue;
      BRepBuilderAPI_MakePolygon line;
      for (int k = 0; k <= steps; ++k) {
        const Eigen::Vector2d uv = side_uv(side, static_cast<double>(k) / steps);
        const Vec3 q = patch_point(p.cp, uv.x(), uv.y());
        line.Add(gp_Pnt(q.x(), q.y(), q.z()));
      }
      if (line.IsDone()) builder.Add(c, line.Wire());
    }
  }
  return c;
}

Status render_all(const PatchSurface& surface, const std::vector<RenderView>& views,
                  const std::vector<std::string>& paths, const RenderOptions& o,
                  const std::string& display) {
  Handle(Aspect_DisplayConnection) connection =
      new Aspect_DisplayConnection(TCollection_AsciiString(display.c_str()));
  Handle(OpenGl_GraphicDriver) driver = new OpenGl_GraphicDriver(connection, false);
  Handle(V3d_Viewer) viewer = new V3d_Viewer(driver);
  // A little ambient light and one light from the eye's upper left: folds and ridges show
  // as shading, as on a CAD screen.
  Handle(V3d_AmbientLight) ambient = new V3d_AmbientLight(Quantity_NOC_WHITE);
  ambient->SetIntensity(0.25f);
  Handle(V3d_DirectionalLight) key =
      new V3d_DirectionalLight(gp_Dir(0.45, -0.55, -1.0), Quantity_NOC_WHITE, true);
  key->SetIntensity(1.0f);
  viewer->AddLight(ambient);
  viewer->AddLight(key);
  viewer->SetLightOn();
  Handle(AIS_InteractiveContext) context = new AIS_InteractiveContext(viewer);
  context->DefaultDrawer()->SetAutoTriangulation(false);
  Handle(V3d_View) view = viewer->CreateView();
  Handle(Xw_Window) window = new Xw_Window(connection, "bodyskin", 0, 0, o.width, o.height);
  window->SetVirtual(true);
  view->SetWindow(window);
  view->SetBackgroundColor(Quantity_Color(1, 1, 1, Quantity_TOC_RGB));
  view->Camera()->SetProjectionType(Graphic3d_Camera::Projection_Orthographic);

  const Tessellation tess = tessellate_uniform(surface, o.segments_per_side);
  const auto faces = segment_faces(surface, tess);
  for (Segment g : kAllSegments) {
    const TopoDS_Face& f = faces[index_of(g)];
    if (f.IsNull()) continue;
    Handle(AIS_Shape) shape = new AIS_Shape(f);
    shape->SetMaterial(Graphic3d_MaterialAspect(Graphic3d_NameOfMaterial_Satin));
    shape->SetColor(segment_colour(g));
    context->Display(shape, AIS_Shaded, -1, false);
  }
  if (o.patch_edges) {
    Handle(AIS_Shape) edges = new AIS_Shape(patch_edges(surface, o.segments_per_side));
    edges->SetColor(Quantity_Color(0.45, 0.45, 0.5, Quantity_TOC_RGB));
    edges->SetWidth(1.0);
    context->Display(edges, AIS_WireFrame, -1, false);
  }

  const double aspect = static_cast<double>(o.width) / o.height;
  for (std::size_t i = 0; i < views.size(); ++i) {
    const RenderView& v = views[i];
    const Vec3 eye = v.centre + 5000.0 * v.toward_eye.normalized();
    view->SetAt(v.centre.x(), v.centre.y(), v.centre.z());
    view->SetEye(eye.x(), eye.y(), eye.z());
    view->SetUp(v.up.x(), v.up.y(), v.up.z());
    // Orthographic scale is the picture's height for an aspect of at least 1, its width
    // otherwise (Graphic3d_Camera::SetScale).
    view->Camera()->SetScale(aspect >= 1 ? v.height_mm : v.height_mm * aspect);
    view->ZFitAll();
    view->Redraw();
    Image_AlienPixMap image;
    if (!view->ToPixMap(image, o.width, o.height)) {
      return output_error(paths[i] + ": views: OpenGL could not render the view");
    }
    auto out = AtomicPath::create(paths[i]);
    BODYSKIN_TRY(out);
    // Image_AlienPixMap picks the format by the name's extension: the temporary keeps .png.
    const std::string tmp = out->temp_path() + ".png";
    if (!image.Save(TCollection_AsciiString(tmp.c_str()))) {
      std::remove(tmp.c_str());
      return output_error(paths[i] + ": views: cannot write the picture");
    }
    if (std::rename(tmp.c_str(), out->temp_path().c_str()) != 0) {
      std::remove(tmp.c_str());
      return output_error(paths[i] + ": views: cannot write the picture");
    }
    BODYSKIN_RETURN_IF_ERROR(out->commit());
  }
  return ok_status();
}

}  // namespace

std::vector<RenderView> body_views(const Landmarks& lm, const PatchSurface& surface) {
  Eigen::AlignedBox3d box;
  for (const Patch& p : surface.patches) {
    for (const auto& row : p.cp) {
      for (const Vec3& q : row) box.extend(q);
    }
  }
  const Vec3 z(0, 0, 1), f = lm.forward.normalized(), l = lm.left.normalized();
  const double tall = std::max(box.sizes().z(), 1.0) * 1.06;
  const Vec3 mid = box.center();
  const Vec3 shoulders = 0.5 * (lm.left_armpit + lm.right_armpit) + Vec3(0, 0, 60);
  const double span = (lm.left_armpit - lm.right_armpit).norm();
  const auto dir = [](const Vec3& d) { return Vec3(d.normalized()); };
  std::vector<RenderView> views = {
      {"", mid, f, z, tall},
      {"", mid, -f, z, tall},
      {"", mid, l, z, tall},
      {"", lm.left_armpit + Vec3(0, 0, 40), dir(f + 0.6 * l), z, 320},
      {"", lm.left_armpit + Vec3(0, 0, 40), dir(-f + 0.6 * l), z, 320},
      {"", lm.right_armpit + Vec3(0, 0, 40), dir(f - 0.6 * l), z, 320},
      {"", lm.right_armpit + Vec3(0, 0, 40), dir(-f - 0.6 * l), z, 320},
      {"", shoulders, f, z, std::max(400.0, 1.4 * span)},
      {"", shoulders, -f, z, std::max(400.0, 1.4 * span)},
      {"", lm.crotch + Vec3(0, 0, 30), dir(f - 0.5 * z), z, 360},
      {"", lm.crotch + Vec3(0, 0, 30), dir(-f - 0.5 * z), z, 360},
  };
  for (std::size_t i = 0; i < views.size(); ++i) views[i].name = kBodyViewNames[i];
  return views;
}

std::vector<std::string> body_view_paths(const std::string& dir) {
  std::vector<std::string> paths;
  for (const char* name : kBodyViewNames) paths.push_back(dir + "/" + name + ".png");
  return paths;
}

Status render_views(const PatchSurface& surface, const std::vector<RenderView>& views,
                    const std::vector<std::string>& paths, const RenderOptions& options) {
  if (paths.size() != views.size()) return Error{ExitCode::kInternal, "views: one path per view"};
  std::unique_ptr<OwnXServer> server;
  std::string display;
  if (const char* d = std::getenv("DISPLAY"); d != nullptr && *d != '\0') {
    display = d;
  } else {
    auto s = OwnXServer::start(options.width, options.height);
    BODYSKIN_TRY(s);
    server = std::move(*s);
    display = server->display();
  }
  try {
    return render_all(surface, views, paths, options, display);
  } catch (const Standard_Failure& e) {
    return output_error(std::string("views: OpenGL rendering failed: ") + e.GetMessageString());
  }
}

}  // namespace bodyskin
