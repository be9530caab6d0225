// SPDX-License-Identifier: BSD-3-Clause
// TiltCanCodec: frame layouts of TILT_UNIT.md, round trips, bad frames; candump lines good and bad.
#include <roomscan/io/tilt_can_codec.h>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

using namespace roomscan;

namespace {

constexpr double kPi = 3.14159265358979323846;

CanFrame
frameOf(std::uint32_t id, std::initializer_list<std::uint8_t> bytes)
{
  CanFrame f;
  f.id = id;
  f.dlc = static_cast<std::uint8_t>(bytes.size());
  std::size_t i = 0;
  for (std::uint8_t b : bytes)
    f.data[i++] = b;
  return f;
}

} // namespace

TEST(TiltCanCodec, AngleTagLayoutIsLittleEndianAtTheDocumentedOffsets)
{
  TiltCanCodec codec;
  AngleTag tag;
  tag.telegram_index = 0xAB;
  tag.increasing = true;
  tag.moving = true;
  tag.encoder_fault = false;
  tag.encoder_ticks = -2; // FFFFFFFEh
  tag.dsp_clock = 0x1234;
  const CanFrame f = codec.encode(tag);
  EXPECT_EQ(f, frameOf(0x301, {0xAB, 0x03, 0xFE, 0xFF, 0xFF, 0xFF, 0x34, 0x12}));
  TiltCanMessage m;
  ASSERT_EQ(codec.decode(f, m), TiltCanError::None);
  ASSERT_TRUE(std::holds_alternative<AngleTag>(m));
  EXPECT_EQ(std::get<AngleTag>(m), tag);
  tag.encoder_fault = true;
  tag.increasing = false;
  EXPECT_EQ(codec.encode(tag).data[1], 0x82);
}

TEST(TiltCanCodec, TurnAndStatusLayouts)
{
  TiltCanCodec codec;
  TurnEvent turn{0x07, true, 1000, 0xFFFF};
  EXPECT_EQ(codec.encode(turn), frameOf(0x302, {0x07, 0x01, 0xE8, 0x03, 0x00, 0x00, 0xFF, 0xFF}));
  TiltStatus status{TiltState::Sweeping, -1500}; // -15 deg/s = FA24h
  EXPECT_EQ(codec.encode(status), frameOf(0x303, {0x01, 0x00, 0x24, 0xFA}));
  TiltCanMessage m;
  ASSERT_EQ(codec.decode(codec.encode(turn), m), TiltCanError::None);
  EXPECT_EQ(std::get<TurnEvent>(m), turn);
  ASSERT_EQ(codec.decode(codec.encode(status), m), TiltCanError::None);
  EXPECT_EQ(std::get<TiltStatus>(m), status);
  EXPECT_NEAR(std::get<TiltStatus>(m).radiansPerSecond(), -15.0 * kPi / 180.0, 1e-12);
}

TEST(TiltCanCodec, RandomRoundTripsWithAConfiguredBase)
{
  TiltCanCodec::Params params;
  params.base_id = 0x120;
  TiltCanCodec codec(params);
  EXPECT_EQ(codec.angleTagId(), 0x121u);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> u8(0, 255);
  std::uniform_int_distribution<std::int32_t> i32(std::numeric_limits<std::int32_t>::min(),
                                                  std::numeric_limits<std::int32_t>::max());
  for (int k = 0; k < 2000; ++k) {
    TiltCanMessage original;
    switch (k % 3) {
      case 0:
        original = AngleTag{static_cast<std::uint8_t>(u8(rng)),
                            u8(rng) % 2 == 0,
                            u8(rng) % 2 == 0,
                            u8(rng) % 2 == 0,
                            i32(rng),
                            static_cast<std::uint16_t>(u8(rng) * 256 + u8(rng))};
        break;
      case 1:
        original = TurnEvent{static_cast<std::uint8_t>(u8(rng)), u8(rng) % 2 == 0, i32(rng),
                             static_cast<std::uint16_t>(u8(rng) * 256 + u8(rng))};
        break;
      default:
        original = TiltStatus{static_cast<TiltState>(u8(rng) % 3), static_cast<std::int16_t>(u8(rng) * 256 + u8(rng))};
    }
    const CanFrame f = codec.encode(original);
    EXPECT_EQ(f.id, 0x121u + static_cast<std::uint32_t>(k % 3));
    TiltCanMessage back;
    ASSERT_EQ(codec.decode(f, back), TiltCanError::None);
    EXPECT_EQ(back, original);
  }
}

