// The can-utils frame syntax (lib.c's parse_canframe / snprintf_canframe): the text form of one frame used
// by cansend, candump -L and canplayer logs.
//   <id>#<data>         classic; 3 hex digits = 11-bit id, 8 hex digits = 29-bit id; data 0..8 bytes in hex,
//                       optionally separated by '.' ("123#DE.AD.BE.EF")
//   <id>#R[<len>]       remote request, optional requested length 0..8
//   <id>##<flags><data> CAN FD; one hex flag nibble (1 = BRS, 2 = ESI, 4 = FDF, which kernels since 5.14 set
//                       on every received FD frame and which the frame kind already implies), data 0..64
//                       bytes, padded by the parser to the next valid FD length as the kernel would send it
//   error frames        a 29-bit-style id with CAN_ERR_FLAG (0x20000000) set: "20000004#0004000000000000"
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "navgw/can/frame.hpp"

namespace navgw::can {

inline constexpr std::uint32_t kErrorFrameFlag = 0x20000000U;  // CAN_ERR_FLAG in the text syntax

enum class FrameTextError : std::uint8_t {
  kNone,
  kBadId,           // missing, non-hex, or neither 3 nor 8 digits
  kMissingHash,     // no '#' after the id
  kBadData,         // odd number of hex digits or a non-hex character
  kTooLong,         // more bytes than the frame kind allows
  kBadFdFlags,      // the FD flag nibble is missing or not hex
  kBadRemoteLength  // "R" followed by something other than a digit 0..8
};

struct FrameTextResult {
  FrameTextError error = FrameTextError::kNone;
  std::size_t column = 0;  // 0-based offset into the text where the problem was found
  [[nodiscard]] bool ok() const noexcept { return error == FrameTextError::kNone; }
};

// Parses exactly one frame from `text` (no surrounding whitespace). Never allocates.
[[nodiscard]] FrameTextResult parse_frame_text(std::string_view text, Frame& out) noexcept;

// A short description of an error, for messages ("odd number of hex digits in data").
[[nodiscard]] std::string_view describe(FrameTextError error) noexcept;

// Writes the can-utils text of `frame` into `out` (at least kMaxFrameTextLen bytes); returns the length.
inline constexpr std::size_t kMaxFrameTextLen = 8 + 2 + 1 + 2 * kFdMaxLen;
std::size_t format_frame_text(const Frame& frame, char* out) noexcept;
[[nodiscard]] std::string format_frame_text(const Frame& frame);

}  // namespace navgw::can
