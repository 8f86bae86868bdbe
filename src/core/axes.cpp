#include "core/axes.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace bodyskin {

std::optional<Units> parse_units(std::string_view s) {
  if (s == "mm") return Units::kMillimetres;
  if (s == "cm") return Units::kCentimetres;
  if (s == "m") return Units::kMetres;
  if (s == "auto") return Units::kAuto;
  return std::nullopt;
}

std::optional<UpAxis> parse_up_axis(std::string_view s) {
  if (s == "z" || s == "Z") return UpAxis::kZ;
  if (s == "y" || s == "Y") return UpAxis::kY;
  if (s == "auto") return UpAxis::kAuto;
  return std::nullopt;
}

const char* to_string(Units u) {
  switch (u) {
    case Units::kMillimetres:
      return "mm";
    case Units::kCentimetres:
      return "cm";
    case Units::kMetres:
      return "m";
    case Units::kAuto:
      return "auto";
  }
  return "?";
}

const char* to_string(UpAxis u) {
  switch (u) {
    case UpAxis::kZ:
      return "z";
    case UpAxis::kY:
      return "y";
    case UpAxis::kAuto:
      return "auto";
  }
  return "?";
}

double millimetres_per_unit(Units u) {
  switch (u) {
    case Units::kMillimetres:
      return 1.0;
    case Units::kCentimetres:
      return 10.0;
    case Units::kMetres:
      return 1000.0;
    case Units::kAuto:
      break;
  }
  assert(false && "millimetres_per_unit(kAuto)");
  return 1.0;
}

std::string AxesDecision::describe() const {
  char buf[160];
  std::snprintf(buf, sizeof buf, "units %s (%s, extent along up %.4g %s), up %s (%s)",
                to_string(units), units_detected ? "auto" : "given", height_in_units,
                to_string(units), to_string(up),
                up_detected ? "auto: tallest of y and z" : "given");
  return buf;
}

double robust_extent(const std::vector<Eigen::Vector3d>& points, int axis) {
  assert(!points.empty());
  // At most ~200k samples, evenly strided: quantiles to well under 1 % of the
  // extent, in linear time.
  const std::size_t stride = std::max<std::size_t>(1, points.size() / 200000);
  std::vector<double> v;
  v.reserve(points.size() / stride + 1);
  for (std::size_t i = 0; i < points.size(); i += stride) v.push_back(points[i][axis]);
  const auto at = [&](double q) {
    const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
    return v[k];
  };
  const double lo = at(kExtentLowQuantile);
  const double hi = at(kExtentHighQuantile);
  return hi - lo;
}

Result<AxesDecision> decide_axes(const std::vector<Eigen::Vector3d>& points, Units units,
                                 UpAxis up) {
  if (points.empty()) return input_error("no points to decide units and up axis from");
  AxesDecision d;
  if (up == UpAxis::kAuto) {
    // A standing body is taller than it is deep; of the two axes scanners and
    // modellers use for "up", take the one with the larger extent.
    d.up = robust_extent(points, 2) >= robust_extent(points, 1) ? UpAxis::kZ : UpAxis::kY;
    d.up_detected = true;
  } else {
    d.up = up;
  }
  d.height_in_units = robust_extent(points, d.up == UpAxis::kZ ? 2 : 1);
  if (units == Units::kAuto) {
    d.units_detected = true;
    bool found = false;
    for (Units u : {Units::kMillimetres, Units::kCentimetres, Units::kMetres}) {
      const double h_mm = d.height_in_units * millimetres_per_unit(u);
      if (h_mm >= kMinScanExtentMm && h_mm <= kMaxScanExtentMm) {
        d.units = u;
        found = true;
        break;
      }
    }
    if (!found) {
      char buf[256];
      std::snprintf(buf, sizeof buf,
                    "cannot tell the units: the extent along the up axis (%s) is %.6g, which is "
                    "no scan of a standing body (%.3g-%.3g m: a body 0.5-2.5 m tall plus booth "
                    "headroom) in mm, cm or m; give --units",
                    to_string(d.up), d.height_in_units, kMinScanExtentMm / 1000.0,
                    kMaxScanExtentMm / 1000.0);
      return input_error(buf);
    }
  } else {
    d.units = units;
  }
  return d;
}

void apply_axes(std::vector<Eigen::Vector3d>& points, const AxesDecision& d) {
  const double s = millimetres_per_unit(d.units);
  if (d.up == UpAxis::kY) {
    for (auto& p : points) p = Eigen::Vector3d(p.x(), -p.z(), p.y()) * s;
  } else if (s != 1.0) {
    for (auto& p : points) p *= s;
  }
}

Result<AxesDecision> normalize_axes(std::vector<Eigen::Vector3d>& points, Units units, UpAxis up) {
  auto d = decide_axes(points, units, up);
  if (d.ok()) apply_axes(points, *d);
  return d;
}

}  // namespace bodyskin
