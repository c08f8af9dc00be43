#include "navgw/can/frame_text.hpp"

#include <gtest/gtest.h>

namespace navgw::can {
namespace {

Frame parse_ok(std::string_view text) {
  Frame f;
  const FrameTextResult r = parse_frame_text(text, f);
  EXPECT_TRUE(r.ok()) << text << ": " << describe(r.error) << " at column " << r.column;
  return f;
}

TEST(FrameText, ClassicStandardFrame) {
  const Frame f = parse_ok("123#DEADBEEF");
  EXPECT_EQ(f.id, 0x123U);
  EXPECT_FALSE(f.extended);
  EXPECT_EQ(f.kind, FrameKind::kClassic);
  ASSERT_EQ(f.len, 4);
  EXPECT_EQ(f.data[0], 0xDE);
  EXPECT_EQ(f.data[3], 0xEF);
  EXPECT_EQ(format_frame_text(f), "123#DEADBEEF");
}

TEST(FrameText, ExtendedIdUsesEightDigits) {
  const Frame f = parse_ok("18FEF100#0102");
  EXPECT_TRUE(f.extended);
  EXPECT_EQ(f.id, 0x18FEF100U);
  EXPECT_EQ(format_frame_text(f), "18FEF100#0102");
  // A small 29-bit id keeps its eight digits, so it stays extended through a round trip.
  EXPECT_EQ(format_frame_text(parse_ok("00000123#")), "00000123#");
}

TEST(FrameText, DotSeparatorsAndLowerCase) {
  const Frame f = parse_ok("7ff#de.ad.be.ef");
  EXPECT_EQ(f.id, 0x7FFU);
  EXPECT_EQ(f.len, 4);
  EXPECT_EQ(format_frame_text(f), "7FF#DEADBEEF");
}

TEST(FrameText, RemoteRequestWithAndWithoutLength) {
  Frame f = parse_ok("123#R");
  EXPECT_EQ(f.kind, FrameKind::kRemote);
  EXPECT_EQ(f.len, 0);
  f = parse_ok("123#R4");
  EXPECT_EQ(f.len, 4);
  EXPECT_EQ(format_frame_text(f), "123#R4");
}

TEST(FrameText, FdFrameFlagsAndPaddingToValidLength) {
  const Frame f = parse_ok("123##1112233445566778899");  // 9 bytes, BRS
  EXPECT_EQ(f.kind, FrameKind::kFd);
  EXPECT_TRUE(f.brs);
  EXPECT_FALSE(f.esi);
  EXPECT_EQ(f.len, 12);  // padded as the kernel requires
  EXPECT_EQ(f.data[8], 0x99);
  EXPECT_EQ(f.data[11], 0x00);
  EXPECT_EQ(format_frame_text(f), "123##1112233445566778899000000");
}

TEST(FrameText, ErrorFrame) {
  const Frame f = parse_ok("20000004#0004000000000000");
  EXPECT_EQ(f.kind, FrameKind::kError);
  EXPECT_EQ(f.id, 0x4U);
  EXPECT_EQ(f.len, 8);
  EXPECT_EQ(format_frame_text(f), "20000004#0004000000000000");
}

TEST(FrameText, RejectsMalformedTextWithColumn) {
  Frame f;
  EXPECT_EQ(parse_frame_text("12#00", f).error, FrameTextError::kBadId);
  EXPECT_EQ(parse_frame_text("123", f).error, FrameTextError::kMissingHash);
  FrameTextResult r = parse_frame_text("123#0G", f);
  EXPECT_EQ(r.error, FrameTextError::kBadData);
  EXPECT_EQ(r.column, 5U);
  EXPECT_EQ(parse_frame_text("123#012", f).error, FrameTextError::kBadData);
  EXPECT_EQ(parse_frame_text("123#000000000000000000", f).error, FrameTextError::kTooLong);
  EXPECT_EQ(parse_frame_text("123##", f).error, FrameTextError::kBadFdFlags);
  EXPECT_EQ(parse_frame_text("123#R9", f).error, FrameTextError::kBadRemoteLength);
  EXPECT_EQ(parse_frame_text("", f).error, FrameTextError::kBadId);
}

TEST(FrameText, FdLengthTable) {
  EXPECT_TRUE(is_valid_fd_length(8));
  EXPECT_FALSE(is_valid_fd_length(9));
  EXPECT_TRUE(is_valid_fd_length(48));
  EXPECT_EQ(fd_length_for(13), 16U);
  EXPECT_EQ(fd_length_for(33), 48U);
  EXPECT_EQ(fd_length_for(64), 64U);
}

}  // namespace
}  // namespace navgw::can
