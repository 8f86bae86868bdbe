#include "batch/job_list.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string_view>

#include "batch/outdir_layout.h"
#include "core/axes.h"
#include "core/limits.h"
#include "exporters/output_files.h"

// How job_list.h's rules were chosen (the contracts are in the header).
//
// Ids are folder names under OUTDIR and the stems of the files in them. kMaxIdBytes: the
// longest file name the batch makes in OUTDIR/<id>/ is "<id>.step.tmp-<pid>-<n>", which
// must fit NAME_MAX (255 bytes) with room for a pid and a counter: 200 bytes leave 55. An
// id may not start with "summary." or "summary-": those are the batch's own files in
// OUTDIR. Ids are compared byte for byte: "Zo\u00eb" (NFC) and "Zoe\u0308" (NFD) are two
// ids, two folders.
//
// Manifests. The separator may be ';' or tab besides ',' because spreadsheets write ';'
// where the decimal mark is ','. A manifest is told from a point cloud CSV by its header
// (a point cloud CSV has numbers or x,y,z there); a FIFO or device is never opened, since
// opening it would block.
//
// Shards. Scan i of the whole list belongs to shard (i mod N) + 1, so the shards are
// balanced and the same inputs in the same order always give the same subsets.

namespace bodyskin::batch {

namespace fs = std::filesystem;

namespace {

// The extensions the scan readers take (io/detect_format.cpp).
const std::set<std::string> kScanExtensions = {".ply", ".pcd", ".xyz", ".asc", ".pts",
                                               ".csv", ".txt", ".obj", ".stl"};

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

std::optional<double> parse_number(const std::string& s) {
  double v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return v;
}

// A manifest's number cell: from_chars reads "nan" and "inf", which pass every range
// check (NaN compares false), so they are refused here, before any range, as the options
// refuse them: a usage error at the file and line.
Result<double> manifest_number(const std::string& where, const std::string& column,
                               const std::string& cell) {
  const auto v = parse_number(cell);
  if (v && !std::isfinite(*v)) {
    return usage_error(where + column + " '" + cell + "' is not a finite number");
  }
  if (!v) return input_error(where + column + " '" + cell + "' is not a number");
  return *v;
}

// UTF-8 byte order mark, which spreadsheets put at the start of a CSV they save.
constexpr std::string_view kUtf8Bom = "\xEF\xBB\xBF";

std::string without_bom(std::string line) {
  if (line.rfind(kUtf8Bom, 0) == 0) line.erase(0, kUtf8Bom.size());
  return line;
}

// Length of the valid UTF-8 sequence at s[i] of a code point from U+00A0 up (no C1
// controls, no overlong forms, no surrogates), or 0.
std::size_t utf8_letter_length(const std::string& s, std::size_t i) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[i + k]); };
  const auto cont = [&](std::size_t k) { return i + k < s.size() && (b(k) & 0xC0) == 0x80; };
  const unsigned char c = b(0);
  if (c >= 0xC2 && c <= 0xDF && cont(1)) return (c == 0xC2 && b(1) < 0xA0) ? 0 : 2;
  if (c >= 0xE0 && c <= 0xEF && cont(1) && cont(2)) {
    if (c == 0xE0 && b(1) < 0xA0) return 0;   // overlong
    if (c == 0xED && b(1) >= 0xA0) return 0;  // surrogates
    return 3;
  }
  if (c >= 0xF0 && c <= 0xF4 && cont(1) && cont(2) && cont(3)) {
    if (c == 0xF0 && b(1) < 0x90) return 0;   // overlong
    if (c == 0xF4 && b(1) >= 0x90) return 0;  // beyond U+10FFFF
    return 4;
  }
  return 0;
}

bool ascii_id_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-';
}

// Is `p` inside `dir` (both made absolute and normal)?
bool is_under(const fs::path& p, const fs::path& dir) {
  std::error_code ec;
  const fs::path a = fs::weakly_canonical(p, ec), d = fs::weakly_canonical(dir, ec);
  const auto [dm, am] = std::mismatch(d.begin(), d.end(), a.begin(), a.end());
  return dm == d.end();
}

// Ids that would clash with the batch's own files in OUTDIR.
bool reserved_id(const std::string& id) {
  const std::string s = kSummaryStem;
  return id.rfind(s + ".", 0) == 0 || id.rfind(s + "-", 0) == 0;
}

// Room kept below kMaxIdBytes for the "-<n>" that makes a generated id unique.
constexpr std::size_t kSuffixRoom = 8;

