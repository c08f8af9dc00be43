#include "navgw/can/e2e.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace navgw::can {
namespace {

constexpr Crc8 kSaeJ1850Table{kCrc8SaeJ1850};
constexpr Crc8 kH2FTable{kCrc8H2F};

PreparedBits::Buffer buffer_of(const Frame& frame) noexcept {
  return PreparedBits::Buffer{frame.data};
}
PreparedBits::MutableBuffer buffer_of(Frame& frame) noexcept {
  return PreparedBits::MutableBuffer{frame.data};
}

void require(bool condition, const char* what) {
  if (!condition) throw std::invalid_argument(std::string("E2E profile: ") + what);
}

// True if the counter's field has a bit in payload byte `byte`: write an all-ones counter into zeros.
bool counter_touches_byte(const PreparedBits& counter, std::size_t byte) {
  Frame probe;
  counter.insert(buffer_of(probe), counter.mask());
  return probe.data[byte] != 0;
}

}  // namespace

std::uint8_t crc8_sae_j1850(std::span<const std::uint8_t> bytes) noexcept {
  return kSaeJ1850Table.compute(bytes);
}
std::uint8_t crc8_h2f(std::span<const std::uint8_t> bytes) noexcept {
  return kH2FTable.compute(bytes);
}

std::uint8_t toyota_checksum(const Frame& frame, std::size_t checksum_byte) noexcept {
  unsigned sum = ((frame.id >> 8) & 0xFFU) + (frame.id & 0xFFU) + frame.len;
  for (std::size_t i = 0; i < frame.len; ++i)
    if (i != checksum_byte) sum += frame.data[i];
  return static_cast<std::uint8_t>(sum & 0xFFU);
}

std::uint8_t xor_checksum(const Frame& frame, std::size_t checksum_byte) noexcept {
  std::uint8_t x = 0;
  for (std::size_t i = 0; i < frame.len; ++i)
    if (i != checksum_byte) x = static_cast<std::uint8_t>(x ^ frame.data[i]);
  return x;
}

E2eCodec::E2eCodec(const E2eProfile& profile) : profile_(profile), crc_(profile.checksum.crc) {
  const ChecksumSpec& cs = profile.checksum;
  require((cs.algorithm == ChecksumAlgorithm::kCustom) == (cs.custom != nullptr),
          "a custom checksum function goes with ChecksumAlgorithm::kCustom, and only with it");
  require(cs.data_id_mode == DataIdMode::kNone || cs.algorithm == ChecksumAlgorithm::kCrc8,
          "a data id is mixed into CRCs only");
  require(cs.data_id_mode != DataIdMode::kAppendFromList || profile.counter.has_value(),
          "a data id list is indexed by the counter, which the profile lacks");
  require(cs.byte < kFdMaxLen, "checksum byte beyond 64 bytes");
  require(profile.invalid_after >= 1 && profile.valid_after >= 1, "hysteresis counts must be at least 1");
  if (cs.algorithm != ChecksumAlgorithm::kNone) bytes_needed_ = cs.byte + 1;
  if (profile.counter) {
    const BitLayout& layout = *profile.counter;
    require(!layout.is_signed && layout.length <= 32, "the counter must be unsigned and at most 32 bits");
    counter_ = PreparedBits::prepare(layout);
    require(counter_.has_value(), "invalid counter bit layout");
    require(cs.algorithm == ChecksumAlgorithm::kNone || !counter_touches_byte(*counter_, cs.byte),
            "the counter overlaps the checksum byte");
    counter_modulus_ = std::uint64_t{1} << layout.length;
    require(profile.max_counter_step >= 1 && profile.max_counter_step < counter_modulus_,
            "max_counter_step must be 1..2^length-1");
    bytes_needed_ = std::max(bytes_needed_, counter_->bytes_needed());
  }
}

