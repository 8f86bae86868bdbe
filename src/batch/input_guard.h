// The batch never removes or overwrites an input (issue 11): before any work, every scan
// of the list is checked against every file the batch would write or remove in OUTDIR.
#pragma once

#include <vector>

#include "batch/job_list.h"
#include "batch/run_batch.h"
#include "core/result.h"

namespace bodyskin::batch {

// kUsage, naming the scan and the output, when a scan of `all` (the whole list: a scan of
// another shard counts too) is a file that the jobs of `selected` would write or remove:
// the same path (after resolving the folders), the same file through a symlink (either
// way) or a hard link (same st_dev and st_ino), or a name the batch removes as a
// temporary. The files: OUTDIR/<id>/ output_files, result.json, log.txt, and the
// summaries and lock in OUTDIR. The whole batch is refused, not only that scan: such an
// overlap is a command-line mistake (OUTDIR inside the scans' folders, one output format
// the scans' own) that usually hits every scan, and one message before any work says it
// once instead of a failed row per scan.
Status check_scans_are_not_outputs(const std::vector<ScanJob>& all,
                                   const std::vector<ScanJob>& selected,
                                   const BatchOptions& options);

}  // namespace bodyskin::batch
