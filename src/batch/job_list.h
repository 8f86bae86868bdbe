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
  std::string origin;     // "list.csv: line 3" for a manifest row, else ""
  ScanSettings settings;
};

// Ids (folder names under OUTDIR, stems of the files in them). The longest file name the
// batch makes in OUTDIR/<id>/ is "<id>.step.tmp-<pid>-<n>", which must fit NAME_MAX (255
// bytes) with room for a pid and a counter: 200 bytes leave 55.
inline constexpr std::size_t kMaxIdBytes = 200;

// Why `id` cannot be a subject_id, or nullopt when it can. The rule: 1 to kMaxIdBytes bytes
// of ASCII letters, digits, '.', '_', '-' and any non-ASCII characters (valid UTF-8, no C1
// controls); not starting with '.'; not "summary." or "summary-" at the start (the batch's
// own files in OUTDIR). Ids are compared byte for byte: "Zo\u00eb" (NFC) and "Zoe\u0308"
// (NFD) are two ids, two folders.
std::optional<std::string> invalid_id_reason(const std::string& id);

// Canonical extension of a --formats / manifest name ("stp" -> "step", "iges" -> "igs"),
// or nullopt when unknown.
std::optional<std::string> canonical_format(const std::string& name);

// "step,igs,glb,stl" (or ';'-separated in a manifest cell) -> canonical extensions, in the
// order given, without repeats. "none" means report only (empty list).
Result<std::vector<std::string>> parse_formats(const std::string& list, char separator);

// The separator of a manifest whose header line is `line`: ',' ';' or tab, the first that
// gives a "scan" column (spreadsheets write ';' where the decimal mark is ','); a leading
// UTF-8 byte order mark is ignored. nullopt: not a manifest's header.
std::optional<char> manifest_separator(std::string line);

// True when `path` is a regular .csv file whose first line is a header with a "scan"
// column (a point cloud CSV has numbers or x,y,z there). A FIFO or device is never opened
// (it would block): not a manifest.
bool is_manifest(const std::string& path);

// Expands the inputs in order: a scan file is one job; a folder gives every regular file
// the scan readers take (.ply .pcd .xyz .asc .pts .csv .txt .obj .stl, recursively, sorted by
// path) except manifests, files under `outdir`, and what a batch wrote into any other
// folder (see batch_written_names); a manifest gives one job per row. Ids are assigned and
// made unique (see assign_ids). Errors: a missing input, a malformed manifest (kInput, file
// and line named); a manifest number that is NaN or infinite (kUsage, file and line).
Result<std::vector<ScanJob>> expand_inputs(const std::vector<std::string>& inputs,
                                           const ScanSettings& defaults, const std::string& outdir);

// Manifest rows: header with "scan" and optional subject_id, units, up, patch_size,
// min_intensity, formats; relative scan paths are relative to the manifest's folder.
// `explicit_ids[i]` is true when the row named its subject_id.
Result<std::vector<ScanJob>> parse_manifest(const std::string& path, const ScanSettings& defaults,
                                            std::vector<bool>& explicit_ids);

// The names of the files a batch wrote in folder `dir`, for a folder input to leave out:
// in a scan's folder (one with a result.json) the outputs that result.json lists, their
// sidecars, result.json and log.txt; in an OUTDIR (one with a ".lock-summary*" file) the
// summaries. Without either, nothing.
std::vector<std::string> batch_written_names(const std::string& dir);

// Ids in input order. A given subject_id (`explicit_ids[i]`) is kept as it is: it must
// pass invalid_id_reason (checked where it is read) and a repeated one is an error naming
// both places (`origins`, may be empty). A generated id is the file stem with every byte
// the rule does not take replaced by '_', cut to leave room for a suffix, and made unique
// against every given id and the generated ones before it: "-2", "-3", ...
Result<std::vector<std::string>> assign_ids(const std::vector<std::string>& ids,
                                            const std::vector<bool>& explicit_ids,
                                            const std::vector<std::string>& origins = {});

// --shard K/N: 1 <= K <= N. Scan i of the whole list belongs to shard (i mod N) + 1, so the
// shards are balanced and the same inputs in the same order always give the same subsets.
struct Shard {
  std::size_t k = 1, n = 1;
};
Result<Shard> parse_shard(const std::string& text);
std::vector<ScanJob> select_shard(const std::vector<ScanJob>& jobs, const Shard& shard);

// Splits one CSV line (RFC 4180 quotes, no embedded newlines) at `separator`.
std::vector<std::string> split_csv_line(const std::string& line, char separator = ',');

}  // namespace bodyskin::batch
