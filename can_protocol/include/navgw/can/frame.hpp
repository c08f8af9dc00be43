// A CAN frame as the rest of navgw sees it: classic, FD, remote or error, independent of SocketCAN's
// structs (the gateway converts at the socket boundary). Lengths are in bytes, never DLC codes.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace navgw::can {

inline constexpr std::size_t kClassicMaxLen = 8;
inline constexpr std::size_t kFdMaxLen = 64;
inline constexpr std::uint32_t kStandardIdMask = 0x7FFU;
inline constexpr std::uint32_t kExtendedIdMask = 0x1FFFFFFFU;

enum class FrameKind : std::uint8_t {
  kClassic,  // classic data frame, 0..8 bytes
  kFd,       // CAN FD data frame, a valid FD length 0..64
  kRemote,   // classic remote request; `len` is the requested length, `data` unused
  kError,    // controller error frame; `id` holds the CAN_ERR_* class bits, 8 data bytes of detail
};

struct Frame {
  std::uint32_t id = 0;  // 11- or 29-bit identifier, no flag bits
  bool extended = false;
  FrameKind kind = FrameKind::kClassic;
  bool brs = false;  // FD bit-rate switch
  bool esi = false;  // FD error-state indicator
  std::uint8_t len = 0;
  std::array<std::uint8_t, kFdMaxLen> data{};

  [[nodiscard]] std::span<const std::uint8_t> payload() const noexcept { return {data.data(), len}; }
  [[nodiscard]] std::span<std::uint8_t> payload() noexcept { return {data.data(), len}; }
  [[nodiscard]] bool is_data() const noexcept {
    return kind == FrameKind::kClassic || kind == FrameKind::kFd;
  }
};

// True for the lengths a CAN FD frame can carry (0..8, 12, 16, 20, 24, 32, 48, 64), ISO 11898-1:2015.
[[nodiscard]] constexpr bool is_valid_fd_length(std::size_t len) noexcept {
  return len <= 8 || len == 12 || len == 16 || len == 20 || len == 24 || len == 32 || len == 48 || len == 64;
}

// Smallest FD length that holds `len` bytes (the padding a transmitter must apply); 64 caps.
[[nodiscard]] constexpr std::size_t fd_length_for(std::size_t len) noexcept {
  constexpr std::array<std::size_t, 7> steps{12, 16, 20, 24, 32, 48, 64};
  if (len <= 8) return len;
  for (std::size_t s : steps)
    if (len <= s) return s;
  return kFdMaxLen;
}

// A frame with the kernel (or log) receive time and the bus it came from.
struct TimedFrame {
  std::int64_t t_ns = 0;  // nanoseconds on the source clock (CLOCK_REALTIME for SocketCAN, log time)
  Frame frame;
};

}  // namespace navgw::can
