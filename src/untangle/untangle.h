// Untangle stage (issue 14 point 5): where the surface crosses itself, smooth the quad mesh
// there and build the patches again, while that takes crossings away.
//
// The folds are local: at the hands, the soles and the joins. Each round takes the
// vertices of the crossing patches and `ring` rings of their neighbours (one ring more
// each round), moves them by Taubin's smoothing (a Laplacian step and an inflating one, so
// that the region does not shrink), builds the patches again and checks the patches
// around the moved vertices. It stops when none of them crosses, when a round crossed no
// fewer patches than the one before, or after max_rounds; a last check of the whole
// surface gives the crossings that stay. The rest of the mesh is not moved.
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
  int ring = 0;    // neighbour rings of the crossing patches' vertices, first round
  int passes = 4;  // Taubin passes a round
  // The first rounds move the vertices in their tangent planes only (the mesh's spacing
  // evened out, its shape kept), the later ones freely.
  int tangential_rounds = 2;
};

struct UntangleStats {
  int rounds = 0;                 // rounds that smoothed
  int patches_before = 0;         // crossing patches before the first round
  int triangle_pairs_before = 0;  // and their crossing triangle pairs
  int moved_vertices = 0;         // vertices smoothed at least once
  double max_move_mm = 0;         // the largest move of one
};

// `mesh` and `patches` are the patch stage's input and output, moved and rebuilt in place;
// `crossings` is set to the whole surface's crossings at the end.
Result<UntangleStats> untangle(QuadMesh& mesh, PatchResult& patches, SurfaceCrossings& crossings,
                               const UntangleOptions& options = {}, int segments_per_side = 4);

}  // namespace bodyskin
