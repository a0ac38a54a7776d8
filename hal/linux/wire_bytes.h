#pragma once
/// @file wire_bytes.h
/// Explicit little-endian encoding for the wire formats of docs/protocols.md: every field is
/// written and read at its offset, byte by byte, whatever the host's byte order (no struct is
/// ever copied to or from a buffer). Bounds are the caller's contract: encoders and decoders
/// check a message's length once, then address fixed offsets inside it.

#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>

namespace teleloco::wire {

using Bytes = std::span<std::uint8_t>;
using ConstBytes = std::span<const std::uint8_t>;

inline void putU8(Bytes b, std::size_t at, std::uint8_t v) { b[at] = v; }
inline void putU16(Bytes b, std::size_t at, std::uint16_t v) {
  b[at] = static_cast<std::uint8_t>(v);
  b[at + 1] = static_cast<std::uint8_t>(v >> 8);
}
inline void putU32(Bytes b, std::size_t at, std::uint32_t v) {
  for (std::size_t i = 0; i < 4; ++i) b[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}
inline void putU64(Bytes b, std::size_t at, std::uint64_t v) {
  for (std::size_t i = 0; i < 8; ++i) b[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}
inline void putI64(Bytes b, std::size_t at, std::int64_t v) { putU64(b, at, static_cast<std::uint64_t>(v)); }
inline void putF32(Bytes b, std::size_t at, float v) { putU32(b, at, std::bit_cast<std::uint32_t>(v)); }
inline void putF64(Bytes b, std::size_t at, double v) { putU64(b, at, std::bit_cast<std::uint64_t>(v)); }

inline std::uint8_t getU8(ConstBytes b, std::size_t at) { return b[at]; }
inline std::uint16_t getU16(ConstBytes b, std::size_t at) {
  return static_cast<std::uint16_t>(b[at] | (b[at + 1] << 8));
}
inline std::uint32_t getU32(ConstBytes b, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v |= std::uint32_t{b[at + i]} << (8 * i);
  return v;
}
inline std::uint64_t getU64(ConstBytes b, std::size_t at) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < 8; ++i) v |= std::uint64_t{b[at + i]} << (8 * i);
  return v;
}
inline std::int64_t getI64(ConstBytes b, std::size_t at) { return static_cast<std::int64_t>(getU64(b, at)); }
inline float getF32(ConstBytes b, std::size_t at) { return std::bit_cast<float>(getU32(b, at)); }
inline double getF64(ConstBytes b, std::size_t at) { return std::bit_cast<double>(getU64(b, at)); }

/// CRC-32 of IEEE 802.3 (reflected 0xEDB88320, init and final XOR 0xFFFFFFFF); table-driven,
/// the table built at compile time.
std::uint32_t crc32(ConstBytes data);

}  // namespace teleloco::wire
