// Little-endian loads from byte buffers. ROS1 bags and ROS1 message serialization are
// little-endian on every platform, so values are assembled from bytes, never reinterpreted in
// place (no alignment or host-endianness assumptions).
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace radcal::rosbag::internal {

template <typename T>
T LoadLittleEndian(const std::uint8_t* bytes) {
  static_assert(std::is_arithmetic_v<T>);
  using Bits = std::conditional_t<
      sizeof(T) == 1, std::uint8_t,
      std::conditional_t<sizeof(T) == 2, std::uint16_t,
                         std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>>>;
  static_assert(sizeof(Bits) == sizeof(T));
  Bits bits = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) {
    bits = static_cast<Bits>(bits | (static_cast<Bits>(bytes[i]) << (8 * i)));
  }
  return std::bit_cast<T>(bits);
}

}  // namespace radcal::rosbag::internal