TEST(TiltCanCodec, BadFramesGiveAnErrorNotAnException)
{
  TiltCanCodec codec;
  TiltCanMessage m;
  EXPECT_EQ(codec.decode(frameOf(0x301, {1, 2, 3}), m), TiltCanError::WrongDlc);
  EXPECT_EQ(codec.decode(frameOf(0x302, {1, 0, 0, 0, 0, 0, 0}), m), TiltCanError::WrongDlc);
  EXPECT_EQ(codec.decode(frameOf(0x303, {1, 0, 0, 0, 0, 0, 0, 0}), m), TiltCanError::WrongDlc);
  EXPECT_EQ(codec.decode(frameOf(0x304, {1, 0, 0, 0}), m), TiltCanError::UnknownId);
  EXPECT_EQ(codec.decode(frameOf(0x300, {}), m), TiltCanError::UnknownId);
  EXPECT_EQ(codec.decode(frameOf(0x301 | kCanEffFlag, {0, 0, 0, 0, 0, 0, 0, 0}), m), TiltCanError::UnknownId);
  EXPECT_EQ(codec.decode(frameOf(0x301 | kCanRtrFlag, {}), m), TiltCanError::UnknownId);
  EXPECT_EQ(codec.decode(frameOf(0x302, {1, 2, 0, 0, 0, 0, 0, 0}), m), TiltCanError::BadValue);
  EXPECT_EQ(codec.decode(frameOf(0x303, {3, 0, 0, 0}), m), TiltCanError::BadValue);
  CanFrame huge = frameOf(0x301, {});
  huge.dlc = 200;
  EXPECT_EQ(codec.decode(huge, m), TiltCanError::WrongDlc);
  EXPECT_STREQ(tiltCanErrorString(TiltCanError::WrongDlc), "wrong data length for this frame");
}

TEST(TiltCanCodec, InvalidBaseIdNamesTheField)
{
  TiltCanCodec::Params params;
  params.base_id = 0x7FD;
  try {
    TiltCanCodec codec(params);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("roomscan::TiltCanCodec::Params::base_id"), std::string::npos);
  }
}

TEST(TiltCanCodec, TickConversions)
{
  EXPECT_NEAR(tiltTicksToRadians(1000), 90.0 * kPi / 180.0, 1e-12);
  EXPECT_NEAR(tiltTicksToRadians(-1), -0.09 * kPi / 180.0, 1e-15);
  EXPECT_EQ(tiltRadiansToTicks(90.0 * kPi / 180.0), 1000);
  EXPECT_EQ(tiltRadiansToTicks(-0.046 * kPi / 180.0), -1); // rounds to the nearest tick
  EXPECT_EQ(tiltRadiansToTicks(1e30), std::numeric_limits<std::int32_t>::max());
  EXPECT_EQ(tiltRadiansToTicks(std::nan("")), std::numeric_limits<std::int32_t>::min());
  for (std::int32_t t = -5000; t <= 5000; t += 37)
    EXPECT_EQ(tiltRadiansToTicks(tiltTicksToRadians(t)), t);
}

// --- candump ------------------------------------------------------------------------------------

