// SOURCE_DATE_EPOCH (reproducible-builds.org/specs/source-date-epoch): when it is set, the
// date written into files (the STEP and IGES headers) is this one, not the clock's, so
// that the same input gives the same bytes.
#pragma once

#include <ctime>
#include <optional>

#include "core/result.h"

namespace bodyskin {

// The variable's time, nullopt when it is unset or empty. A value that is not a whole
// number of seconds since 1970 (digits only) is a usage error: the specification asks a
// build to fail rather than quietly write the clock's date.
Result<std::optional<std::time_t>> source_date_epoch();

}  // namespace bodyskin
