// Views (issue 14 point 6): PNG pictures of the surface, a full-body view and close-ups of
// each join, rendered offscreen by OpenCASCADE's V3d viewer (OpenGL) so that anyone sees
// the seams without a CAD tool.
//
// The surface is drawn as it is written (a uniform tessellation of every patch, smooth
// shaded with the exact normals, a light tint per segment), optionally with the patch
// boundaries as thin dark lines. The camera is orthographic: a view is a centre, the
// direction towards the eye, an up vector and the height of the picture in mm.
//
// OpenGL needs an X display. Where DISPLAY is unset, render_views starts its own Xvfb
// (Debian's xvfb package; `Xvfb -displayfd`) for the call and stops it after; without
// either it fails (kOutput) before it writes anything. Each PNG is written under a
// temporary name and renamed into place (core/atomic_file.h): a failed call leaves no
// half-written picture.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/patch_surface.h"
#include "core/result.h"
#include "segment/segment.h"

namespace bodyskin {

struct RenderView {
  std::string name;            // the file's stem: <dir>/<name>.png
  Eigen::Vector3d centre;      // what the view looks at, mm
  Eigen::Vector3d toward_eye;  // unit: from the centre towards the eye
  Eigen::Vector3d up;          // unit: up in the picture
  double height_mm = 2000;     // the height of the picture, in the scene
};

struct RenderOptions {
  int width = 1200, height = 900;  // pixels
  bool patch_edges = true;         // the patches' sides as thin lines
  int segments_per_side = 8;       // the tessellation drawn (tessellate_uniform)
};

// The standard views of a body from its landmarks (mm, Z up), named as kBodyViewNames: the
// whole body from the front, the back and its left; each armpit from the front and from
// behind, 35 degrees out to its side; the shoulders from the front and the back at armpit
// height; the crotch from the front and from behind, 27 degrees below.
inline constexpr const char* kBodyViewNames[] = {
    "body_front",       "body_back",          "body_left",         "armpit_left_front",
    "armpit_left_back", "armpit_right_front", "armpit_right_back", "shoulders_front",
    "shoulders_back",   "crotch_front",       "crotch_back"};
std::vector<RenderView> body_views(const Landmarks& landmarks, const PatchSurface& surface);

// <dir>/<name>.png for each of kBodyViewNames, in order.
std::vector<std::string> body_view_paths(const std::string& dir);

// Renders each view of `surface` to paths[i] (view_paths). kOutput when no X display can be
// had or a picture cannot be rendered or written.
Status render_views(const PatchSurface& surface, const std::vector<RenderView>& views,
                    const std::vector<std::string>& paths, const RenderOptions& options = {});

}  // namespace bodyskin