TEST(Candump, FormatsTheCandumpLogLine)
{
  CandumpRecord r;
  r.timestamp_ns = 1436509052249713000LL;
  r.interface = "can0";
  r.frame = frameOf(0x301, {1, 2, 3, 4, 5, 6, 7, 8});
  EXPECT_EQ(formatCandumpLine(r), "(1436509052.249713) can0 301#0102030405060708");
  r.timestamp_ns = 5000;
  r.frame = frameOf(0x12345678 | kCanEffFlag, {0xDE, 0xAD});
  EXPECT_EQ(formatCandumpLine(r), "(0000000000.000005) can0 12345678#DEAD");
  r.frame = frameOf(0x1F3 | kCanRtrFlag, {});
  EXPECT_EQ(formatCandumpLine(r), "(0000000000.000005) can0 1F3#R");
  r.frame.dlc = 4;
  EXPECT_EQ(formatCandumpLine(r), "(0000000000.000005) can0 1F3#R4");
  r.frame = frameOf(0x5, {});
  EXPECT_EQ(formatCandumpLine(r), "(0000000000.000005) can0 005#");
}

TEST(Candump, ParsesGoodLines)
{
  CandumpRecord r;
  ASSERT_EQ(parseCandumpLine("(1436509052.249713) can0 301#0102030405060708", r), CandumpError::None);
  EXPECT_EQ(r.timestamp_ns, 1436509052249713000LL);
  EXPECT_EQ(r.interface, "can0");
  EXPECT_EQ(r.frame, frameOf(0x301, {1, 2, 3, 4, 5, 6, 7, 8}));

  ASSERT_EQ(parseCandumpLine("(1436509052.249713123) vcan0 123#DEADBEEF\r\n", r), CandumpError::None);
  EXPECT_EQ(r.timestamp_ns, 1436509052249713123LL);
  EXPECT_EQ(r.interface, "vcan0");
  EXPECT_EQ(r.frame, frameOf(0x123, {0xDE, 0xAD, 0xBE, 0xEF}));

  ASSERT_EQ(parseCandumpLine("(0.000001)   can10 12345678#0102 R", r), CandumpError::None);
  EXPECT_EQ(r.frame, frameOf(0x12345678 | kCanEffFlag, {1, 2}));
  ASSERT_EQ(parseCandumpLine("(1.000000) can0 1F3#R", r), CandumpError::None);
  EXPECT_EQ(r.frame.id, 0x1F3 | kCanRtrFlag);
  EXPECT_EQ(r.frame.dlc, 0);
  ASSERT_EQ(parseCandumpLine("(1.000000) can0 1F3#R7", r), CandumpError::None);
  EXPECT_EQ(r.frame.dlc, 7);
  ASSERT_EQ(parseCandumpLine("(1.000000) can0 123#", r), CandumpError::None);
  EXPECT_EQ(r.frame.dlc, 0);
  ASSERT_EQ(parseCandumpLine("(1.000000) can0 123#11.22.33", r), CandumpError::None);
  EXPECT_EQ(r.frame, frameOf(0x123, {0x11, 0x22, 0x33}));
  ASSERT_EQ(parseCandumpLine("(1.000000) can0 123#1122334455667788_E", r), CandumpError::None);
  EXPECT_EQ(r.frame.dlc, 8);
  ASSERT_EQ(parseCandumpLine("(1.000000) can0 20000080#0000000000000000", r), CandumpError::None);
  EXPECT_EQ(r.frame.id, kCanErrFlag | 0x80u); // error frame: ERR flag, no EFF flag
  ASSERT_EQ(parseCandumpLine("(1.000000) can0 301#abcdef", r), CandumpError::None);
  EXPECT_EQ(r.frame, frameOf(0x301, {0xAB, 0xCD, 0xEF}));
}