std::uint8_t E2eCodec::compute_checksum(const Frame& frame) const noexcept {
  const ChecksumSpec& cs = profile_.checksum;
  switch (cs.algorithm) {
    case ChecksumAlgorithm::kNone:
      return 0;
    case ChecksumAlgorithm::kXor:
      return xor_checksum(frame, cs.byte);
    case ChecksumAlgorithm::kToyotaSum:
      return toyota_checksum(frame, cs.byte);
    case ChecksumAlgorithm::kCustom:
      return cs.custom(frame, cs.byte);
    case ChecksumAlgorithm::kCrc8:
      break;
  }
  std::uint8_t reg = crc_.init();
  if (cs.data_id_mode == DataIdMode::kPrependLowHigh) {
    reg = crc_.update(reg, static_cast<std::uint8_t>(cs.data_id & 0xFFU));
    reg = crc_.update(reg, static_cast<std::uint8_t>(cs.data_id >> 8));
  }
  const std::span<const std::uint8_t> payload = frame.payload();
  reg = crc_.update(reg, payload.first(cs.byte));
  reg = crc_.update(reg, payload.subspan(cs.byte + 1));
  if (cs.data_id_mode == DataIdMode::kAppendFromList)
    reg = crc_.update(reg, cs.data_id_list[counter(frame) % 16U]);
  return crc_.finish(reg);
}

bool E2eCodec::checksum_ok(const Frame& frame) const noexcept {
  return !has_checksum() || frame.data[profile_.checksum.byte] == compute_checksum(frame);
}

std::uint32_t E2eCodec::counter(const Frame& frame) const noexcept {
  return counter_ ? static_cast<std::uint32_t>(counter_->extract(buffer_of(frame))) : 0U;
}

void E2eCodec::set_counter(Frame& frame, std::uint32_t value) const noexcept {
  if (counter_) counter_->insert(buffer_of(frame), value);
}

void E2eCodec::set_checksum(Frame& frame) const noexcept {
  if (has_checksum()) frame.data[profile_.checksum.byte] = compute_checksum(frame);
}

bool ValidityHysteresis::update(bool good) noexcept {
  if (good == valid_) {
    run_ = 0;
    return valid_;
  }
  if (++run_ >= (valid_ ? invalid_after_ : valid_after_)) {
    valid_ = !valid_;
    run_ = 0;
  }
  return valid_;
}

void ValidityHysteresis::reset() noexcept {
  run_ = 0;
  valid_ = false;
}

std::string_view describe(E2eStatus status) noexcept {
  switch (status) {
    case E2eStatus::kOk:
      return "ok";
    case E2eStatus::kTooShort:
      return "frame too short for its checksum or counter";
    case E2eStatus::kBadChecksum:
      return "wrong checksum";
    case E2eStatus::kCounterRepeated:
      return "alive counter repeated";
    case E2eStatus::kCounterJump:
      return "alive counter jumped";
  }
  return "unknown status";
}

E2eResult E2eChecker::check(const Frame& frame) noexcept {
  E2eResult r;
  if (!codec_.carries_fields(frame)) {
    r.status = E2eStatus::kTooShort;
  } else if (!codec_.checksum_ok(frame)) {
    r.status = E2eStatus::kBadChecksum;
  } else if (codec_.has_counter()) {
    const std::uint32_t c = codec_.counter(frame);
    if (have_counter_) {
      // Step modulo 2^n: unsigned wrap-around, then the field's mask.
      const std::uint64_t step = (std::uint64_t{c} - last_counter_) & (codec_.counter_modulus() - 1U);
      if (step == 0) {
        r.status = E2eStatus::kCounterRepeated;
      } else if (step > codec_.profile().max_counter_step) {
        r.status = E2eStatus::kCounterJump;
      } else {
        r.lost = static_cast<std::uint32_t>(step - 1U);
      }
    }
    last_counter_ = c;
    have_counter_ = true;
  }
  r.message_valid = validity_.update(r.frame_ok());
  return r;
}

void E2eChecker::reset() noexcept {
  have_counter_ = false;
  last_counter_ = 0;
  validity_.reset();
}

E2eProtector::E2eProtector(const E2eProfile& profile, std::uint32_t first_counter)
    : codec_(profile), next_counter_(first_counter) {
  require(!codec_.has_counter() || first_counter < codec_.counter_modulus(),
          "first counter beyond the counter's range");
}

bool E2eProtector::protect(Frame& frame) noexcept {
  if (!codec_.carries_fields(frame)) return false;
  if (codec_.has_counter()) {
    codec_.set_counter(frame, next_counter_);
    next_counter_ =
        static_cast<std::uint32_t>((std::uint64_t{next_counter_} + 1U) % codec_.counter_modulus());
  }
  codec_.set_checksum(frame);
  return true;
}

}  // namespace navgw::can
