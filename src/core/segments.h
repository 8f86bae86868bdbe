// The six body segments of the paper (section 3.3, figure 1).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

namespace bodyskin {

enum class Segment : std::uint8_t { kHead, kTorso, kLeftArm, kRightArm, kLeftLeg, kRightLeg };
inline constexpr int kSegmentCount = 6;
inline constexpr std::array<Segment, kSegmentCount> kAllSegments = {
    Segment::kHead,     Segment::kTorso,   Segment::kLeftArm,
    Segment::kRightArm, Segment::kLeftLeg, Segment::kRightLeg};

// Report names: "head" (head and shoulders), "torso", "left_arm", "right_arm",
// "left_leg", "right_leg". Left and right are the subject's own.
constexpr const char* to_string(Segment s) {
  switch (s) {
    case Segment::kHead:
      return "head";
    case Segment::kTorso:
      return "torso";
    case Segment::kLeftArm:
      return "left_arm";
    case Segment::kRightArm:
      return "right_arm";
    case Segment::kLeftLeg:
      return "left_leg";
    case Segment::kRightLeg:
      return "right_leg";
  }
  return "?";
}

inline std::optional<Segment> parse_segment(std::string_view s) {
  for (Segment g : kAllSegments) {
    if (s == to_string(g)) return g;
  }
  return std::nullopt;
}

constexpr int index_of(Segment s) { return static_cast<int>(s); }

}  // namespace bodyskin
