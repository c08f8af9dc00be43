#include "navgw/can/codec.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "bits_reference.hpp"
#include "navgw/can/candump.hpp"
#include "navgw/can/dbc_parser.hpp"
#include "navgw/can/frame_text.hpp"

namespace navgw::can {
namespace {

std::shared_ptr<const Database> parse_ok(const std::string& text) {
  DbcParseResult r = parse_dbc(text, "test.dbc");
  for (const DbcDiagnostic& e : r.errors)
    ADD_FAILURE() << e.to_string();
  return r.database;
}

Frame frame_of(std::string_view text) {
  Frame f;
  const FrameTextResult r = parse_frame_text(text, f);
  EXPECT_TRUE(r.ok()) << text << ": " << describe(r.error);
  return f;
}

// A decode buffer, pre-filled with a poison value so that a signal the codec forgot to write shows up.
std::vector<SignalValue> buffer_for(const Codec& codec) {
  return std::vector<SignalValue>(codec.max_signal_count() + 2,
                                  SignalValue{-12345.0, -1, SignalStatus::kValid});
}

constexpr const char* kHeader = R"(VERSION ""
NS_ :
BS_:
BU_: ECU GW
)";

// BASIC: both byte orders, signed, factor/offset, a VAL_ label outside [min|max], a [0|0] signal.
const std::string kBasicDbc = std::string(kHeader) + R"(
BO_ 256 BASIC: 8 ECU
 SG_ SPEED : 7|16@0+ (0.01,-67.67) [0|250] "km/h" GW
 SG_ TEMP : 16|8@1- (0.5,-10) [-74|53.5] "degC" GW
 SG_ FLAG : 24|1@1+ (1,0) [0|1] "" GW
 SG_ GEAR : 28|3@1+ (1,0) [0|5] "" GW
 SG_ ACCEL : 39|16@0- (0.001,0) [-32.768|32.767] "m/s^2" GW
 SG_ NORANGE : 48|16@1- (0.001,0) [0|0] "" GW

BA_DEF_ SG_ "GenSigStartValue" INT 0 65535;
BA_DEF_DEF_ "GenSigStartValue" 0;
BA_ "GenSigStartValue" SG_ 256 SPEED 6767;
VAL_ 256 GEAR 0 "P" 1 "R" 2 "N" 3 "D" 7 "invalid";
)";

enum Basic : std::size_t { kSpeed, kTemp, kFlag, kGear, kAccel, kNoRange, kBasicCount };

class BasicCodec : public testing::Test {
 protected:
  BasicCodec() : codec_(parse_ok(kBasicDbc)), message_(codec_.find("BASIC")) {}
  std::vector<std::optional<double>> none() const { return std::vector<std::optional<double>>(kBasicCount); }

  Codec codec_;
  const MessageCodec* message_;
};

TEST_F(BasicCodec, DecodesHandComputedFrame) {
  ASSERT_NE(message_, nullptr);
  ASSERT_EQ(message_->signal_count(), kBasicCount);
  ASSERT_EQ(message_->message().signals()[kSpeed].name, "SPEED");
  // GIVEN bytes 25 B5 EC 31 80 00 18 FC
  //   SPEED 7|16@0+  = 0x25B5 = 9653 -> 9653 * 0.01 - 67.67 = 28.86 km/h
  //   TEMP 16|8@1-   = 0xEC = -20 -> -20 * 0.5 - 10 = -20 degC
  //   FLAG 24|1      = bit 0 of 0x31 = 1;  GEAR 28|3 = bits 4..6 of 0x31 = 3 ("D")
  //   ACCEL 39|16@0- = 0x8000 = -32768 -> -32.768;  NORANGE 48|16@1- = 0xFC18 = -1000 -> -1.0
  const Frame f = frame_of("100#25B5EC31800018FC");
  std::vector<SignalValue> out = buffer_for(codec_);
  const DecodedFrame d = codec_.decode(f, out);
  ASSERT_EQ(d.message, message_);
  EXPECT_EQ(d.result.valid, kBasicCount);
  EXPECT_EQ(d.result.missing, 0);
  EXPECT_EQ(d.result.length, LengthCheck::kExact);
  EXPECT_EQ(out[kSpeed].raw, 9653);
  EXPECT_NEAR(out[kSpeed].value, 28.86, 1e-12);
  EXPECT_EQ(out[kTemp].raw, -20);
  EXPECT_DOUBLE_EQ(out[kTemp].value, -20.0);
  EXPECT_DOUBLE_EQ(out[kFlag].value, 1.0);
  EXPECT_EQ(out[kGear].raw, 3);
  ASSERT_NE(message_->label(kGear, out[kGear].raw), nullptr);
  EXPECT_EQ(*message_->label(kGear, out[kGear].raw), "D");
  EXPECT_EQ(message_->label(kGear, 4), nullptr);
  EXPECT_EQ(message_->label(kSpeed, 9653), nullptr);
  EXPECT_EQ(out[kAccel].raw, -32768);
  EXPECT_DOUBLE_EQ(out[kAccel].value, -32.768);
  EXPECT_DOUBLE_EQ(out[kNoRange].value, -1.0);
  for (std::size_t i = 0; i < kBasicCount; ++i)
    EXPECT_TRUE(out[i].valid()) << i;
  EXPECT_EQ(out[kBasicCount].value, -12345.0);  // nothing written beyond the message's signals
}

