// Whether the tests take their smaller inputs: in the instrumented build (AddressSanitizer,
// UBSan and libFuzzer's coverage; tools/sanitizer-build.sh) the code runs 10-100x slower,
// so a test whose size adds no coverage (a finer tolerance on the same surfaces, four
// bodies where one takes the same code paths) takes its smaller input there: the same code,
// fewer patches or triangles. The Release suite always runs the full sizes, and so does
// the instrumented one with BODYSKIN_FULL_SIZES=1 in the environment
// (tools/run-long-tests.sh).
#pragma once

#include <cstdlib>
#include <initializer_list>
#include <vector>

namespace bodyskin::test {

#ifndef BODYSKIN_SANITIZED
#error "BODYSKIN_SANITIZED is set by tests/CMakeLists.txt (bodyskin_add_test)"
#endif
// AddressSanitizer is compiled in: gcc says so with __SANITIZE_ADDRESS__, clang with
// __has_feature(address_sanitizer).
#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kAddressSanitizer = true;
#elif defined(__has_feature)
inline constexpr bool kAddressSanitizer = __has_feature(address_sanitizer);
#else
inline constexpr bool kAddressSanitizer = false;
#endif

inline bool small_inputs() {
  static const bool small =
      BODYSKIN_SANITIZED != 0 && std::getenv("BODYSKIN_FULL_SIZES") == nullptr;
  return small;
}

// The sizes a test loops over (tolerances, finest last): all of them at full sizes, all but
// the finest with small inputs, where a 0.01 mm tessellation of the test surfaces alone
// takes minutes.
inline std::vector<double> finest_at_full_size_only(std::initializer_list<double> finest_last) {
  std::vector<double> v(finest_last);
  if (small_inputs() && v.size() > 1) v.pop_back();
  return v;
}

}  // namespace bodyskin::test
