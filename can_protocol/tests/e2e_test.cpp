#include "navgw/can/e2e.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "navgw/can/candump.hpp"
#include "navgw/can/frame_text.hpp"

namespace navgw::can {
namespace {

const std::string kTestData = NAVGW_TESTDATA;

std::vector<std::uint8_t> bytes(std::string_view s) {
  return {s.begin(), s.end()};
}

Frame frame_of(std::string_view text) {
  Frame f;
  const FrameTextResult r = parse_frame_text(text, f);
  EXPECT_TRUE(r.ok()) << text;
  return f;
}

// Bit-at-a-time CRC-8, MSB first, written from the definition: the independent reference.
std::uint8_t reference_crc8(const std::vector<std::uint8_t>& data, Crc8Params p) {
  std::uint8_t reg = p.init;
  for (const std::uint8_t b : data) {
    reg = static_cast<std::uint8_t>(reg ^ b);
    for (int i = 0; i < 8; ++i) {
      const bool top = (reg & 0x80U) != 0;
      reg = static_cast<std::uint8_t>(reg << 1);
      if (top) reg = static_cast<std::uint8_t>(reg ^ p.poly);
    }
  }
  return static_cast<std::uint8_t>(reg ^ p.xorout);
}

// ---- CRCs ----

TEST(Crc8, CatalogueCheckValues) {
  // The CRC catalogue's check: the CRC of the nine ASCII bytes "123456789".
  EXPECT_EQ(crc8_sae_j1850(bytes("123456789")), 0x4B);
  EXPECT_EQ(crc8_h2f(bytes("123456789")), 0xDF);
  EXPECT_EQ(Crc8({0x07, 0x00, 0x00}).compute(bytes("123456789")), 0xF4);  // CRC-8/SMBUS
  static_assert(Crc8(kCrc8SaeJ1850).compute(std::array<std::uint8_t, 1>{0x00}) == 0x3B);
}

TEST(Crc8, AutosarCrcLibraryExamples) {
  // AUTOSAR SWS CRC Library, the example tables for Crc_CalculateCRC8 and Crc_CalculateCRC8H2F.
  struct Example {
    std::vector<std::uint8_t> data;
    std::uint8_t j1850;
    std::uint8_t h2f;
  };
  const std::vector<Example> examples{
      {{0x00, 0x00, 0x00, 0x00}, 0x59, 0x12},
      {{0xF2, 0x01, 0x83}, 0x37, 0xC2},
      {{0x0F, 0xAA, 0x00, 0x55}, 0x79, 0xC6},
      {{0x00, 0xFF, 0x55, 0x11}, 0xB8, 0x77},
      {{0x33, 0x22, 0x55, 0xAA, 0xBB, 0xCC, 0xDD, 0xEE, 0xFF}, 0xCB, 0x11},
      {{0x92, 0x6B, 0x55}, 0x8C, 0x33},
      {{0xFF, 0xFF, 0xFF, 0xFF}, 0x74, 0x6C},
  };
  for (const Example& e : examples) {
    EXPECT_EQ(crc8_sae_j1850(e.data), e.j1850);
    EXPECT_EQ(crc8_h2f(e.data), e.h2f);
  }
}

TEST(Crc8, TableMatchesBitwiseReferenceAndStreams) {
  constexpr std::uint32_t kSeed = 8675309;
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  std::mt19937 rng(kSeed);
  for (int n = 0; n < 500; ++n) {
    const Crc8Params p{static_cast<std::uint8_t>(rng()), static_cast<std::uint8_t>(rng()),
                       static_cast<std::uint8_t>(rng())};
    std::vector<std::uint8_t> data(rng() % 65);
    for (auto& b : data)
      b = static_cast<std::uint8_t>(rng());
    const Crc8 crc(p);
    ASSERT_EQ(crc.compute(data), reference_crc8(data, p)) << "poly " << int{p.poly};
    const std::size_t cut = data.empty() ? 0 : rng() % data.size();
    const std::span<const std::uint8_t> all(data);
    EXPECT_EQ(crc.finish(crc.update(crc.update(crc.init(), all.first(cut)), all.subspan(cut))),
              crc.compute(data));
  }
}

// ---- the simple checksums ----

TEST(Checksums, ToyotaByteSumByHand) {
  // SPEED (0xB4) from the RAV4 log: 0x00 + 0xB4 (id bytes) + 8 (length) + 0x1D + 0x0B + 0x7A = 0x15E.
  const Frame f = frame_of("0B4#000000001D0B7A5E");
  EXPECT_EQ(toyota_checksum(f, 7), 0x5E);
  // 29-bit ids contribute their two low bytes only: 0x12 + 0x34 + 2 + 0xFF = 0x147.
  EXPECT_EQ(toyota_checksum(frame_of("00001234#FF00"), 1), 0x47);
}

TEST(Checksums, XorByHand) {
  EXPECT_EQ(xor_checksum(frame_of("123#0F00F0FF"), 3), 0xFF);  // 0x0F ^ 0x00 ^ 0xF0
  EXPECT_EQ(xor_checksum(frame_of("123#0F00F0FF"), 0), 0x0F);  // 0x00 ^ 0xF0 ^ 0xFF
}

// ---- codec: positions, data ids, generation ----

E2eProfile crc_profile(std::size_t byte, Crc8Params crc = kCrc8SaeJ1850) {
  E2eProfile p;
  p.checksum.algorithm = ChecksumAlgorithm::kCrc8;
  p.checksum.byte = byte;
  p.checksum.crc = crc;
  return p;
}

TEST(E2eCodec, CrcCoversEveryByteButItsOwn) {
  const E2eCodec codec(crc_profile(2));
  const Frame f = frame_of("123#1122FF3344");
  EXPECT_EQ(codec.compute_checksum(f), reference_crc8({0x11, 0x22, 0x33, 0x44}, kCrc8SaeJ1850));
}

TEST(E2eCodec, AutosarStyleDataIds) {
  // Profile 1 style: the data id's low, then high byte, then the payload without the CRC (byte 0).
  E2eProfile p1 = crc_profile(0, {0x1D, 0x00, 0x00});
  p1.checksum.data_id_mode = DataIdMode::kPrependLowHigh;
  p1.checksum.data_id = 0x1234;
  const Frame f = frame_of("123#00A1A2A3");
  EXPECT_EQ(E2eCodec(p1).compute_checksum(f),
            reference_crc8({0x34, 0x12, 0xA1, 0xA2, 0xA3}, {0x1D, 0x00, 0x00}));

  // Profile 2 style: the payload without the CRC, then the list entry the counter (low nibble of byte 1)
  // selects.
  E2eProfile p2 = crc_profile(0, kCrc8H2F);
  p2.counter = BitLayout{.start_bit = 8, .length = 4};
  p2.checksum.data_id_mode = DataIdMode::kAppendFromList;
  for (std::size_t i = 0; i < 16; ++i)
    p2.checksum.data_id_list[i] = static_cast<std::uint8_t>(0xC0 + i);
  const Frame g = frame_of("123#0007BEEF");
  EXPECT_EQ(E2eCodec(p2).compute_checksum(g), reference_crc8({0x07, 0xBE, 0xEF, 0xC7}, kCrc8H2F));
}

TEST(E2eCodec, CountersInBothByteOrders) {
  // Toyota STEERING_LKA: COUNTER : 6|6@0+ (Motorola, MSB at bit 6 of byte 0: bits 6..1).
  E2eProfile motorola;
  motorola.counter = BitLayout{.start_bit = 6, .length = 6, .order = BitOrder::kMotorola};
  const E2eCodec m(motorola);
  Frame f = frame_of("123#81000000");
  m.set_counter(f, 0x2A);  // 101010 into bits 6..1, bits 7 and 0 kept
  EXPECT_EQ(f.data[0], 0x80 | (0x2A << 1) | 0x01);
  EXPECT_EQ(m.counter(f), 0x2AU);
  EXPECT_EQ(m.counter_modulus(), 64U);

  // An Intel counter spanning two bytes: 12 bits from bit 4.
  E2eProfile intel;
  intel.counter = BitLayout{.start_bit = 4, .length = 12};
  const E2eCodec i(intel);
  Frame g = frame_of("123#0F000000");
  i.set_counter(g, 0xABC);
  EXPECT_EQ(g.data[0], 0xCF);
  EXPECT_EQ(g.data[1], 0xAB);
  EXPECT_EQ(i.counter(g), 0xABCU);
  EXPECT_EQ(i.bytes_needed(), 2U);
}

std::uint8_t constant_checksum(const Frame& /*frame*/, std::size_t /*checksum_byte*/) noexcept {
  return 0x5A;
}

TEST(E2eCodec, GeneratedChecksumsValidateForEveryAlgorithm) {
  for (const ChecksumAlgorithm a : {ChecksumAlgorithm::kCrc8, ChecksumAlgorithm::kXor,
                                    ChecksumAlgorithm::kToyotaSum, ChecksumAlgorithm::kCustom}) {
    E2eProfile p;
    p.checksum.algorithm = a;
    p.checksum.byte = 7;
    p.checksum.custom = a == ChecksumAlgorithm::kCustom ? &constant_checksum : nullptr;
    p.counter = BitLayout{.start_bit = 0, .length = 4};
    const E2eCodec codec(p);
    Frame f = frame_of("2E4#0102030405060700");
    codec.set_checksum(f);
    EXPECT_TRUE(codec.checksum_ok(f)) << static_cast<int>(a);
    f.data[3] ^= 0x10;
    EXPECT_EQ(codec.checksum_ok(f), a == ChecksumAlgorithm::kCustom) << static_cast<int>(a);
  }
}

TEST(E2eCodec, InconsistentProfilesAreRejectedAtConstruction) {
  E2eProfile p;
  p.checksum.algorithm = ChecksumAlgorithm::kCustom;  // no function
  EXPECT_THROW(E2eCodec{p}, std::invalid_argument);
  p = crc_profile(7);
  p.checksum.algorithm = ChecksumAlgorithm::kXor;
  p.checksum.data_id_mode = DataIdMode::kPrependLowHigh;  // data ids only for CRCs
  EXPECT_THROW(E2eCodec{p}, std::invalid_argument);
  p = crc_profile(0);
  p.checksum.data_id_mode = DataIdMode::kAppendFromList;  // no counter to index the list
  EXPECT_THROW(E2eCodec{p}, std::invalid_argument);
  p = crc_profile(64);
  EXPECT_THROW(E2eCodec{p}, std::invalid_argument);
  p = crc_profile(0);
  p.counter = BitLayout{.start_bit = 4, .length = 4};  // inside the checksum byte
  EXPECT_THROW(E2eCodec{p}, std::invalid_argument);
  p.counter = BitLayout{.start_bit = 8, .length = 4, .is_signed = true};
  EXPECT_THROW(E2eCodec{p}, std::invalid_argument);
  p.counter = BitLayout{.start_bit = 8, .length = 33};
  EXPECT_THROW(E2eCodec{p}, std::invalid_argument);
  p.counter = BitLayout{.start_bit = 8, .length = 4};
  p.max_counter_step = 16;
  EXPECT_THROW(E2eCodec{p}, std::invalid_argument);
  p.max_counter_step = 15;
  EXPECT_NO_THROW(E2eCodec{p});
  p.invalid_after = 0;
  EXPECT_THROW(E2eCodec{p}, std::invalid_argument);
}

// ---- checker: counters and hysteresis ----

E2eProfile counter_profile(std::uint32_t length, std::uint32_t max_step = 1) {
  E2eProfile p = crc_profile(0);
  p.counter = BitLayout{.start_bit = 8, .length = length};
  p.max_counter_step = max_step;
  return p;
}

Frame protected_frame(const E2eCodec& codec, std::uint32_t counter) {
  Frame f = frame_of("123#0000112233");
  codec.set_counter(f, counter);
  codec.set_checksum(f);
  return f;
}

TEST(E2eChecker, CounterWrapsModuloItsLength) {
  E2eChecker checker(counter_profile(4));
  for (const std::uint32_t c : {13U, 14U, 15U, 0U, 1U}) {
    const E2eResult r = checker.check(protected_frame(checker.codec(), c));
    EXPECT_EQ(r.status, E2eStatus::kOk) << c;
    EXPECT_EQ(r.lost, 0U);
  }
}

TEST(E2eChecker, RepeatsAndJumpsAreErrorsUnlessWithinTheAllowedStep) {
  E2eChecker strict(counter_profile(4));
  const E2eCodec& codec = strict.codec();
  EXPECT_TRUE(strict.check(protected_frame(codec, 5)).frame_ok());
  EXPECT_EQ(strict.check(protected_frame(codec, 5)).status, E2eStatus::kCounterRepeated);
  EXPECT_EQ(strict.check(protected_frame(codec, 7)).status, E2eStatus::kCounterJump);
  EXPECT_TRUE(strict.check(protected_frame(codec, 8)).frame_ok());  // 7 became the reference
  EXPECT_EQ(strict.check(protected_frame(codec, 7)).status, E2eStatus::kCounterJump);  // backwards = 15 steps

  E2eChecker lenient(counter_profile(4, 3));
  EXPECT_TRUE(lenient.check(protected_frame(codec, 14)).frame_ok());
  const E2eResult r = lenient.check(protected_frame(codec, 1));  // 15, 0 lost: a step of 3 across the wrap
  EXPECT_TRUE(r.frame_ok());
  EXPECT_EQ(r.lost, 2U);
  EXPECT_EQ(lenient.check(protected_frame(codec, 5)).status, E2eStatus::kCounterJump);
}

TEST(E2eChecker, ABadChecksumDoesNotMoveTheCounterReference) {
  E2eChecker checker(counter_profile(8));
  EXPECT_TRUE(checker.check(protected_frame(checker.codec(), 10)).frame_ok());
  Frame corrupt = protected_frame(checker.codec(), 11);
  corrupt.data[4] ^= 0x01;
  EXPECT_EQ(checker.check(corrupt).status, E2eStatus::kBadChecksum);
  EXPECT_TRUE(checker.check(protected_frame(checker.codec(), 11)).frame_ok());
}

TEST(E2eChecker, ShortRemoteAndErrorFramesDoNotCarryTheFields) {
  E2eChecker checker(counter_profile(4));
  EXPECT_EQ(checker.check(frame_of("123#00")).status, E2eStatus::kTooShort);  // counter in byte 1
  EXPECT_EQ(checker.check(frame_of("123#R8")).status, E2eStatus::kTooShort);
  EXPECT_EQ(checker.check(frame_of("20000004#0000000000000000")).status, E2eStatus::kTooShort);
}

TEST(E2eChecker, ValidityHysteresis) {
  // GIVEN defaults: invalid after 5 bad frames in a row, valid after 2 good ones
  E2eChecker checker(counter_profile(8));
  const E2eCodec& codec = checker.codec();
  std::uint32_t c = 0;
  Frame bad = protected_frame(codec, 0);
  bad.data[0] ^= 0xFF;
  // THEN it starts invalid and needs two good frames
  EXPECT_FALSE(checker.valid());
  EXPECT_FALSE(checker.check(protected_frame(codec, c++)).message_valid);
  EXPECT_TRUE(checker.check(protected_frame(codec, c++)).message_valid);
  // AND four bad frames, then a good one, keep it valid
  for (int i = 0; i < 4; ++i)
    EXPECT_TRUE(checker.check(bad).message_valid) << i;
  EXPECT_TRUE(checker.check(protected_frame(codec, c++)).message_valid);
  // AND the fifth consecutive bad frame makes it invalid
  for (int i = 0; i < 4; ++i)
    EXPECT_TRUE(checker.check(bad).message_valid) << i;
  const E2eResult fifth = checker.check(bad);
  EXPECT_FALSE(fifth.frame_ok());
  EXPECT_FALSE(fifth.message_valid);
  // AND one good frame is not enough to recover, two are
  EXPECT_FALSE(checker.check(protected_frame(codec, c++)).message_valid);
  EXPECT_TRUE(checker.check(protected_frame(codec, c++)).message_valid);
  checker.reset();
  EXPECT_FALSE(checker.valid());
}

TEST(ValidityHysteresis, ConfigurableCounts) {
  ValidityHysteresis h(2, 3);
  EXPECT_FALSE(h.update(true));
  EXPECT_FALSE(h.update(false));  // a bad one restarts the run of good ones
  EXPECT_FALSE(h.update(true));
  EXPECT_FALSE(h.update(true));
  EXPECT_TRUE(h.update(true));
  EXPECT_TRUE(h.update(false));
  EXPECT_FALSE(h.update(false));
}

TEST(E2eProtector, GeneratesASequenceTheCheckerAccepts) {
  E2eProfile p = crc_profile(7, kCrc8H2F);
  p.counter = BitLayout{.start_bit = 51, .length = 4, .order = BitOrder::kMotorola};  // bits 3..0 of byte 6
  E2eProtector protector(p, 14);
  E2eChecker checker(p);
  std::vector<std::uint32_t> counters;
  for (int i = 0; i < 20; ++i) {
    Frame f = frame_of("321#1122334455660000");
    ASSERT_TRUE(protector.protect(f));
    counters.push_back(checker.codec().counter(f));
    EXPECT_TRUE(checker.check(f).frame_ok()) << i;
  }
  EXPECT_EQ(counters[0], 14U);
  EXPECT_EQ(counters[1], 15U);
  EXPECT_EQ(counters[2], 0U);
  EXPECT_TRUE(checker.valid());
  Frame too_short = frame_of("321#11");
  EXPECT_FALSE(protector.protect(too_short));
  EXPECT_THROW(E2eProtector(p, 16), std::invalid_argument);
}

// ---- every Toyota checksum of the real RAV4 log ----

// Ids and checksum bytes of the DBC's messages with a CHECKSUM signal, read from the DBC text (the model is
// not this test's business): BO_ <id> <name>: <length> <node>, then  SG_ CHECKSUM : <start>|8@0+ ...
std::map<std::uint32_t, std::size_t> toyota_checksum_bytes(const std::string& dbc_path) {
  std::ifstream in(dbc_path);
  EXPECT_TRUE(in.is_open()) << dbc_path;
  std::map<std::uint32_t, std::size_t> result;
  std::uint32_t current_id = 0;
  for (std::string line; std::getline(in, line);) {
    std::istringstream words(line);
    std::string first;
    words >> first;
    if (first == "BO_") {
      words >> current_id;
    } else if (first == "SG_") {
      std::string name;
      std::string colon;
      std::string layout;
      words >> name >> colon >> layout;
      if (name != "CHECKSUM") continue;
      // "63|8@0+": an 8-bit Motorola field whose MSB is bit 7 of byte start / 8 fills that byte.
      const std::size_t bar = layout.find('|');
      const int start = std::stoi(layout.substr(0, bar));
      EXPECT_EQ(layout.substr(bar), "|8@0+") << line;
      EXPECT_EQ(start % 8, 7) << line;
      result[current_id] = static_cast<std::size_t>(start / 8);
    }
  }
  return result;
}

TEST(E2eRealData, EveryToyotaChecksumInTheRav4LogValidates) {
  const std::map<std::uint32_t, std::size_t> checksum_bytes =
      toyota_checksum_bytes(kTestData + "/comma2k19_rav4/toyota_rav4_2017.dbc");
  EXPECT_EQ(checksum_bytes.size(), 13U);
  std::map<std::uint32_t, E2eChecker> checkers;
  for (const auto& [id, byte] : checksum_bytes) {
    E2eProfile p;
    p.checksum.algorithm = ChecksumAlgorithm::kToyotaSum;
    p.checksum.byte = byte;
    checkers.emplace(id, E2eChecker(p));
  }

  std::ifstream in(kTestData + "/comma2k19_rav4/can.log");
  CandumpReader reader(in);
  CandumpRecord r;
  std::size_t checked = 0;
  std::size_t failed = 0;
  std::size_t corrupted_detected = 0;
  std::map<std::uint32_t, std::size_t> per_id;
  while (reader.next(r) == ReadResult::kRecord) {
    if (r.iface != "can0") continue;  // the DBC describes the powertrain bus
    const auto it = checkers.find(r.frame.id);
    if (it == checkers.end()) continue;
    const E2eResult res = it->second.check(r.frame);
    ++checked;
    ++per_id[r.frame.id];
    if (!res.frame_ok()) ++failed;
    // A single flipped bit anywhere in the payload must be caught by a byte sum.
    Frame corrupt = r.frame;
    corrupt.data[checked % corrupt.len] ^= static_cast<std::uint8_t>(1U << (checked % 8));
    if (!it->second.codec().checksum_ok(corrupt)) ++corrupted_detected;
  }
  EXPECT_EQ(reader.stats().bad_lines, 0U);
  EXPECT_EQ(checked, 12'656U);
  EXPECT_EQ(failed, 0U);
  EXPECT_EQ(corrupted_detected, checked);
  // The six protected messages on can0 in these 60 s.
  EXPECT_EQ(per_id, (std::map<std::uint32_t, std::size_t>{
                        {180, 2487}, {466, 1890}, {467, 1890}, {608, 3000}, {610, 1499}, {705, 1890}}));
  for (const auto& [id, checker] : checkers) {
    if (per_id.contains(id)) {
      EXPECT_TRUE(checker.valid()) << id;
    }
  }
}

}  // namespace
}  // namespace navgw::can