TEST_F(BasicCodec, ShortFrameDecodesWhatFitsAndReportsTheRestMissing) {
  // GIVEN the same data cut to 5 bytes: ACCEL needs bytes 4-5, NORANGE bytes 6-7
  std::vector<SignalValue> out = buffer_for(codec_);
  const DecodedFrame d = codec_.decode(frame_of("100#25B5EC3180"), out);
  EXPECT_EQ(d.result.length, LengthCheck::kShort);
  EXPECT_EQ(d.result.valid, 4);
  EXPECT_EQ(d.result.missing, 2);
  EXPECT_NEAR(out[kSpeed].value, 28.86, 1e-12);
  EXPECT_EQ(out[kGear].raw, 3);
  EXPECT_EQ(out[kAccel].status, SignalStatus::kMissing);
  EXPECT_TRUE(std::isnan(out[kAccel].value));  // never a zero that looks like a measurement
  EXPECT_EQ(out[kNoRange].status, SignalStatus::kMissing);
  EXPECT_TRUE(std::isnan(out[kNoRange].value));
  // An empty frame carries nothing.
  const DecodedFrame e = codec_.decode(frame_of("100#"), out);
  EXPECT_EQ(e.result.missing, kBasicCount);
  EXPECT_EQ(e.result.valid, 0);
  // A longer frame decodes normally and says so.
  EXPECT_EQ(codec_
                .decode(frame_of("100##0"
                                 "25B5EC31800018FC00000000"),
                        out)
                .result.length,
            LengthCheck::kLong);
  EXPECT_NEAR(out[kSpeed].value, 28.86, 1e-12);
}

TEST_F(BasicCodec, LookupByIdAndUnknownIds) {
  EXPECT_EQ(codec_.find(0x100, false), message_);
  EXPECT_EQ(codec_.find(0x100, true), nullptr);  // a 29-bit 0x100 is another id
  EXPECT_EQ(codec_.find(0x101, false), nullptr);
  EXPECT_EQ(codec_.find(0x7FF, false), nullptr);
  EXPECT_EQ(codec_.find(0x800, false), nullptr);  // not an 11-bit id
  EXPECT_EQ(codec_.find("NOPE"), nullptr);
  std::vector<SignalValue> out = buffer_for(codec_);
  EXPECT_EQ(codec_.decode(frame_of("101#00"), out).message, nullptr);
  EXPECT_EQ(codec_.decode(frame_of("100#R"), out).message, nullptr);  // remote frames carry no signals
}

TEST_F(BasicCodec, BufferTooSmallDecodesNothing) {
  std::vector<SignalValue> out(kBasicCount - 1);
  const DecodeResult r = message_->decode(frame_of("100#25B5EC31800018FC"), out);
  EXPECT_EQ(r.valid, 0);
  EXPECT_EQ(r.missing, kBasicCount);
}

TEST_F(BasicCodec, EncodeRoundTripsTheHandFrame) {
  std::vector<std::optional<double>> v = none();
  v[kSpeed] = 28.86;
  v[kTemp] = -20.0;
  v[kFlag] = 1.0;
  v[kGear] = 3.0;
  v[kAccel] = -32.768;
  v[kNoRange] = -1.0;
  Frame f;
  std::array<EncodeIssue, 4> issues{};
  const EncodeResult r = message_->encode(v, f, RangePolicy::kReject, issues);
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.issue_count, 0U);
  // Bits no signal covers (byte 3 bits 1-3 and 7) stay zero.
  EXPECT_EQ(format_frame_text(f), "100#25B5EC31800018FC");
}

TEST_F(BasicCodec, SignalsNotGivenTakeTheirStartValue) {
  Frame f;
  ASSERT_TRUE(message_->encode(none(), f, RangePolicy::kReject).ok);
  // SPEED's GenSigStartValue is raw 6767 (0x1A6F, i.e. 0 km/h); every other signal raw 0.
  EXPECT_EQ(format_frame_text(f), "100#1A6F000000000000");
}

TEST_F(BasicCodec, EncodeRoundsToNearestAtFactorPointZeroOne) {
  // (28.864 + 67.67) / 0.01 = 9653.4 -> 9653;  28.866 -> 9653.6 -> 9654 (truncation would give 9653).
  std::vector<std::optional<double>> v = none();
  std::vector<SignalValue> out = buffer_for(codec_);
  Frame f;
  v[kSpeed] = 28.864;
  ASSERT_TRUE(message_->encode(v, f, RangePolicy::kReject).ok);
  message_->decode(f, out);
  EXPECT_EQ(out[kSpeed].raw, 9653);
  v[kSpeed] = 28.866;
  ASSERT_TRUE(message_->encode(v, f, RangePolicy::kReject).ok);
  message_->decode(f, out);
  EXPECT_EQ(out[kSpeed].raw, 9654);
  // Negative raw values round to the nearest integer too: -20.3 degC -> raw -20.6 -> -21.
  v[kTemp] = -20.3;
  ASSERT_TRUE(message_->encode(v, f, RangePolicy::kReject).ok);
  message_->decode(f, out);
  EXPECT_EQ(out[kTemp].raw, -21);
}

TEST_F(BasicCodec, EveryInRangeSpeedSurvivesDecodeEncode) {
  // GIVEN every raw value inside SPEED's [0|250] km/h (6767..31767) WHEN decoded and re-encoded THEN the raw
  // value comes back. Truncating instead of rounding loses a share of them, which this vector set detects.
  std::vector<std::optional<double>> v = none();
  std::vector<SignalValue> out = buffer_for(codec_);
  int mismatches = 0;
  int truncation_mismatches = 0;
  for (std::int64_t raw = 6767; raw <= 31767; ++raw) {
    const double kmh = static_cast<double>(raw) * 0.01 - 67.67;
    v[kSpeed] = kmh;
    Frame f;
    if (!message_->encode(v, f, RangePolicy::kReject).ok) {
      ++mismatches;
      continue;
    }
    message_->decode(f, out);
    if (out[kSpeed].raw != raw) ++mismatches;
    if (static_cast<std::int64_t>((kmh + 67.67) / 0.01) != raw) ++truncation_mismatches;
  }
  EXPECT_EQ(mismatches, 0);
  EXPECT_GT(truncation_mismatches, 1000);  // the bug class the test guards against is real for this signal
}

