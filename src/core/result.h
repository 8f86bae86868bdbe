// Result<T>: expected failures are values, not exceptions (STYLE.md, rule 3).
//
// An Error carries the exit code the CLI will return and a message that already
// says what was wrong and where ("scan.ply: byte offset 1234: ..."). The CLI
// prints it as one line "error: <message>".
#pragma once

#include <cassert>
#include <string>
#include <utility>
#include <variant>

namespace bodyskin {

// Exit codes of the bodyskin command; documented in `bodyskin --help` and README.
enum class ExitCode : int {
  kOk = 0,
  kInternal = 1,     // a bug or an unexpected failure (please report)
  kUsage = 2,        // bad command line: unknown option, bad value
  kInput = 3,        // input file missing, unreadable or malformed
  kOutput = 4,       // an output file could not be written
  kReconstruct = 5,  // the scan was read but is not a body the pipeline can model
  kScansFailed = 6,  // `bodyskin batch`: some scans failed (in the summary); the rest converted
};

struct Error {
  ExitCode code = ExitCode::kInternal;
  std::string message;
};

inline Error input_error(std::string message) { return {ExitCode::kInput, std::move(message)}; }
inline Error output_error(std::string message) { return {ExitCode::kOutput, std::move(message)}; }
inline Error usage_error(std::string message) { return {ExitCode::kUsage, std::move(message)}; }
inline Error reconstruct_error(std::string message) {
  return {ExitCode::kReconstruct, std::move(message)};
}

template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}      // NOLINT: implicit by design
  Result(Error error) : v_(std::move(error)) {}  // NOLINT: implicit by design

  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }

  T& value() & {
    assert(ok());
    return std::get<0>(v_);
  }
  const T& value() const& {
    assert(ok());
    return std::get<0>(v_);
  }
  T&& value() && {
    assert(ok());
    return std::get<0>(std::move(v_));
  }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

  const Error& error() const {
    assert(!ok());
    return std::get<1>(v_);
  }

 private:
  std::variant<T, Error> v_;
};

// Result<void>: success or an Error.
struct Ok {};
using Status = Result<Ok>;
inline Status ok_status() { return Ok{}; }

}  // namespace bodyskin

// Propagate an error from an expression returning Result<...>.
#define BODYSKIN_RETURN_IF_ERROR(expr)                           \
  do {                                                           \
    auto bodyskin_status_ = (expr);                              \
    if (!bodyskin_status_.ok()) return bodyskin_status_.error(); \
  } while (0)

// Return the error a Result<...> variable holds, if any (the variable is not copied: it may
// hold a mesh). For an expression, BODYSKIN_RETURN_IF_ERROR.
#define BODYSKIN_TRY(result)                     \
  do {                                           \
    if (!(result).ok()) return (result).error(); \
  } while (0)
