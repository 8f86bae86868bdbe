// Fit stage (issue 14 point 3): the joined quad mesh's vertices moved onto the points,
// in the least-squares sense, with a fairness term, before the patches interpolate them.
//
// The grid puts each vertex on its segment's cylinder field: sector medians, interpolated
// and mean-filtered per field. That leaves the scanner's noise as lumps a patch wide, and
// at the joins, where two fields meet, a step (the lip at armpit height, the band at the
// crotch). Here every vertex v gets, from the body points near it, the height delta_v of
// the surface above it along its normal n_v: a weighted least-squares quadric
// s = a + b x + c y + d x^2 + e x y + f y^2 over the points within `reach` of v across the
// normal and `window` along it (its constant term a: the quadric takes the curvature, so a
// curved section is not flattened as a plane fit would be), points more than three robust
// deviations off dropped and the fit repeated. Its weight w_v in [0, 1] grows with the
// points' weight (none: 0). Then the displacements D of all vertices at once solve
//
//     min  sum_v w_v |D_v - delta_v n_v|^2  +  fairness * sum_v |(L D)_v|^2
//
// with L the mesh's uniform Laplacian: (W + fairness L^T L) D = W delta n, a sparse
// symmetric positive definite system (Eigen's SimplicialLDLT). The fairness acts on the
// displacement, not the positions, so it does not shrink the body; where there are no
// points (an occlusion, a bridged gap) the displacement is the smooth continuation of its
// neighbours'. `passes` repeats it with the normals of the moved mesh.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/quad_mesh.h"

namespace bodyskin {

// Measured on the neutral body, seed 1 (tools/evaluate_bodies --fit-reach R --fit-fairness W;
// torso distance mean / p95 mm, normal p50 deg, area %): no fit 0.77 / 2.06 / 3.4 / -1.0;
// R 25 W 3: 0.69 / 1.91 / 3.2 / -1.6; R 35 W 3: 0.61 / 1.55 / 2.8 / -1.7; R 45 W 3: 0.61 /
// 1.49 / 2.5 / -1.8; R 60 W 3: 0.65 / 1.69 / 2.4 / -2.1; R 45 W 1: 0.58 / 1.44 / 2.1 / -1.9.
// Fairness 0.1 or 0.3 gave lumpier surfaces (torso 0.94-1.17 mm, all four bodies, with a
// reach of one median edge), 10 blurred them (0.77-0.91).
// The area falls as the scanner's noise is averaged out: a lumpy surface has more area.
// A vertex's reach capped at k times its mean edge length was tried for the raised arms
// (and removed): at k = 1.8 it kept the scanner's raised-arm scans within 1.5 % of area (-1.27 %
// where a fixed 45 mm gave -1.60 %) but pushed the T-pose mesh inputs of
// tools/evaluate_corpus to +2.3 % (47 of 60 within 1.5 %; 2.5: 52; a fixed reach: 57; no fit:
// 56). reconstruct.cpp does not fit bodies with their arms held out instead.
struct FitOptions {
  bool enabled = true;
  double reach_mm = 0;     // across the normal; 0: 1.8 patch sizes (reconstruct.cpp), 45 mm
  double window_mm = 6.0;  // along the normal, each side
  double fairness = 1.0;   // weight of |L D|^2 against the data
  int passes = 2;
};

struct FitStats {
  int vertices = 0, fitted = 0;  // all vertices; those with points
  double mean_move_mm = 0, max_move_mm = 0;
};

// Moves mesh.vertices; the topology is unchanged. `points`: the body points (mm). A reach of
// 0 here is the median edge length.
FitStats fit_vertices(QuadMesh& mesh, const std::vector<Eigen::Vector3d>& points,
                      const FitOptions& options = {});

}  // namespace bodyskin