TEST_F(BasicCodec, OutOfRangeIsRejectedOrSaturatedAsTheCallerChooses) {
  std::vector<std::optional<double>> v = none();
  std::vector<SignalValue> out = buffer_for(codec_);
  std::array<EncodeIssue, 4> issues{};
  Frame f;

  // 40.0 into ACCEL [-32.768|32.767] (16-bit signed, 0.001): never wrapped to -25.536.
  v[kAccel] = 40.0;
  EncodeResult r = message_->encode(v, f, RangePolicy::kReject, issues);
  EXPECT_FALSE(r.ok);
  ASSERT_EQ(r.issue_count, 1U);
  EXPECT_EQ(issues[0].signal, kAccel);
  EXPECT_EQ(issues[0].kind, EncodeIssueKind::kOutOfRange);
  r = message_->encode(v, f, RangePolicy::kSaturate, issues);
  ASSERT_TRUE(r.ok);
  ASSERT_EQ(r.issue_count, 1U);
  EXPECT_EQ(issues[0].kind, EncodeIssueKind::kSaturated);
  message_->decode(f, out);
  EXPECT_EQ(out[kAccel].raw, 32767);
  EXPECT_DOUBLE_EQ(out[kAccel].value, 32.767);

  // The tolerance is a millionth of a step: 32.767 + 1e-10 passes, 32.7671 does not.
  v[kAccel] = 32.767 + 1e-10;
  EXPECT_TRUE(message_->encode(v, f, RangePolicy::kReject).ok);
  v[kAccel] = 32.7671;
  EXPECT_FALSE(message_->encode(v, f, RangePolicy::kReject).ok);
  v[kAccel] = std::nullopt;

  // SPEED above 250 km/h saturates to the top of the range, below 0 km/h to the bottom.
  v[kSpeed] = 250.5;
  EXPECT_FALSE(message_->encode(v, f, RangePolicy::kReject).ok);
  ASSERT_TRUE(message_->encode(v, f, RangePolicy::kSaturate).ok);
  message_->decode(f, out);
  EXPECT_EQ(out[kSpeed].raw, 31767);
  v[kSpeed] = -5.0;
  ASSERT_TRUE(message_->encode(v, f, RangePolicy::kSaturate).ok);
  message_->decode(f, out);
  EXPECT_EQ(out[kSpeed].raw, 6767);
}

TEST_F(BasicCodec, WithoutARangeTheBitFieldStillLimits) {
  // NORANGE has [0|0]: any value the 16-bit signed field holds is accepted, nothing beyond.
  std::vector<std::optional<double>> v = none();
  std::vector<SignalValue> out = buffer_for(codec_);
  Frame f;
  v[kNoRange] = 30.0;
  ASSERT_TRUE(message_->encode(v, f, RangePolicy::kReject).ok);
  message_->decode(f, out);
  EXPECT_EQ(out[kNoRange].raw, 30000);
  v[kNoRange] = 40.0;  // raw 40000 > 32767
  std::array<EncodeIssue, 2> issues{};
  const EncodeResult r = message_->encode(v, f, RangePolicy::kReject, issues);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(issues[0].kind, EncodeIssueKind::kOutOfRange);
  ASSERT_TRUE(message_->encode(v, f, RangePolicy::kSaturate).ok);
  message_->decode(f, out);
  EXPECT_EQ(out[kNoRange].raw, 32767);
  v[kNoRange] = -40.0;
  ASSERT_TRUE(message_->encode(v, f, RangePolicy::kSaturate).ok);
  message_->decode(f, out);
  EXPECT_EQ(out[kNoRange].raw, -32768);
}

TEST_F(BasicCodec, ValueTableEntriesAreExemptFromTheRange) {
  std::vector<std::optional<double>> v = none();
  std::vector<SignalValue> out = buffer_for(codec_);
  Frame f;
  v[kGear] = 7.0;  // "invalid", outside [0|5]
  ASSERT_TRUE(message_->encode(v, f, RangePolicy::kReject).ok);
  message_->decode(f, out);
  EXPECT_EQ(out[kGear].raw, 7);
  EXPECT_FALSE(message_->out_of_range(kGear, out[kGear]));
  v[kGear] = 6.0;  // unlabelled and outside
  EXPECT_FALSE(message_->encode(v, f, RangePolicy::kReject).ok);
  EXPECT_EQ(message_->raw_for_label(kGear, "N"), 2);
  EXPECT_EQ(message_->raw_for_label(kGear, "X"), std::nullopt);
  // Decoded values are range-checked the same way.
  message_->decode(frame_of("100#25B5EC61800018FC"), out);  // GEAR = bits 4..6 of 0x61 = 6
  EXPECT_EQ(out[kGear].raw, 6);
  EXPECT_TRUE(message_->out_of_range(kGear, out[kGear]));
  EXPECT_FALSE(message_->out_of_range(kSpeed, out[kSpeed]));
  EXPECT_FALSE(message_->out_of_range(kNoRange, out[kNoRange]));
}

TEST_F(BasicCodec, NonFiniteAndMiscountedValuesAreErrors) {
  std::vector<std::optional<double>> v = none();
  Frame f;
  std::array<EncodeIssue, 2> issues{};
  v[kTemp] = std::nan("");
  EncodeResult r = message_->encode(v, f, RangePolicy::kSaturate, issues);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(issues[0].kind, EncodeIssueKind::kNotFinite);
  EXPECT_EQ(issues[0].signal, kTemp);
  v[kTemp] = INFINITY;
  EXPECT_FALSE(message_->encode(v, f, RangePolicy::kSaturate).ok);
  v.pop_back();
  r = message_->encode(v, f, RangePolicy::kReject, issues);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(issues[0].kind, EncodeIssueKind::kWrongValueCount);
  // Issues beyond the span are counted.
  std::vector<std::optional<double>> all(kBasicCount, std::nan(""));
  r = message_->encode(all, f, RangePolicy::kReject, std::span(issues.data(), 1));
  EXPECT_EQ(r.issue_count, kBasicCount);
}

// ---------------------------------------------------------------------------------------------------------
// Float signals and CAN FD

const std::string kFloatFdDbc = std::string(kHeader) + R"(
BO_ 512 FLOATS: 16 ECU
 SG_ PRESSURE : 0|32@1- (1,0) [0|0] "Pa" GW
 SG_ ALT : 32|64@1- (0.5,10) [0|0] "m" GW
 SG_ TAIL : 96|8@1+ (1,0) [0|0] "" GW

BO_ 1024 FDMSG: 64 ECU
 SG_ FIRST : 0|8@1+ (1,0) [0|0] "" GW
 SG_ WIDE : 100|64@1+ (1,0) [0|0] "" GW
 SG_ LAST_MOTO : 487|16@0+ (1,0) [0|0] "" GW
 SG_ LAST_INTEL : 500|12@1+ (1,0) [0|0] "" GW