// The stem made an id by the rule of invalid_id_reason: each byte it does not take becomes
// '_', a valid UTF-8 letter is kept whole, the length is cut at a character boundary.
std::string generated_id(const std::string& stem) {
  std::string id;
  for (std::size_t i = 0; i < stem.size() && id.size() < kMaxIdBytes - kSuffixRoom;) {
    const std::size_t n = utf8_letter_length(stem, i);
    if (n > 0) {
      if (id.size() + n > kMaxIdBytes - kSuffixRoom) break;
      id += stem.substr(i, n);
      i += n;
    } else {
      id += ascii_id_char(stem[i]) ? stem[i] : '_';
      ++i;
    }
  }
  if (id.empty()) id = "scan";
  if (id[0] == '.') id[0] = '_';
  if (reserved_id(id)) id = "_" + id;
  return id;
}

}  // namespace

std::optional<std::string> invalid_id_reason(const std::string& id) {
  if (id.empty()) return "is empty";
  if (id.size() > kMaxIdBytes) {
    return "is " + std::to_string(id.size()) + " bytes long, more than " +
           std::to_string(kMaxIdBytes);
  }
  if (id[0] == '.') return "starts with '.'";
  if (reserved_id(id)) return "starts as the batch's summary files do";
  for (std::size_t i = 0; i < id.size();) {
    if (const std::size_t n = utf8_letter_length(id, i); n > 0) {
      i += n;
    } else if (ascii_id_char(id[i])) {
      ++i;
    } else if (static_cast<unsigned char>(id[i]) < 0x80) {
      const unsigned char c = static_cast<unsigned char>(id[i]);
      return std::isprint(c) ? "has '" + std::string(1, id[i]) + "'"
                             : "has the control character " + std::to_string(c);
    } else {
      return "is not valid UTF-8 (byte " + std::to_string(i) + ")";
    }
  }
  return std::nullopt;
}

std::optional<std::string> canonical_format(const std::string& name) {
  static const std::map<std::string, std::string> kNames = {
      {"step", "step"}, {"stp", "step"},  {"igs", "igs"}, {"iges", "igs"},
      {"glb", "glb"},   {"gltf", "gltf"}, {"stl", "stl"}, {"obj", "obj"}};
  const auto it = kNames.find(lower(trim(name)));
  if (it == kNames.end()) return std::nullopt;
  return it->second;
}

Result<std::vector<std::string>> parse_formats(const std::string& list, char separator) {
  std::vector<std::string> out;
  if (lower(trim(list)) == "none") return out;
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t end = std::min(list.find(separator, start), list.size());
    const std::string name = list.substr(start, end - start);
    const auto f = canonical_format(name);
    if (!f) {
      return usage_error("unknown format '" + trim(name) +
                         "' (take step, igs, glb, gltf, stl, obj or none)");
    }
    if (std::find(out.begin(), out.end(), *f) == out.end()) out.push_back(*f);
    start = end + 1;
  }
  return out;
}

std::vector<std::string> split_csv_line(const std::string& line, char separator) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        fields.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == separator) {
      fields.emplace_back();
    } else if (c != '\r') {
      fields.back() += c;
    }
  }
  for (std::string& f : fields) f = trim(f);
  return fields;
}

std::optional<char> manifest_separator(std::string line) {
  line = without_bom(std::move(line));
  for (char sep : {',', ';', '\t'}) {
    for (const std::string& f : split_csv_line(line, sep)) {
      if (lower(f) == "scan") return sep;
    }
  }
  return std::nullopt;
}

bool is_manifest(const std::string& path) {
  if (lower(fs::path(path).extension().string()) != ".csv") return false;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return false;  // stat only: a FIFO would block open()
  std::ifstream in(path);
  std::string line;
  return std::getline(in, line) && manifest_separator(line).has_value();
}