TEST(Candump, BadLinesGiveAnErrorResult)
{
  const std::pair<const char*, CandumpError> cases[] = {
    {"", CandumpError::NotAFrame},
    {"# comment", CandumpError::NotAFrame},
    {"   ", CandumpError::NotAFrame},
    {"(", CandumpError::BadTimestamp},
    {"(1436509052) can0 301#00", CandumpError::BadTimestamp},
    {"(1436509052.2497) can0 301#00", CandumpError::BadTimestamp},
    {"(1436509052.249713 can0 301#00", CandumpError::BadTimestamp},
    {"(x.249713) can0 301#00", CandumpError::BadTimestamp},
    {"(99999999999.000000) can0 301#00", CandumpError::BadTimestamp},
    {"(1.000000)", CandumpError::BadInterface},
    {"(1.000000)can0 301#00", CandumpError::BadInterface},
    {"(1.000000) can0", CandumpError::BadId},
    {"(1.000000) can0 301", CandumpError::BadId},
    {"(1.000000) can0 3010#00", CandumpError::BadId},
    {"(1.000000) can0 801#00", CandumpError::BadId},
    {"(1.000000) can0 3G1#00", CandumpError::BadId},
    {"(1.000000) can0 FFFFFFFF#00", CandumpError::BadId},
    {"(1.000000) can0 301#0", CandumpError::BadData},
    {"(1.000000) can0 301#0G", CandumpError::BadData},
    {"(1.000000) can0 301#010203040506070809", CandumpError::BadData},
    {"(1.000000) can0 301#R9", CandumpError::BadData},
    {"(1.000000) can0 301#..01", CandumpError::BadData},
    {"(1.000000) can0 301#01_E", CandumpError::BadData},
    {"(1.000000) can0 301##1020304", CandumpError::Unsupported},
    {"(1.000000) can0 123#00:11:22#33", CandumpError::Unsupported},
    {"(1.000000) can0 301#00 extra words", CandumpError::TrailingText},
  };
  for (const auto& c : cases) {
    CandumpRecord r;
    EXPECT_EQ(parseCandumpLine(c.first, r), c.second) << '"' << c.first << '"';
  }
  EXPECT_STREQ(candumpErrorString(CandumpError::BadId), "bad identifier, expected 3 or 8 hex digits and '#'");
}

TEST(Candump, RandomFramesRoundTripThroughTheLogFormat)
{
  std::mt19937 rng(99);
  std::uniform_int_distribution<int> u8(0, 255);
  for (int k = 0; k < 3000; ++k) {
    CandumpRecord r;
    const long long seconds = std::uniform_int_distribution<long long>(0, 4000000000LL)(rng);
    r.timestamp_ns = seconds * 1000000000LL + std::uniform_int_distribution<int>(0, 999999)(rng) * 1000LL;
    r.interface = k % 2 ? "can0" : "vcan12";
    const bool extended = k % 4 == 1;
    r.frame.id = extended ? (static_cast<std::uint32_t>(u8(rng)) << 21 | static_cast<std::uint32_t>(u8(rng)) << 8 |
                             static_cast<std::uint32_t>(u8(rng))) |
                              kCanEffFlag
                          : static_cast<std::uint32_t>(u8(rng) * 8 + u8(rng) % 8);
    r.frame.dlc = static_cast<std::uint8_t>(u8(rng) % 9);
    for (int i = 0; i < r.frame.dlc; ++i)
      r.frame.data[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(u8(rng));
    CandumpRecord back;
    const std::string line = formatCandumpLine(r);
    ASSERT_EQ(parseCandumpLine(line, back), CandumpError::None) << line;
    EXPECT_EQ(back.timestamp_ns, r.timestamp_ns) << line;
    EXPECT_EQ(back.interface, r.interface);
    EXPECT_EQ(back.frame, r.frame) << line;
  }
}

TEST(Candump, ArbitraryBytesNeverCrashTheParser)
{
  std::mt19937 rng(5);
  const std::string alphabet = "()0123456789.#RrE_:ABCDEFabcdefxyz \t\r\n";
  CandumpRecord r;
  for (int k = 0; k < 20000; ++k) {
    std::string line = k % 2 ? "(1.000000) can0 " : "";
    const int n = std::uniform_int_distribution<int>(0, 40)(rng);
    for (int i = 0; i < n; ++i)
      line += alphabet[static_cast<std::size_t>(std::uniform_int_distribution<int>(0, 38)(rng))];
    if (parseCandumpLine(line, r) == CandumpError::None) {
      EXPECT_LE(r.frame.dlc, 8);
    }
  }
}