BA_DEF_ BO_ "VFrameFormat" ENUM "StandardCAN","ExtendedCAN","reserved","J1939PG","reserved","reserved","reserved","reserved","reserved","reserved","reserved","reserved","reserved","reserved","StandardCAN_FD","ExtendedCAN_FD";
BA_DEF_ BO_ "CANFD_BRS" ENUM "0","1";
BA_DEF_DEF_ "VFrameFormat" "StandardCAN";
BA_DEF_DEF_ "CANFD_BRS" "1";
BA_ "VFrameFormat" BO_ 512 14;
BA_ "VFrameFormat" BO_ 1024 14;
SIG_VALTYPE_ 512 PRESSURE : 1;
SIG_VALTYPE_ 512 ALT : 2;
)";

TEST(CodecFloat, Float32AndFloat64BitsAreReinterpretedBeforeScaling) {
  Codec codec(parse_ok(kFloatFdDbc));
  const MessageCodec* m = codec.find(0x200, false);
  ASSERT_NE(m, nullptr);
  // GIVEN 101325.0f = 0x47C5E680 (LE 80 E6 C5 47) and 123.25 = 0x405ED00000000000 (LE 00 .. D0 5E 40),
  // ALT = 123.25 * 0.5 + 10 = 71.625 m
  std::vector<SignalValue> out = buffer_for(codec);
  const DecodeResult r = m->decode(frame_of("200##0"
                                            "80E6C547"
                                            "0000000000D05E40"
                                            "63"),
                                   out);
  EXPECT_EQ(r.valid, 3);
  EXPECT_EQ(out[0].value, 101325.0);
  EXPECT_EQ(out[0].raw, 0x47C5E680);
  EXPECT_EQ(out[1].value, 71.625);
  EXPECT_EQ(static_cast<std::uint64_t>(out[1].raw), 0x405ED00000000000U);
  EXPECT_EQ(out[2].raw, 0x63);
  // Encode puts the IEEE bits back (no rounding to integers), as an FD frame of the DBC's length.
  std::vector<std::optional<double>> v(3);
  v[0] = 101325.0;
  v[1] = 71.625;
  v[2] = 0x63;
  Frame f;
  ASSERT_TRUE(m->encode(v, f, RangePolicy::kReject).ok);
  EXPECT_EQ(format_frame_text(f),
            "200##1"
            "80E6C547"
            "0000000000D05E40"
            "63000000");  // BRS: CANFD_BRS default
  // A float32 beyond the largest float is out of its field.
  v[0] = 1e39;
  EXPECT_FALSE(m->encode(v, f, RangePolicy::kReject).ok);
}

TEST(CodecFd, SixtyFourByteFramesAndFieldsAtTheirEnd) {
  Codec codec(parse_ok(kFloatFdDbc));
  const MessageCodec* m = codec.find("FDMSG");
  ASSERT_NE(m, nullptr);
  EXPECT_TRUE(m->is_fd());
  std::vector<std::optional<double>> v(4);
  v[0] = 0xA5;
  v[1] = static_cast<double>(0x123456789ABCD000ULL);  // a double-exact 64-bit value, bits 100..163
  v[2] = 0xBEEF;                                      // bytes 60-61, Motorola
  v[3] = 0x3CA;                                       // high nibble of byte 62 and byte 63
  Frame f;
  ASSERT_TRUE(m->encode(v, f, RangePolicy::kReject).ok);
  EXPECT_EQ(f.kind, FrameKind::kFd);
  EXPECT_EQ(f.len, 64);
  EXPECT_EQ(f.data[0], 0xA5);
  EXPECT_EQ(f.data[60], 0xBE);
  EXPECT_EQ(f.data[61], 0xEF);
  EXPECT_EQ(f.data[62], 0xA0);
  EXPECT_EQ(f.data[63], 0x3C);
  // WIDE starts at bit 4 of byte 12: byte 12's high nibble holds its lowest four bits (0).
  EXPECT_EQ(f.data[12], 0x00);
  EXPECT_EQ(f.data[13], 0x00);  // bits 4..11 of 0x...D000
  EXPECT_EQ(f.data[14], 0xCD);
  EXPECT_EQ(f.data[20], 0x01);  // bits 60..63 of the value (1), in byte 20's low nibble
  std::vector<SignalValue> out = buffer_for(codec);
  ASSERT_EQ(m->decode(f, out).valid, 4);
  EXPECT_EQ(static_cast<std::uint64_t>(out[1].raw), 0x123456789ABCD000ULL);
  EXPECT_EQ(out[2].raw, 0xBEEF);
  EXPECT_EQ(out[3].raw, 0x3CA);
  // A 48-byte FD frame of the same message lacks the last two signals' bytes, not WIDE's.
  Frame shorter = f;
  shorter.len = 48;
  const DecodeResult r = m->decode(shorter, out);
  EXPECT_EQ(r.length, LengthCheck::kShort);
  EXPECT_EQ(r.valid, 2);
  EXPECT_EQ(out[2].status, SignalStatus::kMissing);
  EXPECT_EQ(out[3].status, SignalStatus::kMissing);
}

// ---------------------------------------------------------------------------------------------------------
// Multiplexing

const std::string kMuxDbc = std::string(kHeader) + R"(
BO_ 768 MUXED: 8 ECU
 SG_ MUX M : 0|8@1+ (1,0) [0|0] "" GW
 SG_ COMMON : 8|8@1+ (1,0) [0|0] "" GW
 SG_ A0 m0 : 16|16@1+ (1,0) [0|0] "" GW
 SG_ A1 m1 : 16|16@1+ (0.1,0) [0|0] "" GW
 SG_ B1 m1 : 32|8@1+ (1,0) [0|0] "" GW

BO_ 769 EXTMUX: 8 ECU
 SG_ S1 M : 0|4@1+ (1,0) [0|0] "" GW
 SG_ S2 m1M : 4|4@1+ (1,0) [0|0] "" GW
 SG_ X m2 : 8|8@1+ (1,0) [0|0] "" GW
 SG_ Y m0 : 8|8@1+ (1,0) [0|0] "" GW
 SG_ Z m4 : 16|8@1+ (1,0) [0|0] "" GW

