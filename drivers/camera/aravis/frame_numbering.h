// How many frames a device numbered but never delivered between two frame ids. GigE Vision 1.x
// block ids are 16 bits and wrap from 65535 to 1 (0 is not a valid id); GigE Vision 2 extended ids
// and USB3 Vision's are 64 bits and do not wrap in practice.
#pragma once

#include <cstdint>

namespace gridscan::drivers::aravis {

constexpr std::uint64_t kMaxShortBlockId = 65535;

// Frames missed between `previous` and `current`, which follows it; 0 when `current` does not
// come after `previous` (a repeat or a restarted device: nothing to count).
constexpr std::uint64_t framesMissedBetween(std::uint64_t previous, std::uint64_t current) {
  if (previous >= 1 && previous <= kMaxShortBlockId && current >= 1 &&
      current <= kMaxShortBlockId) {
    const std::uint64_t step = (current + kMaxShortBlockId - previous) % kMaxShortBlockId;
    // Half the id space ahead is as far as a real gap goes; beyond that the id went backwards.
    return step == 0 || step > kMaxShortBlockId / 2 ? 0 : step - 1;
  }
  return current > previous ? current - previous - 1 : 0;
}

}  // namespace gridscan::drivers::aravis
