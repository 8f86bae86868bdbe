// A standing body of elliptic cylinders, labelled and with its landmarks as segment_body
// would give them: the grid and join stages' input without a scan. Legs (radius 60 mm,
// 100 mm either side) from the floor to the crotch at 800 mm; the torso (170 x 110 mm) up
// to the armpits at 1300; arms (radius 40, 230 mm out) hanging from 1300 down to 700,
// clear of the torso; above the armpits the shoulders (270 x 110) up to 1450 and the head
// (radius 80) up to 1700. A point every ~5 mm around and every 5 mm up; facing -Y, so the
// subject's left is +X.
#pragma once

#include <cmath>
#include <numbers>
#include <vector>

#include "core/point_cloud.h"
#include "segment/segment.h"

namespace bodyskin::test {

struct SyntheticBody {
  PointCloud body;
  Segmentation seg;
};

inline constexpr double kSynthCrotch = 800, kSynthArmpit = 1300, kSynthTop = 1700;
inline constexpr double kSynthLegRadius = 60, kSynthLegX = 100;
inline constexpr double kSynthTorsoA = 170, kSynthTorsoB = 110;

inline SyntheticBody synthetic_body() {
  SyntheticBody b;
  const auto tube = [&](double cx, double a, double rb, double z0, double z1, Segment s) {
    const double perimeter =
        std::numbers::pi * (3 * (a + rb) - std::sqrt((3 * a + rb) * (a + 3 * rb)));
    const int n = static_cast<int>(perimeter / 5.0);
    for (double z = z0 + 2.5; z < z1; z += 5.0) {
      for (int i = 0; i < n; ++i) {
        const double t = 2 * std::numbers::pi * (i + 0.5) / n;
        b.body.positions.emplace_back(cx + a * std::cos(t), rb * std::sin(t), z);
        b.seg.label.push_back(s);
      }
    }
  };
  tube(kSynthLegX, kSynthLegRadius, kSynthLegRadius, 0, kSynthCrotch, Segment::kLeftLeg);
  tube(-kSynthLegX, kSynthLegRadius, kSynthLegRadius, 0, kSynthCrotch, Segment::kRightLeg);
  tube(0, kSynthTorsoA, kSynthTorsoB, kSynthCrotch, kSynthArmpit, Segment::kTorso);
  tube(230, 40, 40, 700, kSynthArmpit, Segment::kLeftArm);
  tube(-230, 40, 40, 700, kSynthArmpit, Segment::kRightArm);
  tube(0, 270, 110, kSynthArmpit, 1450, Segment::kHead);
  tube(0, 80, 80, 1450, kSynthTop, Segment::kHead);
  Landmarks& lm = b.seg.landmarks;
  lm.head_top = {0, 0, kSynthTop};
  lm.c7 = {0, 80, 1450};
  lm.left_armpit = {190, 0, kSynthArmpit};
  lm.right_armpit = {-190, 0, kSynthArmpit};
  lm.crotch = {0, 0, kSynthCrotch};
  lm.left_hand = {230, 0, 700};
  lm.right_hand = {-230, 0, 700};
  lm.left_foot = {kSynthLegX, 0, 0};
  lm.right_foot = {-kSynthLegX, 0, 0};
  lm.forward = {0, -1, 0};
  lm.left = {1, 0, 0};
  b.seg.slice_mm = 5;
  return b;
}

}  // namespace bodyskin::test
