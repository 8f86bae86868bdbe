// Untangle stage (issue 14 point 5): where the surface crosses itself, smooth the quad mesh
// there and build the patches again.
//
// The folds are local: at the hands, the soles and the joins. Each round moves the corners
// of the crossing patches by Taubin's smoothing (a Laplacian step and an inflating one, so
// that the region does not shrink): the first `tangential_rounds` in the vertices' tangent
// planes only, with `ring` rings of neighbours and one more each round; the others freely,
// the corners alone. Then the patches are built again and those around the moved vertices
// checked; the positions with the fewest crossing patches are kept, and the rounds go on
// while some cross, up to max_rounds. A last check gives the whole surface's crossings
// (exactly, checking again only around what changed). The rest of the mesh is not moved.
// A round whose mesh the patch stage refuses is undone and ends the rounds.
//
// What stays (tools/evaluate_bodies): folds at the armpits' extraordinary vertices, where
// the patch stage puts the spoke ends on the tangent plane again whatever the mesh is
// (patch/hermite_patches.h).
#pragma once

#include "core/quad_mesh.h"
#include "core/result.h"
#include "measure/crossings.h"
#include "patch/hermite_patches.h"

namespace bodyskin {

struct UntangleOptions {
  bool enabled = true;
  int max_rounds = 6;
  // The tangential rounds move the crossing patches' corners and this many rings of their
  // neighbours in the first round, a ring more each round after; the free rounds move the
  // corners alone. Measured on the meshes of tests/data/meshes (area against the mesh's,
  // crossing patches left): rings growing in the free rounds too, male_10k -1.40 % (8),
  // female_thin -2.05 % (10); the corners alone -1.10 % (5), -1.58 % (9); no untangling
  // -0.65 % (77), -1.22 % (39). On the scans of tools/evaluate_bodies, the same surfaces.
  int ring = 0;
  int passes = 4;  // Taubin passes a round
  // The first rounds move the vertices in their tangent planes only (the mesh's spacing
  // evened out, its shape kept), the later ones freely.
  int tangential_rounds = 2;
  // A round that would take the surface's area further than this share from the patch
  // stage's is undone and ends the rounds: unfolding removes a fold's doubled sheet, but
  // free moves also flatten the fingers. Measured (tools/evaluate_corpus, 240 meshes: pass
  // = area within 1.5 %, volume within 1 %): no limit 194 pass; untangling off 236.
  double max_area_change = 0.002;
};

struct UntangleStats {
  int rounds = 0;                 // rounds that smoothed
  int patches_before = 0;         // crossing patches before the first round
  int triangle_pairs_before = 0;  // and their crossing triangle pairs
  int moved_vertices = 0;         // vertices smoothed at least once
  double max_move_mm = 0;         // the largest move of one
  bool area_limited = false;      // a round was undone for max_area_change
};

// `mesh` and `patches` are the patch stage's input and output, moved and rebuilt in place;
// `crossings` is set to the whole surface's crossings at the end.
Result<UntangleStats> untangle(QuadMesh& mesh, PatchResult& patches, SurfaceCrossings& crossings,
                               const UntangleOptions& options = {}, int segments_per_side = 4);

}  // namespace bodyskin
