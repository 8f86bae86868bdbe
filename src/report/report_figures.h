// The figures the report of `bodyskin reconstruct --report` gives of the surface, read back
// (report.h writes them): what `bodyskin batch` keeps of each scan and writes again in its
// results with the same keys. The keys and their types are report.schema.json's.
#pragma once

#include <array>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/result.h"
#include "core/segments.h"

namespace bodyskin {

// The report's SI figures from the pipeline's millimetres.
constexpr double kMm2PerM2 = 1e6;
constexpr double kMm3PerM3 = 1e9;

struct SurfaceFigures {
  double area_m2 = 0, volume_m3 = 0;
  std::size_t patch_count = 0;
  bool watertight = false;
  std::array<double, kSegmentCount> segment_area_m2{}, segment_volume_m3{};  // index_of
};

// area_m2, volume_m3, patch_count, watertight and segments.<name>.{area_m2, volume_m3} of a
// report or a batch result. Throws nlohmann::json::exception when one is missing or of the
// wrong type.
SurfaceFigures read_surface_figures(const nlohmann::json& j);
// The same keys written into `j` (a batch result, or a summary line's ordered_json: in this
// order); segments.<name> gets only the two figures.
template <class Json>
void put_surface_figures(const SurfaceFigures& f, Json& j) {
  j["area_m2"] = f.area_m2;
  j["volume_m3"] = f.volume_m3;
  j["patch_count"] = f.patch_count;
  j["watertight"] = f.watertight;
  Json seg = Json::object();
  for (Segment s : kAllSegments) {
    seg[to_string(s)] = {{"area_m2", f.segment_area_m2[index_of(s)]},
                         {"volume_m3", f.segment_volume_m3[index_of(s)]}};
  }
  j["segments"] = seg;
}

// What a failed run's report says of where it stopped: `error.stage` ("" when absent) and the
// stages it timed (`timings_ms`, those with a number). Anything else is ignored: a report
// that is not an object gives nothing.
struct ReportFailure {
  std::string stage;
  nlohmann::json timings_ms = nlohmann::json::object();
};
ReportFailure read_report_failure(const nlohmann::json& report);

}  // namespace bodyskin
