// E2E protection as a DBC describes it: which frames of a database carry an alive counter and a checksum,
// where, and with which algorithm. One rule for every user (gateway input checks, output frames, the
// simulator, `navgw log encode-csv`, `navgw dbc decode`):
//   - the checksum is the message's 8-bit, byte-aligned signal named CRC or CHECKSUM;
//   - the counter is its unsigned integer signal (1..32 bits) named ALIVE or COUNTER;
//   - the algorithm (for both fields) is the message attribute NavgwE2EChecksum (ENUM "none",
//   "crc8_sae_j1850", "crc8h2f",
//     "xor", "toyota"), else the caller's fallback (e.g. "toyota" for opendbc's Toyota DBCs, which carry
//     no such attribute);
//   - CRC algorithms take the message attribute NavgwE2EDataId (INT) as a 16-bit data id, fed to the CRC
//     low byte first, then high byte, before the payload (AUTOSAR E2E profile 1 order); without the
//     attribute there is no data id.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "navgw/can/dbc.hpp"
#include "navgw/can/e2e.hpp"

namespace navgw::can {

enum class E2eAlgorithmName : std::uint8_t { kNone, kSaeJ1850, kH2F, kXor, kToyota };
// Every algorithm, in the order of the NavgwE2EChecksum labels.
inline constexpr std::array<E2eAlgorithmName, 5> kE2eAlgorithms{
    E2eAlgorithmName::kNone, E2eAlgorithmName::kSaeJ1850, E2eAlgorithmName::kH2F, E2eAlgorithmName::kXor,
    E2eAlgorithmName::kToyota};

// "none", "crc8_sae_j1850", "crc8h2f", "xor", "toyota" (the NavgwE2EChecksum labels); nullopt otherwise.
[[nodiscard]] std::optional<E2eAlgorithmName> parse_e2e_algorithm(std::string_view name) noexcept;
[[nodiscard]] std::string_view to_string(E2eAlgorithmName name) noexcept;

struct E2eFromDbc {
  std::optional<E2eProfile> profile;  // nullopt: the message is not protected (no fields or algorithm none)
  std::string error;                  // non-empty: the DBC describes protection navgw cannot check
};

// The profile of `message` by the rule above. `fallback` applies when the message has no
// NavgwE2EChecksum attribute; algorithm "none" disables both checks. A checksum that is not 8 bits on a
// byte boundary, or a counter that is signed, a float or longer than 32 bits, is an error.
[[nodiscard]] E2eFromDbc e2e_profile_from_dbc(const Message& message,
                                              E2eAlgorithmName fallback = E2eAlgorithmName::kNone);

}  // namespace navgw::can