SG_MUL_VAL_ 769 S2 S1 1-1;
SG_MUL_VAL_ 769 X S2 2-3;
SG_MUL_VAL_ 769 Y S1 0-0, 5-7;
SG_MUL_VAL_ 769 Z S2 4-5;
)";

enum Muxed : std::size_t { kMux, kCommon, kA0, kA1, kB1 };
enum ExtMux : std::size_t { kS1, kS2, kX, kY, kZ };

TEST(CodecMux, SimpleMultiplexingDecodesOnlyTheSelectedSignals) {
  Codec codec(parse_ok(kMuxDbc));
  const MessageCodec* m = codec.find("MUXED");
  ASSERT_NE(m, nullptr);
  std::vector<SignalValue> out = buffer_for(codec);
  // MUX = 1: COMMON = 5, A1 = 0x1234 * 0.1 = 466.0, B1 = 7; A0 (same bits) is not decoded.
  DecodeResult r = m->decode(frame_of("300#0105341207000000"), out);
  EXPECT_EQ(r.valid, 4);
  EXPECT_EQ(r.inactive, 1);
  EXPECT_EQ(out[kMux].raw, 1);
  EXPECT_EQ(out[kCommon].raw, 5);
  EXPECT_EQ(out[kA0].status, SignalStatus::kInactive);
  EXPECT_TRUE(std::isnan(out[kA0].value));
  EXPECT_NEAR(out[kA1].value, 466.0, 1e-9);
  EXPECT_EQ(out[kB1].raw, 7);
  // MUX = 0: A0 = 0x1234.
  r = m->decode(frame_of("300#0005341207000000"), out);
  EXPECT_EQ(out[kA0].raw, 0x1234);
  EXPECT_EQ(out[kA1].status, SignalStatus::kInactive);
  EXPECT_EQ(out[kB1].status, SignalStatus::kInactive);
  // MUX = 9 selects nothing.
  r = m->decode(frame_of("300#0905341207000000"), out);
  EXPECT_EQ(r.valid, 2);
  EXPECT_EQ(r.inactive, 3);
  // No switch in the frame: its signals are missing, not inactive.
  r = m->decode(frame_of("300#"), out);
  EXPECT_EQ(r.missing, 5);
  EXPECT_EQ(out[kA1].status, SignalStatus::kMissing);
}

TEST(CodecMux, ExtendedMultiplexingWithRangesAndANestedSwitch) {
  Codec codec(parse_ok(kMuxDbc));
  const MessageCodec* m = codec.find("EXTMUX");
  ASSERT_NE(m, nullptr);
  // GIVEN the model resolved S2 as nested under S1 (1-1) and X under S2 (2-3)
  const std::vector<Signal>& sig = m->message().signals();
  ASSERT_TRUE(sig[kS2].is_multiplexer);
  ASSERT_TRUE(sig[kS2].multiplexed_by.has_value());
  ASSERT_EQ(sig[kX].multiplexed_by->switch_index, kS2);
  std::vector<SignalValue> out = buffer_for(codec);
  // byte 0 = 0x21: S1 = 1, S2 = 2 -> S2 and X present; Y (S1 in 0, 5-7) and Z (S2 in 4-5) not.
  m->decode(frame_of("301#2199AA"), out);
  EXPECT_EQ(out[kS2].raw, 2);
  EXPECT_EQ(out[kX].raw, 0x99);
  EXPECT_EQ(out[kY].status, SignalStatus::kInactive);
  EXPECT_EQ(out[kZ].status, SignalStatus::kInactive);
  // 0x41: S2 = 4 -> Z present.
  m->decode(frame_of("301#4199AA"), out);
  EXPECT_EQ(out[kZ].raw, 0xAA);
  EXPECT_EQ(out[kX].status, SignalStatus::kInactive);
  // 0x06: S1 = 6 -> Y present (range 5-7); S2 absent, so X and Z, nested under it, are too.
  const DecodeResult r = m->decode(frame_of("301#0699AA"), out);
  EXPECT_EQ(out[kY].raw, 0x99);
  EXPECT_EQ(out[kS2].status, SignalStatus::kInactive);
  EXPECT_EQ(out[kX].status, SignalStatus::kInactive);
  EXPECT_EQ(out[kZ].status, SignalStatus::kInactive);
  EXPECT_EQ(r.valid, 2);
  EXPECT_EQ(r.inactive, 3);
}

TEST(CodecMux, EncodeSetsTheSwitchesTheGivenSignalsNeed) {
  Codec codec(parse_ok(kMuxDbc));
  const MessageCodec* muxed = codec.find("MUXED");
  const MessageCodec* ext = codec.find("EXTMUX");
  Frame f;
  std::array<EncodeIssue, 4> issues{};

  std::vector<std::optional<double>> v(5);
  v[kA1] = 466.0;
  v[kB1] = 7;
  ASSERT_TRUE(muxed->encode(v, f, RangePolicy::kReject).ok);
  EXPECT_EQ(format_frame_text(f), "300#0100341207000000");
  // Signals of two switch values cannot share a frame.
  v[kA0] = 1;
  EncodeResult r = muxed->encode(v, f, RangePolicy::kReject, issues);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(issues[0].kind, EncodeIssueKind::kSwitchConflict);
  EXPECT_EQ(issues[0].signal, kMux);
  // A switch given explicitly wins, and a signal it does not select is an error.
  v[kA0] = std::nullopt;
  v[kMux] = 0;
  r = muxed->encode(v, f, RangePolicy::kReject, issues);
  EXPECT_FALSE(r.ok);
  ASSERT_EQ(r.issue_count, 2U);
  EXPECT_EQ(issues[0].kind, EncodeIssueKind::kInactive);

  // Nested: X needs S2 in 2-3 (smallest: 2), S2 needs S1 = 1.
  std::vector<std::optional<double>> e(5);
  e[kX] = 0x99;
  ASSERT_TRUE(ext->encode(e, f, RangePolicy::kReject).ok);
  EXPECT_EQ(format_frame_text(f), "301#2199000000000000");
  // Y alone: S1 = 0 (the smallest of 0, 5-7); S2 is not selected and not written.
  e[kX] = std::nullopt;
  e[kY] = 0x42;
  ASSERT_TRUE(ext->encode(e, f, RangePolicy::kReject).ok);
  EXPECT_EQ(format_frame_text(f), "301#0042000000000000");
  e[kS1] = 6;
  ASSERT_TRUE(ext->encode(e, f, RangePolicy::kReject).ok);
  EXPECT_EQ(format_frame_text(f), "301#0642000000000000");
  // X (S2 in 2-3) and Z (S2 in 4-5) exclude each other.
  std::vector<std::optional<double>> c(5);
  c[kX] = 1;
  c[kZ] = 2;
  r = ext->encode(c, f, RangePolicy::kReject, issues);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(issues[0].kind, EncodeIssueKind::kSwitchConflict);
  EXPECT_EQ(issues[0].signal, kS2);
  // Every encoded frame decodes back to the values given.
  std::vector<SignalValue> out = buffer_for(codec);
  e = std::vector<std::optional<double>>(5);
  e[kZ] = 0x77;
  ASSERT_TRUE(ext->encode(e, f, RangePolicy::kReject).ok);
  ext->decode(f, out);
  EXPECT_EQ(out[kS1].raw, 1);
  EXPECT_EQ(out[kS2].raw, 4);
  EXPECT_EQ(out[kZ].raw, 0x77);
}

