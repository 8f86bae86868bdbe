// The job list of a batch: scan files, folders and manifests expanded into one ordered list
// of scans, each with its output id and its reconstruct settings; and shards of that list.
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
  ScanSettings settings;
};

// Canonical extension of a --formats / manifest name ("stp" -> "step", "iges" -> "igs"),
// or nullopt when unknown.
std::optional<std::string> canonical_format(const std::string& name);

// "step,igs,glb,stl" (or ';'-separated in a manifest cell) -> canonical extensions, in the
// order given, without repeats. "none" means report only (empty list).
Result<std::vector<std::string>> parse_formats(const std::string& list, char separator);

// True when `path` is a .csv whose first line is a header with a "scan" column (a point
// cloud CSV has numbers or x,y,z there).
bool is_manifest(const std::string& path);

// Expands the inputs in order: a scan file is one job; a folder gives every file the scan
// readers take (.ply .xyz .asc .pts .csv .txt .obj .stl, recursively, sorted by path; files
// under `outdir` and manifests are left out); a manifest gives one job per row. Ids are
// assigned and made unique (see assign_ids). Errors (kInput): a missing input, a malformed
// manifest (file and line named).
Result<std::vector<ScanJob>> expand_inputs(const std::vector<std::string>& inputs,
                                           const ScanSettings& defaults, const std::string& outdir);

// Manifest rows: header with "scan" and optional subject_id, units, up, patch_size,
// min_intensity, formats; relative scan paths are relative to the manifest's folder.
// `explicit_ids[i]` is true when the row named its subject_id.
Result<std::vector<ScanJob>> parse_manifest(const std::string& path, const ScanSettings& defaults,
                                            std::vector<bool>& explicit_ids);

// Makes an id safe as a folder name (letters, digits, '.', '_', '-'; no leading '.') and
// unique in input order: a repeated stem gets "-2", "-3", ... A repeated explicit subject_id
// is an error (a manifest mistake, not two scans of one subject). `ids` holds the raw ids.
Result<std::vector<std::string>> assign_ids(const std::vector<std::string>& ids,
                                            const std::vector<bool>& explicit_ids);

// --shard K/N: 1 <= K <= N. Scan i of the whole list belongs to shard (i mod N) + 1, so the
// shards are balanced and the same inputs in the same order always give the same subsets.
struct Shard {
  std::size_t k = 1, n = 1;
};
Result<Shard> parse_shard(const std::string& text);
std::vector<ScanJob> select_shard(const std::vector<ScanJob>& jobs, const Shard& shard);

// Splits one CSV line (RFC 4180 quotes, no embedded newlines).
std::vector<std::string> split_csv_line(const std::string& line);

}  // namespace bodyskin::batch
