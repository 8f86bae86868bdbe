// The envelope (plausibility.h): from the height H (m) and the BMI range, the weight is
// W = BMI * H^2 kg; the volume W / density L; the area Mosteller's sqrt(100 H * W / 3600)
// m2. For the bundled 1.66 m body the envelope is 1.05-3.17 m2 and 0.030-0.184 m3 (it has
// 1.60 m2, 0.055 m3); for a 2.3 m one 1.71-5.18 m2 and 0.058-0.353 m3.
#include "reconstruct/plausibility.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "reconstruct/reconstruct.h"

namespace bodyskin {
namespace {

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

// Larger over smaller of two areas; 0 when either is missing.
double ratio(double a, double b) {
  const double lo = std::min(a, b), hi = std::max(a, b);
  return lo > 0 ? hi / lo : 0;
}

}  // namespace

PlausibilityFigures plausibility_figures(const Reconstruction& r) {
  PlausibilityFigures f;
  f.height_mm = r.segmentation.landmarks.head_top.z() - r.clean.report.floor_z_mm;
  f.area_mm2 = r.measures.area_mm2;
  f.volume_mm3 = r.measures.watertight ? r.measures.volume_mm3 : 0;
  f.segment_area_mm2 = r.measures.segment_area_mm2;
  return f;
}

std::vector<std::string> plausibility_warnings(const PlausibilityFigures& f) {
  std::vector<std::string> w;
  const double h = f.height_mm / 1000;
  if (!(f.height_mm >= kMinHeightMm && f.height_mm <= kMaxHeightMm)) {
    w.push_back("height " + fixed(h, 2) + " m is outside " + fixed(kMinHeightMm / 1000, 1) + "-" +
                fixed(kMaxHeightMm / 1000, 1) +
                " m: check --units, or the scan is not one standing person");
  }
  if (h > 0) {
    const double w_lo = kMinBmi * h * h, w_hi = kMaxBmi * h * h;  // kg
    const double area = f.area_mm2 / 1e6;
    const double a_lo = (1 - kBsaMargin) * std::sqrt(100 * h * w_lo / 3600);
    const double a_hi = (1 + kBsaMargin) * std::sqrt(100 * h * w_hi / 3600);
    if (!(area >= a_lo && area <= a_hi)) {
      w.push_back("area " + fixed(area, 3) + " m2 is outside " + fixed(a_lo, 2) + "-" +
                  fixed(a_hi, 2) + " m2, what a person " + fixed(h, 2) +
                  " m tall can have: parts of the booth or other objects may be in the surface");
    }
    if (f.volume_mm3 > 0) {
      const double vol = f.volume_mm3 / 1e9;
      const double v_lo = w_lo / kMaxDensityKgPerL / 1000, v_hi = w_hi / kMinDensityKgPerL / 1000;
      if (!(vol >= v_lo && vol <= v_hi)) {
        w.push_back("volume " + fixed(vol, 4) + " m3 is outside " + fixed(v_lo, 3) + "-" +
                    fixed(v_hi, 3) + " m3, what a person " + fixed(h, 2) + " m tall can have");
      }
    }
  }
  const auto limbs = [&](Segment left, Segment right, const char* what) {
    const double l = f.segment_area_mm2[index_of(left)], r = f.segment_area_mm2[index_of(right)];
    const double q = ratio(l, r);
    if (q > kMaxLimbAreaRatio) {
      w.push_back(std::string("the ") + what + " differ: left " + fixed(l / 1e6, 3) +
                  " m2, right " + fixed(r / 1e6, 3) + " m2 (x" + fixed(q, 2) + ", more than x" +
                  fixed(kMaxLimbAreaRatio, 2) + ")");
    }
  };
  limbs(Segment::kLeftLeg, Segment::kRightLeg, "legs");
  limbs(Segment::kLeftArm, Segment::kRightArm, "arms");
  return w;
}

}  // namespace bodyskin