// ---------------------------------------------------------------------------------------------------------
// Extended ids and J1939

const std::string kJ1939Dbc = std::string(kHeader) + R"(
BO_ 2364540158 EEC1: 8 ECU
 SG_ EngineSpeed : 24|16@1+ (0.125,0) [0|8031.875] "rpm" GW

BO_ 2348810243 TSC1: 8 ECU
 SG_ RequestedSpeed : 8|16@1+ (0.125,0) [0|8031.875] "rpm" GW

BO_ 2566848512 PLAIN29: 8 ECU
 SG_ Value : 0|8@1+ (1,0) [0|0] "" GW

BA_DEF_ BO_ "VFrameFormat" ENUM "StandardCAN","ExtendedCAN","reserved","J1939PG";
BA_DEF_DEF_ "VFrameFormat" "J1939PG";
BA_ "VFrameFormat" BO_ 2566848512 1;
)";

TEST(CodecJ1939, PgnLookupIgnoresPriorityAndSourceAndPdu1Destination) {
  Codec codec(parse_ok(kJ1939Dbc));
  const MessageCodec* eec1 = codec.find("EEC1");  // id 0x0CF004FE: priority 3, PGN 0xF004 (PDU2), SA 0xFE
  ASSERT_NE(eec1, nullptr);
  EXPECT_TRUE(eec1->is_j1939());
  EXPECT_EQ(eec1->message().id(), 0x0CF004FEU);
  EXPECT_EQ(codec.find(0x0CF004FE, true), eec1);     // exact
  EXPECT_EQ(codec.find(0x18F00417, true), eec1);     // priority 6, source 0x17
  EXPECT_EQ(codec.find(0x0CF00500, true), nullptr);  // PGN 0xF005
  EXPECT_EQ(codec.find(0x0DF00400, true), nullptr);  // data page set: PGN 0x1F004

  // TSC1 (PGN 0, PDU1): the destination address in bits 8-15 is not part of the PGN.
  const MessageCodec* tsc1 = codec.find("TSC1");
  ASSERT_NE(tsc1, nullptr);
  EXPECT_EQ(codec.find(0x0C00FF21, true), tsc1);
  EXPECT_EQ(codec.find(0x0C000003, true), tsc1);

  // PLAIN29 is marked ExtendedCAN: exact id only.
  const MessageCodec* plain = codec.find("PLAIN29");
  ASSERT_NE(plain, nullptr);
  EXPECT_FALSE(plain->is_j1939());
  EXPECT_EQ(codec.find(0x18FF0000, true), plain);
  EXPECT_EQ(codec.find(0x18FF0001, true), nullptr);

  // Decode through the PGN match: EngineSpeed = 0x1A40 * 0.125 = 840 rpm.
  std::vector<SignalValue> out = buffer_for(codec);
  const DecodedFrame d = codec.decode(frame_of("18F00417#000000401A000000"), out);
  ASSERT_EQ(d.message, eec1);
  EXPECT_DOUBLE_EQ(out[0].value, 840.0);
  // Encode uses the DBC's id.
  std::vector<std::optional<double>> v{840.0};
  Frame f;
  ASSERT_TRUE(eec1->encode(v, f, RangePolicy::kReject).ok);
  EXPECT_EQ(format_frame_text(f), "0CF004FE#000000401A000000");
}

TEST(CodecJ1939, TheCallerChoosesWhenTheDbcDoesNotSay) {
  const std::string plain = std::string(kHeader) + R"(
BO_ 2566848512 PLAIN29: 8 ECU
 SG_ Value : 0|8@1+ (1,0) [0|0] "" GW
)";
  const std::shared_ptr<const Database> db = parse_ok(plain);
  EXPECT_EQ(Codec(db).find(0x18FF0017, true), nullptr);
  const Codec all(db, {J1939Lookup::kAllExtended});
  EXPECT_NE(all.find(0x18FF0017, true), nullptr);
  EXPECT_NE(all.find(0x1CFF0000, true), nullptr);  // another priority
  EXPECT_EQ(all.find(0x18FE0000, true), nullptr);
  // And kOff overrides the DBC's J1939PG marking.
  const Codec off(parse_ok(kJ1939Dbc), {J1939Lookup::kOff});
  EXPECT_EQ(off.find(0x18F00417, true), nullptr);
  EXPECT_NE(off.find(0x0CF004FE, true), nullptr);
}

