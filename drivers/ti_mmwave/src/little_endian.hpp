// Little-endian field access for the TI packets. memcpy keeps unaligned reads defined; the
// compilers turn it into a single load on little-endian hosts.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cassert>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

namespace radcal::ti_mmwave::detail {

static_assert(std::endian::native == std::endian::little,
              "the TI decoders read little-endian fields with memcpy");

template <typename T>
T Load(std::span<const std::uint8_t> bytes, std::size_t offset) {
  assert(offset + sizeof(T) <= bytes.size());
  T value;
  std::memcpy(&value, bytes.data() + offset, sizeof(T));
  return value;
}

/// Appends the bytes of a value. Byte-wise push_back keeps GCC 12's -O3 flow analysis from seeing
/// a copy into a possibly empty buffer (its -Wnull-dereference and -Wstringop-overflow false
/// positives on memcpy/insert into a freshly reserved vector).
template <typename T>
void Append(std::vector<std::uint8_t>& bytes, T value) {
  for (const std::uint8_t byte : std::bit_cast<std::array<std::uint8_t, sizeof(T)>>(value)) {
    bytes.push_back(byte);
  }
}

}  // namespace radcal::ti_mmwave::detail
