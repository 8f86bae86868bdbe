#include "batch/scan_result.h"

#include <charconv>

#include "core/json_text.h"

namespace bodyskin::batch {

namespace {

std::string number(double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

// RFC 4180: quote when the field has a comma, quote or line break; messages are one line
// already, but a line break is replaced so that a row is always one line.
std::string csv_field(std::string s) {
  for (char& c : s) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  if (s.find_first_of(",\"") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += c;
  }
  return q + "\"";
}

double reconstruct_ms(const ScanResult& r) {
  double total = 0;
  for (const auto& [stage, ms] : r.timings_ms.items()) total += ms.get<double>();
  return total;
}

}  // namespace

nlohmann::json to_json(const ScanResult& r) {
  nlohmann::json j;
  j["index"] = r.index;
  j["id"] = r.id;
  j["scan"] = r.scan;
  j["status"] = r.status;
  j["error"] = r.error;
  j["exit_code"] = r.exit_code;
  j["stage"] = r.stage;
  put_surface_figures(r.figures, j);  // the report's keys (report/report_figures.h)
  j["warnings"] = r.warnings;
  j["wall_ms"] = r.wall_ms;
  j["timings_ms"] = r.timings_ms;
  j["outputs"] = r.outputs;
  j["options"] = r.options;
  j["scan_key"] = {{"path", r.key.path}, {"size", r.key.size}, {"xxh3_64", r.key.hash}};
  nlohmann::json files = nlohmann::json::object();
  for (const auto& [name, size] : r.files) files[name] = size;
  j["files"] = files;
  return j;
}

namespace {

// The figures a report and a result share (same keys); throws nlohmann::json::exception.
void read_figures(const nlohmann::json& j, ScanResult& r) {
  r.figures = read_surface_figures(j);
  r.timings_ms = j.at("timings_ms");
  // Reports and results written before warnings were kept have none.
  r.warnings = j.contains("warnings") ? j.at("warnings").get<std::vector<std::string>>()
                                      : std::vector<std::string>{};
}

}  // namespace

Result<ScanResult> scan_result_from_json(const nlohmann::json& text) {
  const nlohmann::json j = unescaped_json(text);  // as dump_json wrote it
  try {
    ScanResult r;
    r.index = j.at("index").get<std::size_t>();
    r.id = j.at("id").get<std::string>();
    r.scan = j.at("scan").get<std::string>();
    r.status = j.at("status").get<std::string>();
    r.error = j.at("error").get<std::string>();
    r.exit_code = j.at("exit_code").get<int>();
    r.stage = j.value("stage", "");  // results written before it was kept have none
    read_figures(j, r);
    r.wall_ms = j.at("wall_ms").get<double>();
    r.outputs = j.at("outputs").get<std::vector<std::string>>();
    r.options = j.at("options").get<std::vector<std::string>>();
    // Results written before the scan was keyed have neither: they never match a scan.
    if (j.contains("scan_key")) {
      const auto& k = j.at("scan_key");
      r.key = {k.at("path").get<std::string>(), k.at("size").get<std::uintmax_t>(),
               k.at("xxh3_64").get<std::string>()};
    }
    if (j.contains("files")) {
      for (const auto& [name, size] : j.at("files").items()) {
        r.files[name] = size.get<std::uintmax_t>();
      }
    }
    return r;
  } catch (const nlohmann::json::exception& e) {
    return input_error(std::string("result: ") + e.what());
  }
}

Status take_report_figures(const nlohmann::json& report, ScanResult& r) {
  try {
    read_figures(report, r);
    return ok_status();
  } catch (const nlohmann::json::exception& e) {
    return input_error(std::string("report: ") + e.what());
  }
}

void take_failure_figures(const nlohmann::json& report, ScanResult& r) {
  ReportFailure f = read_report_failure(report);
  if (!f.stage.empty()) r.stage = std::move(f.stage);
  for (const auto& [name, ms] : f.timings_ms.items()) r.timings_ms[name] = ms;
}

std::string summary_csv(const std::vector<const ScanResult*>& results) {
  // Fields appended one by one: GCC 12 warns (-Wrestrict, bug 105329) on "," + std::string.
  std::string out =
      "index,subject,scan,status,exit_code,error,stage,area_m2,volume_m3,patch_count,"
      "watertight";
  const auto add = [&out](const std::string& field) {
    out += ',';
    out += field;
  };
  for (Segment s : kAllSegments) add(std::string(to_string(s)) + "_area_m2");
  for (Segment s : kAllSegments) add(std::string(to_string(s)) + "_volume_m3");
  out += ",warnings,wall_ms,reconstruct_ms\n";
  for (const ScanResult* r : results) {
    out += std::to_string(r->index);
    add(csv_field(r->id));
    add(csv_field(r->scan));
    add(r->status);
    add(std::to_string(r->exit_code));
    add(csv_field(r->error));
    add(csv_field(r->stage));
    if (r->ok()) {
      add(number(r->figures.area_m2));
      add(number(r->figures.volume_m3));
      add(std::to_string(r->figures.patch_count));
      add(r->figures.watertight ? "true" : "false");
      for (double a : r->figures.segment_area_m2) add(number(a));
      for (double v : r->figures.segment_volume_m3) add(number(v));
    } else {
      out += std::string(4 + 2 * kSegmentCount, ',');
    }
    std::string warnings;  // "; " between the sentences
    for (const std::string& w : r->warnings) {
      if (!warnings.empty()) warnings += "; ";
      warnings += w;
    }
    add(csv_field(warnings));
    add(number(r->wall_ms));
    add(number(reconstruct_ms(*r)));
    out += '\n';
  }
  return out;
}

std::string summary_jsonl(const std::vector<const ScanResult*>& results) {
  std::string out;
  for (const ScanResult* r : results) {
    nlohmann::ordered_json j;
    j["index"] = r->index;
    j["subject"] = r->id;
    j["scan"] = r->scan;
    j["status"] = r->status;
    j["exit_code"] = r->exit_code;
    j["error"] = r->error;
    j["stage"] = r->stage;
    if (r->ok()) {
      put_surface_figures(r->figures, j);
    }
    j["warnings"] = r->warnings;
    j["wall_ms"] = r->wall_ms;
    j["reconstruct_ms"] = reconstruct_ms(*r);
    j["timings_ms"] = r->timings_ms;
    out += dump_json(j) + "\n";
  }
  return out;
}

}  // namespace bodyskin::batch
