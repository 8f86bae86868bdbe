// Coverage (issue 13 item 4): how much of each segment's surface the scan measured, and
// the largest region it did not. The reference is the whole-body quad mesh of the join
// stage, one quad per patch: a quad has data when a scan point within `max_distance_mm`
// of it lies nearest to it or to one of its neighbours (a scanner's rays keep their angles
// from slice to slice: a column of quads narrower than their spacing may be nearest to
// none, though rays pass on either side). A front-only capture
// leaves the back half of the torso and legs without data, where a complete scan,
// however sparse (rays ~27 mm apart at the body, a 25 mm patch size), leaves no more than
// a few quads at a time under the arms, at the crotch and the soles.
//
// A missing region is a connected set of quads without data (neighbours across an
// edge, within one segment); its span around the segment's axis (the vertical through
// the segment's centre, or for an arm its principal axis) in degrees, its span along that
// axis in mm, and its surface area. The patches of missing regions bridge no data: the
// surface there is interpolated from the data around them.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "core/quad_mesh.h"
#include "core/segments.h"

namespace bodyskin {

struct CoverageOptions {
  double max_distance_mm = 15.0;  // a point this near a quad measures it
  // A region spanning both more than this many degrees and this many mm on the torso
  // or a leg makes the scan incomplete (a warning; an error with --require-complete).
  double incomplete_degrees = 90.0;
  double incomplete_height_mm = 100.0;
  std::size_t max_points = 500000;  // points looked at (evenly strided beyond)
};

struct MissingRegion {
  double degrees = 0;    // around the segment's axis: the smallest arc holding its quads
  double height_mm = 0;  // along the axis
  double area_mm2 = 0;
  int patches = 0;
};

struct SegmentCoverage {
  double fraction = 0;  // of the segment's surface area, in quads with data
  double area_mm2 = 0;  // the segment's (quad mesh) area
  MissingRegion largest_missing;
  int missing_regions = 0;
};

struct Coverage {
  double fraction = 0;                                    // of the whole surface
  std::array<SegmentCoverage, kSegmentCount> segments{};  // indexed by index_of(Segment)
  std::vector<int> patches_without_data;                  // quad = patch indices, increasing
};

// Precondition: mesh.quad_segment has one entry per quad; points in the mesh's frame.
Coverage measure_coverage(const QuadMesh& mesh, const std::vector<Eigen::Vector3d>& points,
                          const CoverageOptions& options = {});

// One sentence per torso or leg whose largest missing region makes the scan incomplete,
// e.g. "coverage: the torso misses a region of 150 deg x 420 mm (0.061 m2) with no
// data: the scan does not cover it (a front-only capture?)".
std::vector<std::string> coverage_warnings(const Coverage& coverage,
                                           const CoverageOptions& options = {});

}  // namespace bodyskin