TEST(CodecJ1939, ProtocolTypeMarksTheWholeNetwork) {
  const std::string text = std::string(kHeader) + R"(
BO_ 2566848512 PLAIN29: 8 ECU
 SG_ Value : 0|8@1+ (1,0) [0|0] "" GW

BA_DEF_ "ProtocolType" STRING ;
BA_DEF_DEF_ "ProtocolType" "";
BA_ "ProtocolType" "J1939";
)";
  const Codec codec(parse_ok(text));
  EXPECT_NE(codec.find(0x18FF0017, true), nullptr);
  EXPECT_EQ(j1939_pgn(0x18FF0017), 0xFF00U);
  EXPECT_EQ(j1939_pgn(0x0C00FF21), 0x0000U);
  EXPECT_EQ(j1939_pgn(0x18EAFF00), 0xEA00U);  // request PGN 59904, PDU1
  EXPECT_EQ(j1939_pgn(0x03FFFFFF), 0x3FFFFU);
}

TEST(CodecLookup, ManyExtendedIdsAllFoundAndNoFalseHits) {
  // GIVEN 500 29-bit messages with scattered ids (a hash collision workout)
  std::string text(kHeader);
  std::vector<std::uint32_t> ids;
  std::mt19937 rng(77);
  std::cout << "[ seed     ] CodecLookup.ManyExtendedIdsAllFoundAndNoFalseHits seed = 77\n";
  for (int i = 0; i < 500; ++i) {
    std::uint32_t id = 0;
    do {
      id = rng() & kExtendedIdMask;
    } while (std::find(ids.begin(), ids.end(), id) != ids.end());
    ids.push_back(id);
    text += "BO_ " + std::to_string(id | kDbcExtendedIdFlag) + " M" + std::to_string(i) + ": 8 ECU\n";
  }
  const Codec codec(parse_ok(text));
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const MessageCodec* m = codec.find(ids[i], true);
    ASSERT_NE(m, nullptr);
    EXPECT_EQ(m->message().name(), "M" + std::to_string(i));
    EXPECT_EQ(codec.find(ids[i] & kStandardIdMask, false), nullptr);
  }
  int false_hits = 0;
  for (int i = 0; i < 20000; ++i) {
    const std::uint32_t id = rng() & kExtendedIdMask;
    const MessageCodec* m = codec.find(id, true);
    if (m != nullptr && m->message().id() != id) ++false_hits;
  }
  EXPECT_EQ(false_hits, 0);
}

// ---------------------------------------------------------------------------------------------------------
// Differential: random messages written as DBC text, decoded against the bit-by-bit reference.

TEST(CodecDifferential, RandomSignalsMatchTheReference) {
  constexpr std::uint32_t kSeed = 20240611;
  std::cout << "[ seed     ] CodecDifferential.RandomSignalsMatchTheReference seed = " << kSeed << '\n';
  std::mt19937_64 rng(kSeed);
  const auto uniform = [&](std::uint64_t lo, std::uint64_t hi) {
    return std::uniform_int_distribution<std::uint64_t>(lo, hi)(rng);
  };
  constexpr std::array<std::size_t, 12> kLengths{1, 2, 3, 5, 7, 8, 12, 16, 20, 32, 48, 64};
  constexpr std::array<double, 6> kFactors{1.0, 0.5, 0.01, 0.125, 3.0, -0.25};
  struct Expected {
    BitLayout layout;
    double factor;
    double offset;
  };
  std::string text(kHeader);
  std::vector<std::vector<Expected>> expected;
  std::vector<std::size_t> lengths;
  for (int m = 0; m < 60; ++m) {
    const std::size_t len = kLengths[uniform(0, kLengths.size() - 1)];
    lengths.push_back(len);
    text += "BO_ " + std::to_string(0x100 + m) + " MSG" + std::to_string(m) + ": " + std::to_string(len) +
            " ECU\n";
    std::vector<Expected> signals;
    for (int s = 0; s < 6; ++s) {
      const auto length = static_cast<std::uint32_t>(uniform(1, std::min<std::uint64_t>(64, 8 * len)));
      const bool intel = uniform(0, 1) == 0;
      const std::uint64_t first = uniform(0, 8 * len - length);
      const auto start = static_cast<std::uint32_t>(intel ? first : 8 * (first / 8) + 7 - first % 8);
      const Expected e{{start, length, intel ? BitOrder::kIntel : BitOrder::kMotorola, uniform(0, 1) == 1},
                       kFactors[uniform(0, kFactors.size() - 1)],
                       static_cast<double>(uniform(0, 200)) - 100.0};
      signals.push_back(e);
      std::ostringstream line;
      line.precision(17);
      line << " SG_ S" << s << " : " << start << '|' << length << '@' << (intel ? '1' : '0')
           << (e.layout.is_signed ? '-' : '+') << " (" << e.factor << ',' << e.offset << ") [0|0] \"\" GW\n";
      text += line.str();
    }
    expected.push_back(signals);
  }
  const Codec codec(parse_ok(text));
  std::vector<SignalValue> out = buffer_for(codec);
  int decoded = 0;
  for (int i = 0; i < 20000; ++i) {
    const std::size_t m = uniform(0, expected.size() - 1);
    Frame f;
    f.id = static_cast<std::uint32_t>(0x100 + m);
    f.len = static_cast<std::uint8_t>(lengths[m]);
    f.kind = f.len > 8 ? FrameKind::kFd : FrameKind::kClassic;
    for (auto& b : f.data)
      b = static_cast<std::uint8_t>(rng());
    const DecodedFrame d = codec.decode(f, out);
    ASSERT_NE(d.message, nullptr);
    ASSERT_EQ(d.result.valid, expected[m].size());
    for (std::size_t s = 0; s < expected[m].size(); ++s) {
      const Expected& e = expected[m][s];
      const std::int64_t raw = *reference::extract_signed(e.layout, f.payload());
      SCOPED_TRACE(testing::Message() << "message " << m << " signal " << s);
      ASSERT_EQ(out[s].raw, raw);
      const double raw_value = e.layout.is_signed ? static_cast<double>(raw)
                                                  : static_cast<double>(static_cast<std::uint64_t>(raw));
      ASSERT_EQ(out[s].value, raw_value * e.factor + e.offset);
      ++decoded;
    }
  }
  EXPECT_EQ(decoded, 20000 * 6);
}