Result<std::vector<ScanJob>> parse_manifest(const std::string& path, const ScanSettings& defaults,
                                            std::vector<bool>& explicit_ids) {
  std::ifstream in(path);
  if (!in) return input_error(path + ": cannot open the manifest");
  const fs::path base = fs::path(path).parent_path();
  std::string line;
  std::getline(in, line);
  line = without_bom(std::move(line));
  if (std::count(line.begin(), line.end(), '"') % 2 != 0) {
    return input_error(path + ": line 1: a quote is not closed");
  }
  const char sep = manifest_separator(line).value_or(',');
  const std::vector<std::string> header = split_csv_line(line, sep);
  static const std::set<std::string> kColumns = {"scan",       "subject_id",    "units",  "up",
                                                 "patch_size", "min_intensity", "formats"};
  std::map<std::string, std::size_t> column;
  for (std::size_t i = 0; i < header.size(); ++i) {
    const std::string name = lower(header[i]);
    if (!kColumns.count(name)) {
      return input_error(path + ": line 1: unknown column '" + header[i] +
                         "' (take scan, subject_id, units, up, patch_size, min_intensity, "
                         "formats)");
    }
    column[name] = i;
  }
  std::vector<ScanJob> jobs;
  for (int line_no = 2; std::getline(in, line); ++line_no) {
    if (trim(line).empty() || trim(line)[0] == '#') continue;
    const std::string where = path + ": line " + std::to_string(line_no) + ": ";
    // Quotes inside a quoted field are doubled: an odd count leaves one open.
    if (std::count(line.begin(), line.end(), '"') % 2 != 0) {
      return input_error(where + "a quote is not closed");
    }
    const std::vector<std::string> f = split_csv_line(line, sep);
    if (f.size() != header.size()) {
      return input_error(where + std::to_string(f.size()) + " fields, the header has " +
                         std::to_string(header.size()));
    }
    const auto cell = [&](const std::string& name) -> std::string {
      const auto it = column.find(name);
      return it == column.end() ? "" : f[it->second];
    };
    ScanJob job;
    job.settings = defaults;
    job.origin = path + ": line " + std::to_string(line_no);
    if (cell("scan").empty()) return input_error(where + "empty scan");
    const fs::path scan(cell("scan"));
    job.scan = (scan.is_absolute() || base.empty() ? scan : base / scan).lexically_normal();
    job.id = cell("subject_id");
    if (!job.id.empty()) {
      if (auto why = invalid_id_reason(job.id)) {
        return input_error(where + "subject_id '" + job.id + "' " + *why + " (an id is 1 to " +
                           std::to_string(kMaxIdBytes) +
                           " bytes of letters, digits, '.', '_', '-' and non-ASCII "
                           "characters, not starting with '.')");
      }
    }
    explicit_ids.push_back(!job.id.empty());
    if (job.id.empty()) job.id = fs::path(job.scan).stem().string();
    if (const std::string u = lower(cell("units")); !u.empty()) {
      const std::optional<Units> units = parse_units(u);
      if (!units) return input_error(where + "units '" + u + "' (take mm, cm, m or auto)");
      job.settings.units = to_string(*units);
    }
    if (const std::string u = lower(cell("up")); !u.empty()) {
      const std::optional<UpAxis> up = parse_up_axis(u);
      if (!up) return input_error(where + "up '" + u + "' (take z, y, -y, -z or auto)");
      job.settings.up = to_string(*up);  // as the CLI takes it: "+z" is "z"
    }
    if (const std::string p = cell("patch_size"); !p.empty()) {
      const auto v = manifest_number(where, "patch_size", p);
      if (!v.ok() && v.error().code == ExitCode::kUsage) return v.error();  // NaN, inf
      if (!v.ok() || *v < kMinPatchSizeMm || *v > kMaxPatchSizeMm) {
        char range[64];
        std::snprintf(range, sizeof range, "%g to %g", kMinPatchSizeMm, kMaxPatchSizeMm);
        return input_error(where + "patch_size '" + p + "' (a number of mm, " + range + ")");
      }
      job.settings.patch_size_mm = *v;
    }
    if (const std::string m = cell("min_intensity"); !m.empty()) {
      const auto v = manifest_number(where, "min_intensity", m);
      BODYSKIN_TRY(v);
      job.settings.min_intensity = *v;
    }
    if (std::string fm = cell("formats"); !fm.empty()) {
      // ';' between formats; in a ';'- or tab-separated manifest the cell may use ','.
      std::replace(fm.begin(), fm.end(), ',', ';');
      auto formats = parse_formats(fm, ';');
      if (!formats.ok()) return input_error(where + formats.error().message);
      job.settings.formats = *formats;
    }
    jobs.push_back(std::move(job));
  }
  return jobs;
}

std::vector<std::string> batch_written_names(const std::string& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  const fs::path d(dir);
  if (std::ifstream in(d / kResultName); in && fs::is_regular_file(d / kResultName, ec)) {
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_object() && j.contains("outputs") && j["outputs"].is_array()) {
      for (const auto& o : j["outputs"]) {
        if (!o.is_string()) continue;
        for (const std::string& f : files_of_output(o.get<std::string>())) names.push_back(f);
      }
    }
    names.insert(names.end(), {kResultName, kLogName, kReportName});
  }
  for (fs::directory_iterator it(d, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(kLockPrefix, 0) != 0) continue;
    const std::string summary = name.substr(std::string(kLockPrefix).size());
    names.insert(names.end(), {summary + ".csv", summary + ".jsonl"});
  }
  return names;
}

