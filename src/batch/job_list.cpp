#include "batch/job_list.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

namespace bodyskin::batch {

namespace fs = std::filesystem;

namespace {

// The extensions the scan readers take (io/detect_format.cpp).
const std::set<std::string> kScanExtensions = {".ply", ".xyz", ".asc", ".pts",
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

// Is `p` inside `dir` (both made absolute and normal)?
bool is_under(const fs::path& p, const fs::path& dir) {
  std::error_code ec;
  const fs::path a = fs::weakly_canonical(p, ec), d = fs::weakly_canonical(dir, ec);
  const auto [dm, am] = std::mismatch(d.begin(), d.end(), a.begin(), a.end());
  return dm == d.end();
}

// Ids that would clash with the batch's own files in OUTDIR.
bool reserved_id(const std::string& id) {
  return id.rfind("summary.", 0) == 0 || id.rfind("summary-", 0) == 0;
}

std::string sanitize_id(const std::string& raw) {
  std::string id;
  for (char c : raw) {
    const bool safe =
        std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-';
    id += safe ? c : '_';
  }
  if (id.empty()) id = "scan";
  if (id[0] == '.') id[0] = '_';
  if (reserved_id(id)) id = "_" + id;
  return id;
}

}  // namespace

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

std::vector<std::string> split_csv_line(const std::string& line) {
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
    } else if (c == ',') {
      fields.emplace_back();
    } else if (c != '\r') {
      fields.back() += c;
    }
  }
  for (std::string& f : fields) f = trim(f);
  return fields;
}

bool is_manifest(const std::string& path) {
  if (lower(fs::path(path).extension().string()) != ".csv") return false;
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return false;
  for (const std::string& f : split_csv_line(line)) {
    if (lower(f) == "scan") return true;
  }
  return false;
}

Result<std::vector<ScanJob>> parse_manifest(const std::string& path, const ScanSettings& defaults,
                                            std::vector<bool>& explicit_ids) {
  std::ifstream in(path);
  if (!in) return input_error(path + ": cannot open the manifest");
  const fs::path base = fs::path(path).parent_path();
  std::string line;
  std::getline(in, line);
  if (std::count(line.begin(), line.end(), '"') % 2 != 0) {
    return input_error(path + ": line 1: a quote is not closed");
  }
  const std::vector<std::string> header = split_csv_line(line);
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
    const std::vector<std::string> f = split_csv_line(line);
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
    if (cell("scan").empty()) return input_error(where + "empty scan");
    const fs::path scan(cell("scan"));
    job.scan = (scan.is_absolute() || base.empty() ? scan : base / scan).lexically_normal();
    job.id = cell("subject_id");
    explicit_ids.push_back(!job.id.empty());
    if (job.id.empty()) job.id = fs::path(job.scan).stem().string();
    if (const std::string u = lower(cell("units")); !u.empty()) {
      if (u != "mm" && u != "cm" && u != "m" && u != "auto") {
        return input_error(where + "units '" + u + "' (take mm, cm, m or auto)");
      }
      job.settings.units = u;
    }
    if (const std::string u = lower(cell("up")); !u.empty()) {
      if (u != "z" && u != "y" && u != "auto") {
        return input_error(where + "up '" + u + "' (take z, y or auto)");
      }
      job.settings.up = u;
    }
    if (const std::string p = cell("patch_size"); !p.empty()) {
      const auto v = parse_number(p);
      if (!v || *v < 5 || *v > 200) {
        return input_error(where + "patch_size '" + p + "' (a number of mm, 5 to 200)");
      }
      job.settings.patch_size_mm = v;
    }
    if (const std::string m = cell("min_intensity"); !m.empty()) {
      const auto v = parse_number(m);
      if (!v) return input_error(where + "min_intensity '" + m + "' is not a number");
      job.settings.min_intensity = v;
    }
    if (const std::string fm = cell("formats"); !fm.empty()) {
      auto formats = parse_formats(fm, ';');
      if (!formats.ok()) return input_error(where + formats.error().message);
      job.settings.formats = *formats;
    }
    jobs.push_back(std::move(job));
  }
  return jobs;
}

Result<std::vector<std::string>> assign_ids(const std::vector<std::string>& ids,
                                            const std::vector<bool>& explicit_ids) {
  std::vector<std::string> out;
  std::set<std::string> used;
  std::map<std::string, std::size_t> explicit_at;  // sanitized subject_id -> input position
  for (std::size_t i = 0; i < ids.size(); ++i) {
    std::string id = sanitize_id(ids[i]);
    if (explicit_ids[i]) {
      const auto [it, fresh] = explicit_at.emplace(id, i);
      if (!fresh) {
        return input_error("subject_id '" + ids[i] + "' is given twice (scans " +
                           std::to_string(it->second + 1) + " and " + std::to_string(i + 1) +
                           " of the list)");
      }
    }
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
        if (is_manifest(it->path().string())) continue;
        files.push_back(it->path());
      }
      if (ec) return input_error(input + ": cannot list the folder: " + ec.message());
      std::sort(files.begin(), files.end());
      for (const fs::path& p : files) add_scan(p);
    } else if (!fs::exists(input, ec)) {
      return input_error(input + ": no such file or folder");
    } else if (is_manifest(input)) {
      auto rows = parse_manifest(input, defaults, explicit_ids);
      if (!rows.ok()) return rows.error();
      for (ScanJob& j : *rows) jobs.push_back(std::move(j));
    } else {
      add_scan(input);
    }
  }
  std::vector<std::string> raw;
  for (const ScanJob& j : jobs) raw.push_back(j.id);
  auto ids = assign_ids(raw, explicit_ids);
  if (!ids.ok()) return ids.error();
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
