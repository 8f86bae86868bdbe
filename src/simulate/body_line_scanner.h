// The virtual body-line scanner: a model of the Hamamatsu BL scanner of the paper
// (Douros, Dekker & Buxton 1999, section 1). It turns a ground-truth mesh into a
// realistic scan so that every later stage can be tested against exact area and
// volume.
//
// Geometry (all mm, Z up, scanner axis = the Z axis through the origin): horizontal
// slices every `step_mm`; `cameras` heads evenly spaced on a ring of radius
// `ring_radius_mm`, each aimed at the axis and measuring `leds` rays fanned in the
// slice plane so that together they cover the working width. The first hit of each
// ray on the mesh is the measured point (so arms occlude the torso and thighs each
// other), with Gaussian range noise along the ray. Then the artefacts of the real
// machine: low-intensity points from secondary reflection, a few high-intensity
// outliers near the body, and points of the scanner's walls and floor.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/point_cloud.h"
#include "core/result.h"
#include "core/tri_mesh.h"

namespace bodyskin {

struct ScannerOptions {
  double step_mm = 5.0;   // slice spacing (paper: 5 mm)
  int cameras = 8;        // camera heads on the ring (paper: 8)
  int leds = 32;          // rays per head and slice (paper: 32)
  double noise_mm = 1.0;  // range noise, 1 sigma along the ray
  double secondary_fraction =
      0.4;  // share of output points from secondary reflection (paper: ~40%)
  double outlier_fraction = 0.003;    // share of high-intensity outliers near the body
  bool walls = true;                  // points of the scanner's walls and floor
  double ring_radius_mm = 750.0;      // camera heads' distance from the axis
  double working_radius_mm = 500.0;   // the fans cover this radius around the axis (1 m width)
  double wall_radius_mm = 800.0;      // the booth wall behind the heads
  double working_height_mm = 2100.0;  // slices from the floor up to this height
  std::uint64_t seed = 1;
  // Grow the booth to the body when it does not fit: the slices reach kBoothHeadroomMm
  // above its top, and the working, ring and wall radii move out together until the
  // wall is kBoothClearanceMm beyond its farthest point (a booth for tall people is
  // taller and wider; the defaults fit bodies up to ~1.9 m in the A-pose, the sample
  // body with 250 mm to spare). Off: the booth as given, a body beyond it cut off.
  bool fit_booth = true;
  // With `walls`: chance that a ray missing the body returns a wall point, and that a
  // ray of a slice below 12 mm returns a floor point instead of its first hit.
  double wall_probability = 0.25;
  double floor_probability = 0.3;
};

inline constexpr double kBoothHeadroomMm = 100.0;
inline constexpr double kBoothClearanceMm = 200.0;

// The booth `options` scans `mesh` in: `options` itself, or with fit_booth grown to the
// body (see fit_booth). Precondition: check_scanner_options(options).ok().
ScannerOptions booth_for(const TriMesh& mesh, const ScannerOptions& options);

// Why `options` cannot be scanned with (kUsage, naming the option), or ok: step,
// cameras and leds positive; 0 <= working radius < ring radius <= wall radius;
// noise >= 0; secondary fraction in [0, 1); outlier fraction and probabilities in
// [0, 1]; slices no more than 100000 (working height / step).
Status check_scanner_options(const ScannerOptions& options);

// What produced a point (for tests and --debug output).
enum class PointSource : std::uint8_t { kBody, kSecondary, kOutlier, kWall, kFloor };

struct SimulatedScan {
  PointCloud cloud;                         // mm, Z up, with intensity in [0, 1]
  std::vector<PointSource> source;          // per point
  std::vector<Eigen::Vector3d> ray_origin;  // per point: the camera head it came from
  std::vector<int> slice;                   // per point: slice index (z = (slice + 0.5) * step)
  int slices = 0;                           // slices measured
  ScannerOptions booth;                     // the options scanned with (booth_for)
};

// Scan `mesh` (mm, Z up, closed; placed as given: the caller centres it) with
// booth_for(mesh, options). Deterministic for a given seed (the same on every standard library).
// Precondition: check_scanner_options(options).ok(). Output order: by slice, then
// camera, then LED; a secondary point follows the point of the ray it came from.
SimulatedScan simulate_scan(const TriMesh& mesh, const ScannerOptions& options);

}  // namespace bodyskin