Result<std::vector<std::string>> assign_ids(const std::vector<std::string>& ids,
                                            const std::vector<bool>& explicit_ids,
                                            const std::vector<std::string>& origins) {
  const auto place = [&](std::size_t i) {
    return i < origins.size() && !origins[i].empty() ? origins[i] : "scan " + std::to_string(i + 1);
  };
  // The given ids first: a generated one must never take one of them, whatever the order.
  std::map<std::string, std::size_t> given;  // subject_id -> input position
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (!explicit_ids[i]) continue;
    const auto [it, fresh] = given.emplace(ids[i], i);
    if (!fresh) {
      return input_error("subject_id '" + ids[i] + "' is given twice (" + place(it->second) +
                         " and " + place(i) + ")");
    }
  }
  std::vector<std::string> out;
  std::set<std::string> used;
  for (const auto& [id, i] : given) used.insert(id);
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (explicit_ids[i]) {
      out.push_back(ids[i]);
      continue;
    }
    std::string id = generated_id(ids[i]);
    if (used.count(id)) {
      int n = 2;
      while (used.count(id + "-" + std::to_string(n))) ++n;
      id += "-" + std::to_string(n);
    }
    used.insert(id);
    out.push_back(id);
  }
  return out;
}

Result<std::vector<ScanJob>> expand_inputs(const std::vector<std::string>& inputs,
                                           const ScanSettings& defaults,
                                           const std::string& outdir) {
  std::vector<ScanJob> jobs;
  std::vector<bool> explicit_ids;
  const auto add_scan = [&](const fs::path& p) {
    ScanJob job;
    job.scan = p.string();
    job.id = p.stem().string();
    job.settings = defaults;
    jobs.push_back(std::move(job));
    explicit_ids.push_back(false);
  };
  // Per folder of a folder input, the files a batch wrote there (an earlier OUTDIR).
  std::map<fs::path, std::set<std::string>> written;
  const auto batch_wrote = [&](const fs::path& p) {
    auto it = written.find(p.parent_path());
    if (it == written.end()) {
      const auto names = batch_written_names(p.parent_path().string());
      it =
          written.emplace(p.parent_path(), std::set<std::string>(names.begin(), names.end())).first;
    }
    const std::string name = p.filename().string();
    return it->second.count(name) > 0 || is_temp_name(name);
  };
  for (const std::string& input : inputs) {
    std::error_code ec;
    if (fs::is_directory(input, ec)) {
      std::vector<fs::path> files;
      for (fs::recursive_directory_iterator it(input, ec), end; !ec && it != end;
           it.increment(ec)) {
        if (it->is_directory() && is_under(it->path(), outdir)) {
          it.disable_recursion_pending();
          continue;
        }
        if (!it->is_regular_file()) continue;
        if (!kScanExtensions.count(lower(it->path().extension().string()))) continue;
        if (is_manifest(it->path().string()) || batch_wrote(it->path())) continue;
        files.push_back(it->path());
      }
      if (ec) return input_error(input + ": cannot list the folder: " + ec.message());
      std::sort(files.begin(), files.end());
      for (const fs::path& p : files) add_scan(p);
    } else if (!fs::exists(input, ec)) {
      return input_error(input + ": no such file or folder");
    } else if (is_manifest(input)) {
      auto rows = parse_manifest(input, defaults, explicit_ids);
      BODYSKIN_TRY(rows);
      for (ScanJob& j : *rows) jobs.push_back(std::move(j));
    } else {
      add_scan(input);
    }
  }
  std::vector<std::string> raw, origins;
  for (const ScanJob& j : jobs) {
    raw.push_back(j.id);
    origins.push_back(j.origin);
  }
  auto ids = assign_ids(raw, explicit_ids, origins);
  BODYSKIN_TRY(ids);
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    jobs[i].index = i;
    jobs[i].id = (*ids)[i];
  }
  return jobs;
}

Result<Shard> parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  const auto bad = usage_error("--shard '" + text + "': give K/N with 1 <= K <= N, e.g. 2/4");
  if (slash == std::string::npos) return bad;
  const auto k = parse_number(text.substr(0, slash)), n = parse_number(text.substr(slash + 1));
  if (!k || !n || *k != static_cast<double>(static_cast<std::size_t>(*k)) ||
      *n != static_cast<double>(static_cast<std::size_t>(*n)) || *k < 1 || *k > *n) {
    return bad;
  }
  return Shard{static_cast<std::size_t>(*k), static_cast<std::size_t>(*n)};
}

std::vector<ScanJob> select_shard(const std::vector<ScanJob>& jobs, const Shard& shard) {
  std::vector<ScanJob> out;
  for (const ScanJob& j : jobs) {
    if (j.index % shard.n == shard.k - 1) out.push_back(j);
  }
  return out;
}

}  // namespace bodyskin::batch
