// The names of the files a batch writes under OUTDIR (the head of run_batch.cpp says what each
// holds). One place for the pool that writes them, the folder listing that leaves them
// out and the check that no scan is one of them.
#pragma once

#include <string>

namespace bodyskin::batch {

// In OUTDIR/<id>/, besides the outputs "<id>.<ext>" and their sidecars.
inline constexpr const char* kReportName = "report.json";
inline constexpr const char* kResultName = "result.json";
inline constexpr const char* kLogName = "log.txt";

// In OUTDIR: "<summary name>.csv", ".jsonl" and the lock ".lock-<summary name>"; the
// summary name is "summary" or "summary-K-of-N" (a shard).
inline constexpr const char* kSummaryStem = "summary";
inline constexpr const char* kLockPrefix = ".lock-";

// Is `name` a temporary name of AtomicOutput ("<path>.tmp-<pid>-<n>"), as a killed writer
// leaves it?
bool is_temp_name(const std::string& name);

}  // namespace bodyskin::batch
