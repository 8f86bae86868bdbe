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

// The sizes a test loops over (tolerances, coarsest first): all of them at full sizes, the
// coarsest alone with small inputs, where the finer tessellations of the test surfaces
// take minutes (0.01 mm) or tens of seconds (0.1 mm) and run the same code.
inline std::vector<double> coarsest_with_small_inputs(
    std::initializer_list<double> coarsest_first) {
  std::vector<double> v(coarsest_first);
  if (small_inputs() && v.size() > 1) v.resize(1);
  return v;
}

}  // namespace bodyskin::test
