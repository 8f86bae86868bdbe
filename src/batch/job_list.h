// A batch's job list: scan files, folders and manifests expanded into one ordered list of
// scans, each with its output id and reconstruct settings; and shards of that list. Why
// these rules and limits: see the head of job_list.cpp.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "core/result.h"

namespace bodyskin::batch {

// Per-scan reconstruct settings: the batch's defaults, overridden by a manifest row.
struct ScanSettings {
  std::string units = "auto";  // mm | cm | m | auto
  std::string up = "auto";     // z | y | auto
  std::optional<double> patch_size_mm;
  std::optional<double> min_intensity;
  std::vector<std::string> formats;  // output extensions, canonical: step igs glb gltf stl obj
};

struct ScanJob {
  std::size_t index = 0;  // position in the whole input list, before sharding: summary order
  std::string id;         // folder name under OUTDIR: subject_id or file stem, unique
  std::string scan;       // path of the scan file
  std::string origin;     // "list.csv: line 3" for a manifest row, else ""
  ScanSettings settings;
};

// The longest id (folder name under OUTDIR, stem of the files in it), bytes.
inline constexpr std::size_t kMaxIdBytes = 200;

// Why `id` cannot be a subject_id, or nullopt when it can. The rule: 1 to kMaxIdBytes bytes
// of ASCII letters, digits, '.', '_', '-' and non-ASCII characters (valid UTF-8, no C1
// controls); not starting with '.', "summary." or "summary-". Compared byte for byte.
std::optional<std::string> invalid_id_reason(const std::string& id);

// Canonical extension of a --formats / manifest name ("stp" -> "step"), nullopt if unknown.
std::optional<std::string> canonical_format(const std::string& name);

// "step,igs,glb,stl" (or ';'-separated in a manifest cell) -> canonical extensions, in the
// order given, without repeats. "none" means report only (empty list).
Result<std::vector<std::string>> parse_formats(const std::string& list, char separator);

// The separator of a manifest whose header line is `line`: ',' ';' or tab, the first that
// gives a "scan" column (a leading UTF-8 BOM ignored). nullopt: not a manifest's header.
std::optional<char> manifest_separator(std::string line);

// True when `path` is a regular .csv file whose first line is a header with a "scan"
// column. A FIFO or device is never opened: not a manifest.
bool is_manifest(const std::string& path);

// Expands the inputs in order: a scan file is one job; a folder, every regular file the
// scan readers take (.ply .pcd .xyz .asc .pts .csv .txt .obj .stl, recursively, sorted by
// path) but manifests, files under `outdir` and batch_written_names; a manifest, one job a
// row. Ids: assign_ids. Errors: kInput for a missing input or a malformed manifest; kUsage
// for a NaN or infinite manifest number (both naming file and line).
Result<std::vector<ScanJob>> expand_inputs(const std::vector<std::string>& inputs,
                                           const ScanSettings& defaults, const std::string& outdir);

// Manifest rows (columns scan; optional subject_id, units, up, patch_size, min_intensity,
// formats; scan paths relative to the manifest's folder). explicit_ids[i]: row i named an id.
Result<std::vector<ScanJob>> parse_manifest(const std::string& path, const ScanSettings& defaults,
                                            std::vector<bool>& explicit_ids);

// The files a batch wrote in folder `dir`, for a folder input to leave out: with a
// result.json, it, the outputs it lists, their sidecars and log.txt; with a ".lock-summary*"
// file (an OUTDIR), the summaries; else none.
std::vector<std::string> batch_written_names(const std::string& dir);

// Ids in input order. A given subject_id (explicit_ids[i], checked by invalid_id_reason) is
// kept, a repeated one is kInput naming both places (`origins`, may be empty); others: the
// file stem, bytes the rule refuses made '_', cut, then "-2", "-3", ... until unique.
Result<std::vector<std::string>> assign_ids(const std::vector<std::string>& ids,
                                            const std::vector<bool>& explicit_ids,
                                            const std::vector<std::string>& origins = {});

// --shard K/N: 1 <= K <= N. Scan i of the whole list belongs to shard (i mod N) + 1.
struct Shard {
  std::size_t k = 1, n = 1;
};
Result<Shard> parse_shard(const std::string& text);
std::vector<ScanJob> select_shard(const std::vector<ScanJob>& jobs, const Shard& shard);

// Splits one CSV line (RFC 4180 quotes, no embedded newlines) at `separator`.
std::vector<std::string> split_csv_line(const std::string& line, char separator = ',');

}  // namespace bodyskin::batch
