#include "core/source_date.h"

#include <charconv>
#include <cstdlib>
#include <string>

namespace bodyskin {

Result<std::optional<std::time_t>> source_date_epoch() {
  const char* text = std::getenv("SOURCE_DATE_EPOCH");
  if (!text || !*text) return std::optional<std::time_t>{};
  const std::string s(text);
  long long seconds = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), seconds);
  if (ec != std::errc() || end != s.data() + s.size() || s[0] == '-' ||
      seconds > 253402300799LL) {  // 9999-12-31T23:59:59Z
    return usage_error("SOURCE_DATE_EPOCH '" + s +
                       "' is not a whole number of seconds since 1970-01-01 (up to year 9999)");
  }
  return std::optional<std::time_t>{static_cast<std::time_t>(seconds)};
}

}  // namespace bodyskin
