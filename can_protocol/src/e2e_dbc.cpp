#include "navgw/can/e2e_dbc.hpp"

#include <array>
#include <utility>

namespace navgw::can {
namespace {

constexpr std::array<std::pair<std::string_view, E2eAlgorithmName>, 5> kAlgorithms{{
    {"none", E2eAlgorithmName::kNone},
    {"crc8_sae_j1850", E2eAlgorithmName::kSaeJ1850},
    {"crc8h2f", E2eAlgorithmName::kH2F},
    {"xor", E2eAlgorithmName::kXor},
    {"toyota", E2eAlgorithmName::kToyota},
}};
static_assert(
    [] {
      for (std::size_t i = 0; i < kAlgorithms.size(); ++i)
        if (kAlgorithms[i].second != kE2eAlgorithms.at(i)) return false;
      return kAlgorithms.size() == kE2eAlgorithms.size();
    }(),
    "kE2eAlgorithms lists the algorithms in the order of their labels");

const Signal* find_any(const Message& m, std::string_view a, std::string_view b) noexcept {
  const Signal* s = m.find_signal(a);
  return s != nullptr ? s : m.find_signal(b);
}

BitLayout layout_of(const Signal& s) noexcept {
  return {s.start_bit, s.length,
          s.byte_order == ByteOrder::kLittleEndian ? BitOrder::kIntel : BitOrder::kMotorola, s.is_signed};
}

}  // namespace

std::optional<E2eAlgorithmName> parse_e2e_algorithm(std::string_view name) noexcept {
  for (const auto& [text, value] : kAlgorithms)
    if (text == name) return value;
  return std::nullopt;
}

std::string_view to_string(E2eAlgorithmName name) noexcept {
  for (const auto& [text, value] : kAlgorithms)
    if (value == name) return text;
  return "none";
}

E2eFromDbc e2e_profile_from_dbc(const Message& message, E2eAlgorithmName fallback) {
  E2eFromDbc out;
  E2eAlgorithmName algorithm = fallback;
  if (const Attribute* a = message.find_attribute("NavgwE2EChecksum")) {
    const auto* index = std::get_if<std::int64_t>(&a->value);
    if (index == nullptr || *index < 0 || static_cast<std::size_t>(*index) >= kAlgorithms.size()) {
      out.error = "NavgwE2EChecksum of " + message.name() + " is not one of the known algorithms";
      return out;
    }
    algorithm = kAlgorithms[static_cast<std::size_t>(*index)].second;
  }
  const Signal* checksum = find_any(message, "CRC", "CHECKSUM");
  const Signal* counter = find_any(message, "ALIVE", "COUNTER");
  if (algorithm == E2eAlgorithmName::kNone || (checksum == nullptr && counter == nullptr)) return out;
  E2eProfile p;
  if (checksum != nullptr) {
    const bool aligned = checksum->length == 8 && !checksum->is_float() &&
                         (checksum->byte_order == ByteOrder::kLittleEndian ? checksum->start_bit % 8 == 0
                                                                           : checksum->start_bit % 8 == 7);
    if (!aligned) {
      out.error = message.name() + "." + checksum->name + " is not an 8-bit byte-aligned checksum";
      return out;
    }
    p.checksum.byte = checksum->start_bit / 8;
    switch (algorithm) {
      case E2eAlgorithmName::kSaeJ1850:
      case E2eAlgorithmName::kH2F:
        p.checksum.algorithm = ChecksumAlgorithm::kCrc8;
        p.checksum.crc = algorithm == E2eAlgorithmName::kH2F ? kCrc8H2F : kCrc8SaeJ1850;
        if (const Attribute* id = message.find_attribute("NavgwE2EDataId")) {
          if (const auto* v = std::get_if<std::int64_t>(&id->value);
              v != nullptr && *v >= 0 && *v <= 0xFFFF) {
            p.checksum.data_id_mode = DataIdMode::kPrependLowHigh;
            p.checksum.data_id = static_cast<std::uint16_t>(*v);
          } else {
            out.error = "NavgwE2EDataId of " + message.name() + " must be an integer 0..65535";
            return out;
          }
        }
        break;
      case E2eAlgorithmName::kXor:
        p.checksum.algorithm = ChecksumAlgorithm::kXor;
        break;
      case E2eAlgorithmName::kToyota:
        p.checksum.algorithm = ChecksumAlgorithm::kToyotaSum;
        break;
      case E2eAlgorithmName::kNone:
        break;
    }
  }
  if (counter != nullptr) {
    if (counter->is_signed || counter->is_float() || counter->length > 32) {
      out.error = message.name() + "." + counter->name + " is not an unsigned counter of at most 32 bits";
      return out;
    }
    p.counter = layout_of(*counter);
  }
  out.profile = p;
  return out;
}

}  // namespace navgw::can
