#include "report/report_figures.h"

namespace bodyskin {

SurfaceFigures read_surface_figures(const nlohmann::json& j) {
  SurfaceFigures f;
  f.area_m2 = j.at("area_m2").get<double>();
  f.volume_m3 = j.at("volume_m3").get<double>();
  f.patch_count = j.at("patch_count").get<std::size_t>();
  f.watertight = j.at("watertight").get<bool>();
  for (Segment s : kAllSegments) {
    const auto& g = j.at("segments").at(to_string(s));
    f.segment_area_m2[index_of(s)] = g.at("area_m2").get<double>();
    f.segment_volume_m3[index_of(s)] = g.at("volume_m3").get<double>();
  }
  return f;
}

ReportFailure read_report_failure(const nlohmann::json& report) {
  ReportFailure out;
  if (!report.is_object()) return out;
  const auto error = report.find("error");
  if (error != report.end() && error->is_object()) {
    const auto stage = error->find("stage");
    if (stage != error->end() && stage->is_string()) out.stage = stage->get<std::string>();
  }
  const auto timings = report.find("timings_ms");
  if (timings != report.end() && timings->is_object()) {
    for (const auto& [name, ms] : timings->items()) {
      if (ms.is_number()) out.timings_ms[name] = ms;
    }
  }
  return out;
}

}  // namespace bodyskin