// Encode -> decode returns every raw value a field holds, for random single-signal messages (up to 32 bits,
// so that raw * factor + offset stays exact enough in a double for rounding to recover the integer).
TEST(CodecDifferential, RandomRawValuesRoundTripThroughPhysical) {
  constexpr std::uint32_t kSeed = 4242;
  std::cout << "[ seed     ] CodecDifferential.RandomRawValuesRoundTripThroughPhysical seed = " << kSeed
            << '\n';
  std::mt19937_64 rng(kSeed);
  const auto uniform = [&](std::uint64_t lo, std::uint64_t hi) {
    return std::uniform_int_distribution<std::uint64_t>(lo, hi)(rng);
  };
  constexpr std::array<double, 7> kFactors{1.0, 0.1, 0.01, 0.001, 0.125, 0.03125, -0.5};
  std::string text(kHeader);
  std::vector<BitLayout> layouts;
  for (int m = 0; m < 100; ++m) {
    const std::size_t len = uniform(4, 8);
    const auto length = static_cast<std::uint32_t>(uniform(1, 32));
    const bool intel = uniform(0, 1) == 0;
    const std::uint64_t first = uniform(0, 8 * len - length);
    const auto start = static_cast<std::uint32_t>(intel ? first : 8 * (first / 8) + 7 - first % 8);
    layouts.push_back({start, length, intel ? BitOrder::kIntel : BitOrder::kMotorola, uniform(0, 1) == 1});
    std::ostringstream line;
    line.precision(17);
    line << "BO_ " << 0x200 + m << " RT" << m << ": " << len << " ECU\n SG_ S : " << start << '|' << length
         << '@' << (intel ? '1' : '0') << (layouts.back().is_signed ? '-' : '+') << " ("
         << kFactors[uniform(0, kFactors.size() - 1)] << ',' << static_cast<double>(uniform(0, 2000)) - 1000.0
         << ") [0|0] \"\" GW\n";
    text += line.str();
  }
  const Codec codec(parse_ok(text));
  std::vector<SignalValue> out = buffer_for(codec);
  std::vector<std::optional<double>> value(1);
  int round_trips = 0;
  for (int i = 0; i < 50000; ++i) {
    const std::size_t m = uniform(0, layouts.size() - 1);
    const MessageCodec* message = codec.find(static_cast<std::uint32_t>(0x200 + m), false);
    ASSERT_NE(message, nullptr);
    const Signal& sig = message->message().signals()[0];
    const std::uint64_t field = uniform(0, low_bits_mask(sig.length));
    const std::int64_t raw =
        sig.is_signed ? sign_extend(field, sig.length) : static_cast<std::int64_t>(field);
    value[0] = static_cast<double>(raw) * sig.factor + sig.offset;
    Frame f;
    ASSERT_TRUE(message->encode(value, f, RangePolicy::kReject).ok) << "message " << m << " raw " << raw;
    ASSERT_EQ(reference::extract(layouts[m], f.payload()), field) << "message " << m;
    message->decode(f, out);
    ASSERT_EQ(out[0].raw, raw) << "message " << m;
    ++round_trips;
  }
  EXPECT_EQ(round_trips, 50000);
}

// ---------------------------------------------------------------------------------------------------------
// Golden: the real RAV4 log against comma's own decoding of WHEEL_SPEEDS.

TEST(CodecGolden, Rav4WheelSpeedsMatchCommasDecoding) {
  const std::string dir = std::string(NAVGW_TESTDATA) + "/comma2k19_rav4/";
  DbcParseResult dbc = load_dbc(dir + "toyota_rav4_2017.dbc");
  ASSERT_TRUE(dbc.ok());
  const Codec codec(dbc.database);
  const MessageCodec* wheels = codec.find(0xAA, false);
  ASSERT_NE(wheels, nullptr);
  ASSERT_EQ(wheels->message().name(), "WHEEL_SPEEDS");
  const Message& msg = wheels->message();
  const std::array<std::size_t, 4> index{
      *msg.signal_index("WHEEL_SPEED_FL"), *msg.signal_index("WHEEL_SPEED_FR"),
      *msg.signal_index("WHEEL_SPEED_RL"), *msg.signal_index("WHEEL_SPEED_RR")};

  std::ifstream csv(dir + "wheel_speeds.csv");
  ASSERT_TRUE(csv.good());
  std::string line;
  std::getline(csv, line);
  ASSERT_EQ(line, "t,fl_mps,fr_mps,rl_mps,rr_mps");
  std::vector<std::array<double, 4>> truth;
  while (std::getline(csv, line)) {
    std::istringstream row(line);
    std::array<double, 5> cols{};
    char comma = 0;
    row >> cols[0] >> comma >> cols[1] >> comma >> cols[2] >> comma >> cols[3] >> comma >> cols[4];
    ASSERT_FALSE(row.fail()) << line;
    truth.push_back({cols[1], cols[2], cols[3], cols[4]});
  }

  std::ifstream log(dir + "can.log");
  ASSERT_TRUE(log.good());
  CandumpReader reader(log);
  CandumpRecord rec;
  std::vector<SignalValue> out = buffer_for(codec);
  std::size_t row = 0;
  double worst_mps = 0.0;
  for (ReadResult r = reader.next(rec); r != ReadResult::kEnd; r = reader.next(rec)) {
    ASSERT_EQ(r, ReadResult::kRecord) << "line " << reader.last_error().line;
    if (rec.iface != "can0") continue;
    const DecodedFrame d = codec.decode(rec.frame, out);
    if (d.message != wheels) continue;
    ASSERT_EQ(d.result.valid, 4U);
    ASSERT_LT(row, truth.size());
    for (std::size_t k = 0; k < 4; ++k) {
      const double mps = out[index[k]].value / 3.6;
      worst_mps = std::max(worst_mps, std::abs(mps - truth[row][k]));
      ASSERT_NEAR(mps, truth[row][k], 1e-9) << "row " << row + 1 << " wheel " << k;
    }
    ++row;
  }
  EXPECT_EQ(row, truth.size());
  EXPECT_EQ(row, 4974U);
  std::cout << "[ golden   ] " << row << " WHEEL_SPEEDS rows, worst difference " << worst_mps << " m/s\n";
}

}  // namespace
}  // namespace navgw::can
