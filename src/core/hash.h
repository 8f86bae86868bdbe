// splitmix64's finaliser: a cheap, well-mixed 64-bit hash (the clean stage's cell slots and
// thinned references, the surface sampler's per-triangle seeds).
#pragma once

#include <cstdint>

namespace bodyskin {

inline std::uint64_t splitmix64_mix(std::uint64_t k) {
  k ^= k >> 30;
  k *= 0xbf58476d1ce4e5b9ull;
  k ^= k >> 27;
  k *= 0x94d049bb133111ebull;
  k ^= k >> 31;
  return k;
}

}  // namespace bodyskin
