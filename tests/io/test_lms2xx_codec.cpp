// SPDX-License-Identifier: BSD-3-Clause
// Lms2xxCodec: official CRC/telegram examples, B0 in every unit and mode, resync, splits, requests and replies.
#include <roomscan/io/lms2xx_codec.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

using namespace roomscan;
using Bytes = std::vector<std::uint8_t>;

namespace {

/** "02 00 02 00 20 24" -> bytes. */
Bytes
hex(const std::string& text)
{
  Bytes out;
  std::istringstream in(text);
  std::string byte;
  while (in >> byte)
    out.push_back(static_cast<std::uint8_t>(std::stoul(byte, nullptr, 16)));
  return out;
}

std::uint16_t
crcOf(const Bytes& b)
{
  return lmsCrc16(b.data(), b.size());
}

/** CRC field (last two bytes, little-endian) of a full telegram. */
std::uint16_t
crcField(const Bytes& telegram)
{
  return static_cast<std::uint16_t>(telegram[telegram.size() - 2] | (telegram[telegram.size() - 1] << 8));
}

Bytes
concat(std::initializer_list<Bytes> parts)
{
  Bytes out;
  for (const Bytes& p : parts)
    out.insert(out.end(), p.begin(), p.end());
  return out;
}

/** A compact description of an event, for comparing event sequences. */
std::string
describeEvent(const LmsEvent& e)
{
  if (e.type == LmsEvent::Type::Ack)
    return "ACK";
  if (e.type == LmsEvent::Type::Nak)
    return "NAK";
  std::string s = "T" + std::to_string(e.telegram.address) + ":" + std::to_string(e.telegram.command) + ":";
  for (std::uint8_t b : e.telegram.data)
    s += std::to_string(b) + ",";
  return s;
}

std::vector<std::string>
drain(Lms2xxCodec& codec)
{
  std::vector<std::string> out;
  LmsEvent e;
  while (codec.next(e))
    out.push_back(describeEvent(e));
  return out;
}

std::vector<std::string>
decodeAll(const Bytes& stream, const Lms2xxCodec::Params& params = {})
{
  Lms2xxCodec codec(params);
  codec.feed(stream.data(), stream.size());
  return drain(codec);
}

Bytes
b0Ramp(std::size_t n, std::uint16_t step, bool indices, std::uint8_t scan, std::uint8_t telegram)
{
  std::vector<std::uint16_t> values(n);
  for (std::size_t i = 0; i < n; ++i)
    values[i] = static_cast<std::uint16_t>(i * step);
  return encodeB0(values, LmsUnit::Millimetre, indices, scan, telegram);
}

void
expectStatisticsBalance(const Lms2xxCodec& codec)
{
  const LmsDecoderStatistics& s = codec.getStatistics();
  EXPECT_EQ(s.telegram_bytes + s.acks + s.naks + s.bytes_skipped + codec.getBufferedSize(), s.bytes_fed);
}

} // namespace

// --- CRC and official telegrams -----------------------------------------------------------------

TEST(Lms2xxCodec, CrcDerivedVectors)
{
  const std::string digits = "123456789";
  EXPECT_EQ(lmsCrc16(reinterpret_cast<const std::uint8_t*>(digits.data()), digits.size()), 0xA656);
  EXPECT_EQ(lmsCrc16(nullptr, 0), 0x0000);
}

TEST(Lms2xxCodec, CrcMatchesEveryOfficialExample)
{
  const char* examples[] = {
    "02 00 02 00 20 24 34 08", "02 00 02 00 20 25 35 08", "02 00 02 00 20 40 50 08", "02 00 02 00 20 41 51 08",
    "02 00 02 00 20 42 52 08", "02 00 02 00 20 48 58 08", "02 00 0A 00 20 00 53 49 43 4B 5F 4C 4D 53 BE C5",
    "02 00 0A 00 20 30 53 49 43 4B 5F 4C 4D 53 EE F5", "02 00 06 00 20 27 1B 00 2B 01 FF FE", "02 00 02 00 30 01 31 18",
    "02 00 01 00 31 15 12", "02 00 05 00 3B B4 00 32 00 3B 1F", "02 80 03 00 A0 00 10 16 0A",
    "02 80 07 00 BB 01 B4 00 32 00 10 03 9D", "02 80 02 00 91 10 79 30", "02 80 02 00 92 10 7F 33",
    // derived in LMS2XX.md 1.3
    "02 00 05 00 3B 64 00 64 00 1D 0F", "02 00 05 00 3B B4 00 64 00 97 49", "02 00 05 00 3B 64 00 32 00 B1 59",
    "02 00 05 00 3B 64 00 19 00 E7 72", "02 00 01 00 10 34 12"};
  for (const char* text : examples) {
    const Bytes telegram = hex(text);
    EXPECT_EQ(lmsCrc16(telegram.data(), telegram.size() - 2), crcField(telegram)) << text;
    LmsTelegram t;
    EXPECT_EQ(decodeLmsTelegram(telegram.data(), telegram.size(), t), LmsError::None) << text;
  }
}

TEST(Lms2xxCodec, RequestEncodersReproduceOfficialTelegrams)
{
  EXPECT_EQ(encodeContinuousModeRequest(), hex("02 00 02 00 20 24 34 08"));
  EXPECT_EQ(encodeOnRequestModeRequest(), hex("02 00 02 00 20 25 35 08"));
  EXPECT_EQ(encodeBaudRateRequest(38400), hex("02 00 02 00 20 40 50 08"));
  EXPECT_EQ(encodeBaudRateRequest(19200), hex("02 00 02 00 20 41 51 08"));
  EXPECT_EQ(encodeBaudRateRequest(9600), hex("02 00 02 00 20 42 52 08"));
  EXPECT_EQ(encodeBaudRateRequest(500000), hex("02 00 02 00 20 48 58 08"));
  EXPECT_EQ(encodeInstallationModeRequest(), hex("02 00 0A 00 20 00 53 49 43 4B 5F 4C 4D 53 BE C5"));
  EXPECT_EQ(encodeOperatingModeRequest(lms::kModeTestPassword, hex("53 49 43 4B 5F 4C 4D 53")),
            hex("02 00 0A 00 20 30 53 49 43 4B 5F 4C 4D 53 EE F5"));
  EXPECT_EQ(encodeOperatingModeRequest(0x27, hex("1B 00 2B 01")), hex("02 00 06 00 20 27 1B 00 2B 01 FF FE"));
  EXPECT_EQ(encodeScanRequest(), hex("02 00 02 00 30 01 31 18"));
  EXPECT_EQ(encodeStatusRequest(), hex("02 00 01 00 31 15 12"));
  EXPECT_EQ(encodeResetRequest(), hex("02 00 01 00 10 34 12"));
  EXPECT_EQ(encodeVariantRequest({180, 50}), hex("02 00 05 00 3B B4 00 32 00 3B 1F"));
  EXPECT_EQ(encodeVariantRequest({100, 100}), hex("02 00 05 00 3B 64 00 64 00 1D 0F"));
  EXPECT_EQ(encodeVariantRequest({180, 100}), hex("02 00 05 00 3B B4 00 64 00 97 49"));
  EXPECT_EQ(encodeVariantRequest({100, 50}), hex("02 00 05 00 3B 64 00 32 00 B1 59"));
  EXPECT_EQ(encodeVariantRequest({100, 25}), hex("02 00 05 00 3B 64 00 19 00 E7 72"));
}

TEST(Lms2xxCodec, ReplyEncodersReproduceOfficialTelegrams)
{
  EXPECT_EQ(encodeOperatingModeReply({true, 0x10}), hex("02 80 03 00 A0 00 10 16 0A"));
  LmsVariantReply variant;
  variant.variant = {180, 50};
  EXPECT_EQ(encodeVariantReply(variant), hex("02 80 07 00 BB 01 B4 00 32 00 10 03 9D"));
  EXPECT_EQ(encodeResetReply(), hex("02 80 02 00 91 10 79 30"));
  EXPECT_EQ(encodeIncorrectCommandReply(), hex("02 80 02 00 92 10 7F 33"));
}

TEST(Lms2xxCodec, PowerOnTelegramGivesTheComputedCrcNotTheListingsTypo)
{
  // S1 Table 7-5 prints CRC 63 56; SICK's own loop gives 63 5E (the other 11 listing examples all match).
  const Bytes t = encodePowerOnReply();
  ASSERT_EQ(t.size(), 0x17u + 6);
  EXPECT_EQ(t[2], 0x17);
  EXPECT_EQ(t[4], 0x90);
  EXPECT_EQ(t[t.size() - 3], 0x10);
  EXPECT_EQ(t[t.size() - 2], 0x63);
  EXPECT_EQ(t[t.size() - 1], 0x5E);
}

TEST(Lms2xxCodec, B0DerivedVectorsFromTheListing)
{
  const std::vector<std::uint16_t> thousand(361, 1000);
  const Bytes plain = encodeB0(thousand, LmsUnit::Millimetre, false, 0, 0);
  ASSERT_EQ(plain.size(), 732u);
  EXPECT_EQ(Bytes(plain.begin(), plain.begin() + 9), hex("02 80 D6 02 B0 69 41 E8 03"));
  EXPECT_EQ(plain[729], 0x10);
  EXPECT_EQ(plain[730], 0x55);
  EXPECT_EQ(plain[731], 0xF1);

  const Bytes indexed = encodeB0(thousand, LmsUnit::Millimetre, true, 0x10, 0x05);
  ASSERT_EQ(indexed.size(), 734u);
  EXPECT_EQ(indexed[2], 0xD8);
  EXPECT_EQ(indexed[3], 0x02);
  EXPECT_EQ(Bytes(indexed.end() - 6, indexed.end()), hex("03 10 05 10 90 A8"));

  const Bytes ramp = b0Ramp(361, 10, false, 0, 0);
  EXPECT_EQ(crcField(ramp), 0xDD23);
}

TEST(Lms2xxCodec, PublishedAckPlusReplyCapture)
{
  const Bytes capture = hex("06 02 80 03 00 A0 00 10 16 0A");
  Lms2xxCodec codec;
  codec.feed(capture.data(), capture.size());
  LmsEvent e;
  ASSERT_TRUE(codec.next(e));
  EXPECT_EQ(e.type, LmsEvent::Type::Ack);
  ASSERT_TRUE(codec.next(e));
  ASSERT_EQ(e.type, LmsEvent::Type::Telegram);
  LmsOperatingModeReply reply;
  reply.success = false;
  ASSERT_EQ(parseOperatingModeReply(e.telegram, reply), LmsError::None);
  EXPECT_TRUE(reply.success);
  EXPECT_EQ(reply.status, 0x10);
  EXPECT_FALSE(codec.next(e));
  EXPECT_EQ(codec.getStatistics().acks, 1u);
  EXPECT_EQ(codec.getStatistics().telegrams_ok, 1u);
  EXPECT_EQ(codec.getStatistics().bytes_skipped, 0u);
}

TEST(Lms2xxCodec, DecodeSingleTelegramRejectsBadFrames)
{
  const Bytes good = hex("02 80 03 00 A0 00 10 16 0A");
  LmsTelegram t;
  EXPECT_EQ(decodeLmsTelegram(good.data(), good.size(), t), LmsError::None);
  EXPECT_EQ(t.address, 0x80);
  EXPECT_EQ(t.command, 0xA0);
  EXPECT_EQ(t.data, hex("00 10"));
  EXPECT_EQ(decodeLmsTelegram(good.data(), good.size() - 1, t), LmsError::BadFrame);
  EXPECT_EQ(decodeLmsTelegram(nullptr, 0, t), LmsError::BadFrame);
  Bytes bad_stx = good;
  bad_stx[0] = 0x03;
  EXPECT_EQ(decodeLmsTelegram(bad_stx.data(), bad_stx.size(), t), LmsError::BadFrame);
  Bytes bad_crc = good;
  bad_crc[5] ^= 0x01;
  EXPECT_EQ(decodeLmsTelegram(bad_crc.data(), bad_crc.size(), t), LmsError::BadCrc);
  EXPECT_THROW(encodeLmsTelegram(0, 0x20, Bytes(65535)), std::invalid_argument);
}

// --- B0 measured values ---------------------------------------------------------------------------

TEST(Lms2xxCodec, HandMadeB0InCentimetres)
{
  // 3 values in cm (count word 0003h), no indices, status 10h; bytes written by hand, CRC computed.
  Bytes t = hex("02 80 0A 00 B0 03 00 64 00 2C 01 FF 1F 10");
  const std::uint16_t crc = crcOf(t);
  t.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  t.push_back(static_cast<std::uint8_t>(crc >> 8));
  EXPECT_EQ(encodeB0({100, 300, 0x1FFF}, LmsUnit::Centimetre, false, 0, 0), t);

  LmsTelegram telegram;
  ASSERT_EQ(decodeLmsTelegram(t.data(), t.size(), telegram), LmsError::None);
  LmsMeasuredValues v;
  ASSERT_EQ(decodeB0(telegram, LmsMeasuringMode::FieldsAndDazzle8m, false, v), LmsError::None);
  EXPECT_EQ(v.unit, LmsUnit::Centimetre);
  ASSERT_EQ(v.size(), 3u);
  EXPECT_DOUBLE_EQ(v.metres(0), 1.0);
  EXPECT_DOUBLE_EQ(v.metres(1), 3.0);
  EXPECT_TRUE(std::isnan(v.metres(2)));
  EXPECT_FALSE(v.partial);
  EXPECT_FALSE(v.has_indices);
  EXPECT_EQ(v.status, 0x10);
}

TEST(Lms2xxCodec, HandMadeB0InMillimetresWithIndices)
{
  // 2 values in mm (count word 4002h), scan index 7, telegram index 200, status 10h.
  Bytes t = hex("02 80 0A 00 B0 02 40 D2 04 39 30 07 C8 10");
  const std::uint16_t crc = crcOf(t);
  t.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  t.push_back(static_cast<std::uint8_t>(crc >> 8));
  EXPECT_EQ(encodeB0({1234, 12345}, LmsUnit::Millimetre, true, 7, 200), t);

  LmsTelegram telegram;
  ASSERT_EQ(decodeLmsTelegram(t.data(), t.size(), telegram), LmsError::None);
  LmsMeasuredValues v;
  ASSERT_EQ(decodeB0(telegram, LmsMeasuringMode::Reflector2Levels32m, true, v), LmsError::None);
  EXPECT_EQ(v.unit, LmsUnit::Millimetre);
  EXPECT_DOUBLE_EQ(v.metres(0), 1.234);
  EXPECT_DOUBLE_EQ(v.metres(1), 12.345);
  EXPECT_TRUE(v.has_indices);
  EXPECT_EQ(v.scan_index, 7);
  EXPECT_EQ(v.telegram_index, 200);
  // 12345 mm only exists in a 32 m mode; in the 8 m mode the same word is distance 12345 & 1FFFh + flag bits.
  ASSERT_EQ(decodeB0(telegram, LmsMeasuringMode::FieldsAndDazzle8m, true, v), LmsError::None);
  EXPECT_EQ(v.distance[1], 12345 & 0x1FFF);
  EXPECT_EQ(v.flags[1], 12345 >> 13);
}

struct ModeCase
{
  LmsMeasuringMode mode;
  int bits;
  std::uint16_t first_error;
};

class Lms2xxCodecModes : public ::testing::TestWithParam<ModeCase>
{};

TEST_P(Lms2xxCodecModes, SplitsDistanceAndFlagBitsAndRecognisesErrorCodes)
{
  const ModeCase c = GetParam();
  EXPECT_EQ(lmsDistanceBits(c.mode), c.bits);
  EXPECT_EQ(lmsFirstErrorCode(c.mode), c.first_error);
  const int flag_bits = 16 - c.bits;
  std::vector<std::uint16_t> words;
  std::vector<std::uint16_t> distances;
  std::vector<std::uint8_t> flags;
  for (int f = 0; f < (1 << flag_bits); ++f)
    for (std::uint16_t d :
         {std::uint16_t(0), std::uint16_t(1), std::uint16_t(4321), static_cast<std::uint16_t>(c.first_error - 1),
          c.first_error, static_cast<std::uint16_t>((1u << c.bits) - 1)}) {
      words.push_back(static_cast<std::uint16_t>(d | (f << c.bits)));
      distances.push_back(d);
      flags.push_back(static_cast<std::uint8_t>(f));
    }
  for (LmsUnit unit : {LmsUnit::Centimetre, LmsUnit::Millimetre}) {
    const Bytes t = encodeB0(words, unit, true, 1, 2);
    LmsTelegram telegram;
    ASSERT_EQ(decodeLmsTelegram(t.data(), t.size(), telegram), LmsError::None);
    LmsMeasuredValues v;
    ASSERT_EQ(decodeB0(telegram, c.mode, true, v), LmsError::None);
    EXPECT_EQ(v.unit, unit);
    EXPECT_EQ(v.mode, c.mode);
    EXPECT_EQ(v.raw, words);
    EXPECT_EQ(v.distance, distances);
    EXPECT_EQ(v.flags, flags);
    const double scale = unit == LmsUnit::Centimetre ? 0.01 : 0.001;
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (distances[i] >= c.first_error) {
        EXPECT_TRUE(std::isnan(v.metres(i))) << i;
        EXPECT_NE(lmsClassifyDistance(distances[i], c.mode), LmsRangeCode::Valid);
      } else {
        EXPECT_DOUBLE_EQ(v.metres(i), distances[i] * scale) << i;
        EXPECT_EQ(lmsClassifyDistance(distances[i], c.mode), LmsRangeCode::Valid);
      }
    }
  }
  const std::uint16_t top = static_cast<std::uint16_t>((1u << c.bits) - 1);
  EXPECT_EQ(lmsClassifyDistance(top, c.mode), LmsRangeCode::NoReturn);
  EXPECT_EQ(lmsClassifyDistance(top - 1, c.mode), LmsRangeCode::Dazzle);
  EXPECT_EQ(lmsClassifyDistance(top - 2, c.mode), LmsRangeCode::Overflow);
  EXPECT_EQ(lmsClassifyDistance(top - 4, c.mode), LmsRangeCode::SnrTooSmall);
  EXPECT_EQ(lmsClassifyDistance(top - 5, c.mode), LmsRangeCode::ChannelError);
  EXPECT_EQ(lmsClassifyDistance(top - 8, c.mode), LmsRangeCode::OverRange);
  EXPECT_EQ(lmsClassifyDistance(top - 3, c.mode), LmsRangeCode::OtherError);
}

INSTANTIATE_TEST_SUITE_P(AllModes, Lms2xxCodecModes,
                         ::testing::Values(ModeCase{LmsMeasuringMode::FieldsAndDazzle8m, 13, 0x1FF7},
                                           ModeCase{LmsMeasuringMode::Reflector8Levels8m, 13, 0x1FF7},
                                           ModeCase{LmsMeasuringMode::FieldsABC8m, 13, 0x1FF7},
                                           ModeCase{LmsMeasuringMode::Reflector4Levels16m, 14, 0x3FF7},
                                           ModeCase{LmsMeasuringMode::FieldsAB16m, 14, 0x3FF7},
                                           ModeCase{LmsMeasuringMode::Reflector2Levels32m, 15, 0x7FF7},
                                           ModeCase{LmsMeasuringMode::FieldA32m, 15, 0x7FF7},
                                           ModeCase{LmsMeasuringMode::Immediate32m, 15, 0x7FF7}));

TEST(Lms2xxCodec, MeasuringModeCodes)
{
  LmsMeasuringMode mode = LmsMeasuringMode::FieldsAndDazzle8m;
  for (int code : {0x00, 0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x0F}) {
    ASSERT_TRUE(lmsMeasuringModeFromCode(static_cast<std::uint8_t>(code), mode));
    EXPECT_EQ(static_cast<int>(mode), code);
  }
  EXPECT_FALSE(lmsMeasuringModeFromCode(0x3F, mode)); // reflectivity values, not distances
  EXPECT_FALSE(lmsMeasuringModeFromCode(0x07, mode));
}

TEST(Lms2xxCodec, SixteenMetreModeKeepsRangesThatAreErrorsInTheEightMetreMode)
{
  EXPECT_TRUE(std::isnan(lmsRangeMetres(0x1FF7, LmsUnit::Millimetre, LmsMeasuringMode::FieldsAndDazzle8m)));
  EXPECT_DOUBLE_EQ(lmsRangeMetres(0x1FF7, LmsUnit::Millimetre, LmsMeasuringMode::FieldsAB16m), 8.183);
  EXPECT_TRUE(std::isnan(lmsRangeMetres(0x3FF7, LmsUnit::Millimetre, LmsMeasuringMode::FieldsAB16m)));
  EXPECT_DOUBLE_EQ(lmsRangeMetres(0x3FF6, LmsUnit::Millimetre, LmsMeasuringMode::FieldA32m), 16.374);
  EXPECT_TRUE(std::isnan(lmsRangeMetres(0x7FFF, LmsUnit::Millimetre, LmsMeasuringMode::Immediate32m)));
}

TEST(Lms2xxCodec, DistanceWordEncoderForTheSimulator)
{
  const auto mode = LmsMeasuringMode::FieldsAndDazzle8m;
  EXPECT_EQ(lmsDistanceWord(1.2344, LmsUnit::Millimetre, mode), 1234);
  EXPECT_EQ(lmsDistanceWord(1.2346, LmsUnit::Millimetre, mode), 1235);
  EXPECT_EQ(lmsDistanceWord(1.234, LmsUnit::Centimetre, mode), 123);
  EXPECT_EQ(lmsDistanceWord(std::nan(""), LmsUnit::Millimetre, mode), 0x1FFF);
  EXPECT_EQ(lmsDistanceWord(HUGE_VAL, LmsUnit::Millimetre, mode), 0x1FF7);
  EXPECT_EQ(lmsDistanceWord(8.5, LmsUnit::Millimetre, mode), 0x1FF7);
  EXPECT_EQ(lmsDistanceWord(-1.0, LmsUnit::Millimetre, mode), 0);
  EXPECT_EQ(lmsDistanceWord(2.0, LmsUnit::Millimetre, mode, 0x4), 2000 | 0x8000); // dazzle bit
  EXPECT_EQ(lmsDistanceWord(20.0, LmsUnit::Millimetre, LmsMeasuringMode::FieldA32m, 0x1), 20000 | 0x8000);
  for (double r = 0.0; r < 8.18; r += 0.0371)
    EXPECT_NEAR(lmsRangeMetres(lmsDistanceWord(r, LmsUnit::Millimetre, mode), LmsUnit::Millimetre, mode), r,
                0.0005 + 1e-9);
}

TEST(Lms2xxCodec, PartialScanCountWords)
{
  const Bytes full_raster = encodeB0(std::vector<std::uint16_t>(181, 1), LmsUnit::Millimetre, false, 0, 0, 0x10, 0);
  EXPECT_EQ(full_raster[5], 0xB5);
  EXPECT_EQ(full_raster[6], 0x60);
  const Bytes half_raster = encodeB0(std::vector<std::uint16_t>(180, 1), LmsUnit::Millimetre, false, 0, 0, 0x10, 2);
  EXPECT_EQ(half_raster[5], 0xB4);
  EXPECT_EQ(half_raster[6], 0x70);
  LmsTelegram t;
  ASSERT_EQ(decodeLmsTelegram(half_raster.data(), half_raster.size(), t), LmsError::None);
  LmsMeasuredValues v;
  ASSERT_EQ(decodeB0(t, LmsMeasuringMode::FieldsAndDazzle8m, false, v), LmsError::None);
  EXPECT_TRUE(v.partial);
  EXPECT_EQ(v.partial_scan, 2);
  EXPECT_EQ(v.size(), 180u);
  EXPECT_THROW(encodeB0({1}, LmsUnit::Millimetre, false, 0, 0, 0x10, 4), std::invalid_argument);
  EXPECT_THROW(encodeB0(std::vector<std::uint16_t>(1024, 1), LmsUnit::Millimetre, false, 0, 0), std::invalid_argument);
}

TEST(Lms2xxCodec, B0LengthCrossChecksTheIndexSetting)
{
  const Bytes with = b0Ramp(361, 3, true, 1, 2);
  const Bytes without = b0Ramp(361, 3, false, 0, 0);
  LmsTelegram t_with;
  LmsTelegram t_without;
  ASSERT_EQ(decodeLmsTelegram(with.data(), with.size(), t_with), LmsError::None);
  ASSERT_EQ(decodeLmsTelegram(without.data(), without.size(), t_without), LmsError::None);
  LmsMeasuredValues v;
  EXPECT_EQ(decodeB0(t_with, LmsMeasuringMode::FieldsAndDazzle8m, false, v), LmsError::IndexMismatch);
  EXPECT_EQ(decodeB0(t_without, LmsMeasuringMode::FieldsAndDazzle8m, true, v), LmsError::IndexMismatch);

  LmsTelegram wrong_count = t_with;
  wrong_count.data[0] = 100; // count 100 in a 361-value telegram
  EXPECT_EQ(decodeB0(wrong_count, LmsMeasuringMode::FieldsAndDazzle8m, true, v), LmsError::LengthMismatch);
  LmsTelegram reserved_unit = t_with;
  reserved_unit.data[1] = static_cast<std::uint8_t>(reserved_unit.data[1] | 0x80);
  EXPECT_EQ(decodeB0(reserved_unit, LmsMeasuringMode::FieldsAndDazzle8m, true, v), LmsError::ReservedUnit);
  LmsTelegram not_b0 = t_with;
  not_b0.command = 0xB6;
  EXPECT_EQ(decodeB0(not_b0, LmsMeasuringMode::FieldsAndDazzle8m, true, v), LmsError::WrongCommand);
  LmsTelegram tiny;
  tiny.command = lms::kMeasuredValuesReply;
  tiny.data = {0x00};
  EXPECT_EQ(decodeB0(tiny, LmsMeasuringMode::FieldsAndDazzle8m, true, v), LmsError::LengthMismatch);
}

// --- incremental decoder ------------------------------------------------------------------------

namespace {

/** Garbage, ACK, A0 reply, B0, garbage with a fake header, NAK, B0, trailing garbage. */
Bytes
mixedStream()
{
  return concat({hex("11 22 02 33 80 FF"), hex("06"), encodeOperatingModeReply({true, 0x10}),
                 b0Ramp(361, 7, true, 3, 9), hex("02 80 05 00 B0 00 00 01 02 03 04"), hex("15"),
                 b0Ramp(181, 11, true, 5, 10), hex("00 02 80 01")});
}

} // namespace

TEST(Lms2xxCodec, ResyncsAfterGarbageAndReportsHandshakeBytes)
{
  const Bytes stream = mixedStream();
  Lms2xxCodec codec;
  codec.feed(stream.data(), stream.size());
  LmsEvent e;
  std::vector<LmsEvent::Type> types;
  std::vector<std::uint8_t> commands;
  while (codec.next(e)) {
    types.push_back(e.type);
    if (e.type == LmsEvent::Type::Telegram)
      commands.push_back(e.telegram.command);
  }
  EXPECT_EQ(types, (std::vector<LmsEvent::Type>{LmsEvent::Type::Ack, LmsEvent::Type::Telegram, LmsEvent::Type::Telegram,
                                                LmsEvent::Type::Nak, LmsEvent::Type::Telegram}));
  EXPECT_EQ(commands, (std::vector<std::uint8_t>{0xA0, 0xB0, 0xB0}));
  const LmsDecoderStatistics& s = codec.getStatistics();
  EXPECT_EQ(s.telegrams_ok, 3u);
  EXPECT_EQ(s.acks, 1u);
  EXPECT_EQ(s.naks, 1u);
  EXPECT_EQ(s.crc_failures, 1u);             // the fake "02 80 05 00 ..." header
  EXPECT_EQ(s.bytes_skipped, 6u + 11u + 1u); // leading garbage, fake telegram, the 00 before the trailing header
  EXPECT_EQ(codec.getBufferedSize(), 3u);    // "02 80 01": waits for a length byte
  expectStatisticsBalance(codec);
}

TEST(Lms2xxCodec, SplitAtEveryByteBoundaryGivesTheSameEvents)
{
  const Bytes stream = mixedStream();
  const std::vector<std::string> expected = decodeAll(stream);
  ASSERT_EQ(expected.size(), 5u);
  for (std::size_t split = 0; split <= stream.size(); ++split) {
    Lms2xxCodec codec;
    codec.feed(stream.data(), split);
    std::vector<std::string> got = drain(codec);
    codec.feed(stream.data() + split, stream.size() - split);
    const std::vector<std::string> rest = drain(codec);
    got.insert(got.end(), rest.begin(), rest.end());
    ASSERT_EQ(got, expected) << "split at " << split;
    expectStatisticsBalance(codec);
  }
  Lms2xxCodec one_by_one;
  std::vector<std::string> got;
  for (std::uint8_t b : stream) {
    one_by_one.feed(&b, 1);
    const std::vector<std::string> part = drain(one_by_one);
    got.insert(got.end(), part.begin(), part.end());
  }
  EXPECT_EQ(got, expected);
}

TEST(Lms2xxCodec, RejectsBadCrcAndRecoversTheNextTelegram)
{
  const Bytes a = b0Ramp(361, 1, true, 0, 1);
  Bytes b = b0Ramp(361, 2, true, 2, 2);
  const Bytes c = b0Ramp(361, 3, true, 4, 3);
  b[100] ^= 0x40;
  const Bytes stream = concat({a, b, c});
  Lms2xxCodec codec;
  std::vector<std::uint8_t> indices;
  codec.feed(stream.data(), stream.size(), [&](const LmsEvent& e) {
    if (e.type != LmsEvent::Type::Telegram)
      return; // 06h/15h bytes inside the rejected telegram are reported as handshake bytes
    LmsMeasuredValues v;
    ASSERT_EQ(decodeB0(e.telegram, LmsMeasuringMode::FieldsAndDazzle8m, true, v), LmsError::None);
    indices.push_back(v.telegram_index);
  });
  EXPECT_EQ(indices, (std::vector<std::uint8_t>{1, 3}));
  const LmsDecoderStatistics& s = codec.getStatistics();
  EXPECT_EQ(s.crc_failures, 1u);
  EXPECT_EQ(s.bytes_skipped + s.acks + s.naks, b.size());
  expectStatisticsBalance(codec);
}

TEST(Lms2xxCodec, KeepsAGoodTelegramThatStartsInsideARejectedOne)
{
  // A false header whose length (16) swallows the good A0 reply that follows; its CRC fails, and the search
  // resumes right after the false STX, finding the reply.
  const Bytes good = encodeOperatingModeReply({true, 0x10});
  const Bytes stream = concat({hex("02 80 10 00"), good, hex("AA BB CC DD EE FF 01 03 04 05 07 08")});
  ASSERT_NE(lmsCrc16(stream.data(), 4 + 16), static_cast<std::uint16_t>(stream[20] | (stream[21] << 8)));
  Lms2xxCodec codec;
  codec.feed(stream.data(), stream.size());
  LmsEvent e;
  ASSERT_TRUE(codec.next(e));
  EXPECT_EQ(e.type, LmsEvent::Type::Telegram);
  EXPECT_EQ(e.telegram.command, 0xA0);
  EXPECT_EQ(codec.getStatistics().crc_failures, 1u);
}

TEST(Lms2xxCodec, RejectsImpossibleLengthsAtOnce)
{
  const Bytes good = encodeOperatingModeReply({true, 0x10});
  // Length FFFFh and 0 are impossible: no waiting for 65541 bytes, the reply right after is found.
  const Bytes stream = concat({hex("02 80 FF FF"), hex("02 80 00 00"), good});
  Lms2xxCodec codec;
  EXPECT_EQ(codec.feed(stream.data(), stream.size(), nullptr), 1u);
  EXPECT_EQ(codec.getStatistics().bad_lengths, 2u);
  EXPECT_EQ(codec.getStatistics().telegrams_ok, 1u);

  // The limit is on the length field: 812 passes, 813 is rejected even with a correct CRC.
  const Bytes at_limit = encodeLmsTelegram(0x80, 0xB0, Bytes(811, 0x01));
  const Bytes over_limit = encodeLmsTelegram(0x80, 0xB0, Bytes(812, 0x01));
  Lms2xxCodec limits;
  const Bytes both = concat({over_limit, at_limit});
  EXPECT_EQ(limits.feed(both.data(), both.size(), nullptr), 1u);
  EXPECT_EQ(limits.getStatistics().bad_lengths, 1u);
  EXPECT_EQ(limits.getStatistics().telegram_bytes, at_limit.size());
  expectStatisticsBalance(limits);
}

TEST(Lms2xxCodec, DropPendingHeaderGivesUpOnALongFalseHeader)
{
  const Bytes good = encodeOperatingModeReply({true, 0x10});
  const Bytes stream = concat({hex("02 80 00 03"), good}); // a false header announcing 768 bytes
  Lms2xxCodec codec;
  codec.feed(stream.data(), stream.size());
  LmsEvent e;
  EXPECT_FALSE(codec.next(e)); // waits for the announced bytes
  codec.dropPendingHeader();
  ASSERT_TRUE(codec.next(e));
  EXPECT_EQ(e.telegram.command, 0xA0);
}

TEST(Lms2xxCodec, FinishReturnsTheTelegramsBehindAFalseHeaderAtTheEndOfTheStream)
{
  const Bytes good = encodeOperatingModeReply({true, 0x10});
  const Bytes stream = concat({hex("02 80 00 03"), good, hex("02 80 08")}); // false header, reply, cut header
  Lms2xxCodec codec;
  codec.feed(stream.data(), stream.size());
  LmsEvent e;
  EXPECT_FALSE(codec.next(e)); // the false header waits for the 768 bytes it announces
  EXPECT_EQ(codec.getBufferedSize(), stream.size());
  codec.finish();
  ASSERT_TRUE(codec.next(e));
  EXPECT_EQ(e.telegram.command, 0xA0);
  EXPECT_FALSE(codec.next(e)); // the cut header at the end is given up too
  EXPECT_EQ(codec.getBufferedSize(), 0u);
  EXPECT_EQ(codec.getStatistics().bytes_skipped, 4u + 3u);
  expectStatisticsBalance(codec);
  // Bytes after finish(): waiting for a candidate's bytes is normal again.
  const Bytes header = hex("02 80 00 03");
  codec.feed(header.data(), header.size());
  EXPECT_FALSE(codec.next(e));
  EXPECT_EQ(codec.getBufferedSize(), 4u);
  // reset() forgets finish() too.
  codec.finish();
  codec.reset();
  codec.feed(header.data(), header.size());
  EXPECT_FALSE(codec.next(e));
  EXPECT_EQ(codec.getBufferedSize(), 4u);
}

TEST(Lms2xxCodec, HandshakeBytesCanBeTreatedAsGarbage)
{
  const Bytes stream = concat({hex("06 15 06"), encodeOperatingModeReply({true, 0x10})});
  Lms2xxCodec::Params params;
  params.report_handshake = false;
  EXPECT_EQ(decodeAll(stream, params).size(), 1u);
  Lms2xxCodec codec(params);
  codec.feed(stream.data(), stream.size(), nullptr);
  EXPECT_EQ(codec.getStatistics().bytes_skipped, 3u);
  EXPECT_EQ(codec.getStatistics().acks, 0u);
}

TEST(Lms2xxCodec, HostSideDecoderReadsRequestsOnly)
{
  const Bytes stream = concat({encodeInstallationModeRequest(), encodeOperatingModeReply({true, 0x10}),
                               encodeVariantRequest({180, 50}), encodeStatusRequest()});
  Lms2xxCodec::Params params;
  params.address = lms::kDeviceAddress;
  Lms2xxCodec codec(params);
  std::vector<std::uint8_t> commands;
  codec.feed(stream.data(), stream.size(), [&](const LmsEvent& e) { commands.push_back(e.telegram.command); });
  EXPECT_EQ(commands, (std::vector<std::uint8_t>{0x20, 0x3B, 0x31}));
  params.any_address = true;
  EXPECT_EQ(decodeAll(stream, params).size(), 4u);
}

TEST(Lms2xxCodec, InvalidParamsNameTheField)
{
  Lms2xxCodec::Params params;
  params.max_length = 0;
  try {
    Lms2xxCodec codec(params);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("roomscan::Lms2xxCodec::Params::max_length"), std::string::npos);
  }
}

TEST(Lms2xxCodec, RandomChunksAndGarbageLoseNoTelegram)
{
  std::mt19937 rng(12345);
  std::uniform_int_distribution<int> byte(0, 255);
  Bytes stream;
  std::vector<std::string> expected;
  for (int k = 0; k < 300; ++k) {
    const int garbage = std::uniform_int_distribution<int>(0, 30)(rng);
    for (int g = 0; g < garbage; ++g) {
      int b = byte(rng);
      if (b == lms::kAck || b == lms::kNak)
        b = 0x33;
      stream.push_back(static_cast<std::uint8_t>(b));
    }
    std::vector<std::uint16_t> values(361);
    for (auto& v : values)
      v = static_cast<std::uint16_t>(std::uniform_int_distribution<int>(0, 0x1FFF)(rng));
    const Bytes t =
      encodeB0(values, LmsUnit::Millimetre, true, static_cast<std::uint8_t>(2 * k), static_cast<std::uint8_t>(k));
    LmsEvent e;
    e.type = LmsEvent::Type::Telegram;
    ASSERT_EQ(decodeLmsTelegram(t.data(), t.size(), e.telegram), LmsError::None);
    expected.push_back(describeEvent(e));
    stream.insert(stream.end(), t.begin(), t.end());
  }
  Lms2xxCodec codec;
  std::vector<std::string> got;
  std::size_t pos = 0;
  while (pos < stream.size()) {
    const std::size_t chunk =
      std::min<std::size_t>(stream.size() - pos, std::uniform_int_distribution<int>(1, 900)(rng));
    codec.feed(stream.data() + pos, chunk, [&](const LmsEvent& e) { got.push_back(describeEvent(e)); });
    pos += chunk;
  }
  EXPECT_EQ(got, expected);
  expectStatisticsBalance(codec);
}

TEST(Lms2xxCodec, SparseCorruptionLosesOnlyTheTelegramsItHits)
{
  std::mt19937 rng(2024);
  Bytes stream;
  std::vector<std::pair<std::size_t, std::size_t>> spans; // [begin, end) of each telegram
  for (int k = 0; k < 1000; ++k) {
    const Bytes t = b0Ramp(361, static_cast<std::uint16_t>(1 + k % 20), true, static_cast<std::uint8_t>(2 * k),
                           static_cast<std::uint8_t>(k));
    spans.emplace_back(stream.size(), stream.size() + t.size());
    stream.insert(stream.end(), t.begin(), t.end());
  }
  std::set<int> hit;
  std::bernoulli_distribution corrupt(1e-3);
  std::uniform_int_distribution<int> flip(1, 255);
  for (std::size_t i = 0; i < stream.size(); ++i)
    if (corrupt(rng)) {
      stream[i] = static_cast<std::uint8_t>(stream[i] ^ flip(rng));
      hit.insert(static_cast<int>(i / spans[0].second)); // all telegrams have the same size
    }
  ASSERT_GT(hit.size(), 100u);
  Lms2xxCodec again;
  std::vector<LmsMeasuredValues> all;
  again.feed(stream.data(), stream.size(), [&](const LmsEvent& e) {
    if (e.type != LmsEvent::Type::Telegram)
      return;
    LmsMeasuredValues v;
    ASSERT_EQ(decodeB0(e.telegram, LmsMeasuringMode::FieldsAndDazzle8m, true, v), LmsError::None);
    all.push_back(v);
  });
  // Telegrams come in stream order, so walk the expected sequence alongside.
  std::size_t next = 0;
  for (const LmsMeasuredValues& v : all) {
    while (next < spans.size() && hit.count(static_cast<int>(next)))
      ++next;
    ASSERT_LT(next, spans.size());
    EXPECT_EQ(v.telegram_index, static_cast<std::uint8_t>(next));
    EXPECT_EQ(v.distance[360], 360 * (1 + next % 20));
    ++next;
  }
  EXPECT_EQ(all.size() + hit.size(), spans.size());
  EXPECT_EQ(again.getStatistics().telegrams_ok, spans.size() - hit.size());
}

namespace {

/** A stream of telegrams of mixed sizes with every byte flipped at a rate, and what was hit. */
struct CorruptedStream
{
  Bytes bytes;
  std::vector<Bytes> telegrams;  ///< as encoded, in stream order
  std::vector<bool> intact;      ///< no byte of telegram k was flipped
  std::size_t header_intact = 0; ///< hit telegrams whose STX, address and length survived
};

/** Telegram k: a 361- or 181-value B0 (random words, flags included, so false "02 80" headers occur), an A0
  * reply or a power-on telegram (8 and 29 bytes: a corrupted length in front of them announces more than they
  * have). Every telegram differs from every other (indices, status), so a wrong one cannot pass as a right one.
  */
Bytes
mixedTelegram(int k, std::mt19937& rng)
{
  const int kind = std::uniform_int_distribution<int>(0, 3)(rng);
  if (kind == 2)
    return encodeOperatingModeReply({true, static_cast<std::uint8_t>(k)});
  if (kind == 3)
    return encodePowerOnReply("LMS200;" + std::to_string(100000 + k) + ";V02.10 ");
  std::vector<std::uint16_t> values(kind == 0 ? 361 : 181);
  for (auto& v : values)
    v = static_cast<std::uint16_t>(std::uniform_int_distribution<int>(0, 0xFFFF)(rng));
  return encodeB0(values, LmsUnit::Millimetre, true, static_cast<std::uint8_t>(k >> 8), static_cast<std::uint8_t>(k));
}

CorruptedStream
corruptedStream(std::size_t count, double rate, unsigned seed)
{
  CorruptedStream out;
  std::mt19937 rng(seed);
  std::vector<std::size_t> begin;
  for (std::size_t k = 0; k < count; ++k) {
    out.telegrams.push_back(mixedTelegram(static_cast<int>(k), rng));
    begin.push_back(out.bytes.size());
    out.bytes.insert(out.bytes.end(), out.telegrams.back().begin(), out.telegrams.back().end());
  }
  out.intact.assign(count, true);
  std::vector<bool> header_hit(count, false);
  std::bernoulli_distribution hit(rate);
  std::uniform_int_distribution<int> flip(1, 255); // never 0: a hit byte always changes
  for (std::size_t i = 0; i < out.bytes.size(); ++i)
    if (hit(rng)) {
      out.bytes[i] = static_cast<std::uint8_t>(out.bytes[i] ^ flip(rng));
      const std::size_t k =
        static_cast<std::size_t>(std::upper_bound(begin.begin(), begin.end(), i) - begin.begin()) - 1;
      out.intact[k] = false;
      header_hit[k] = header_hit[k] || i - begin[k] < 4;
    }
  for (std::size_t k = 0; k < count; ++k)
    out.header_intact += !out.intact[k] && !header_hit[k] ? 1 : 0;
  return out;
}

/** The telegrams a codec returns for the stream fed in chunks of 1 .. max_chunk bytes (1: byte by byte). */
std::vector<Bytes>
decodeInChunks(const Bytes& stream, std::size_t max_chunk, unsigned seed, Lms2xxCodec& codec)
{
  std::mt19937 rng(seed);
  std::vector<Bytes> got;
  for (std::size_t pos = 0; pos < stream.size();) {
    const std::size_t n = std::min(stream.size() - pos, std::uniform_int_distribution<std::size_t>(1, max_chunk)(rng));
    codec.feed(stream.data() + pos, n, [&](const LmsEvent& e) {
      got.push_back(encodeLmsTelegram(e.telegram.address, e.telegram.command, e.telegram.data));
    });
    pos += n;
  }
  codec.finish();
  LmsEvent e;
  while (codec.next(e))
    got.push_back(encodeLmsTelegram(e.telegram.address, e.telegram.command, e.telegram.data));
  return got;
}

} // namespace

class Lms2xxCodecCorruption : public ::testing::TestWithParam<std::tuple<double, unsigned>>
{};

TEST_P(Lms2xxCodecCorruption, EveryIntactTelegramIsRecoveredAndNoHitOneIsAccepted)
{
  const auto [rate, seed] = GetParam();
  const CorruptedStream s = corruptedStream(600, rate, seed);
  std::vector<Bytes> expected;
  std::size_t intact_bytes = 0, hit_bytes = 0;
  for (std::size_t k = 0; k < s.telegrams.size(); ++k) {
    (s.intact[k] ? intact_bytes : hit_bytes) += s.telegrams[k].size();
    if (s.intact[k])
      expected.push_back(s.telegrams[k]);
  }
  // The streams hit some telegrams and leave others (the short ones survive 1e-2).
  ASSERT_GT(expected.size(), 0u);
  ASSERT_LT(expected.size(), s.telegrams.size());
  Lms2xxCodec::Params params;
  params.report_handshake = false; // continuous output: 06h/15h inside hit telegrams are garbage too
  for (const std::size_t max_chunk : {std::size_t{1}, std::size_t{97}, std::size_t{1500}, s.bytes.size()}) {
    Lms2xxCodec codec(params);
    const std::vector<Bytes> got = decodeInChunks(s.bytes, max_chunk, seed + 17, codec);
    // Exactly the intact telegrams, byte for byte and in order: none lost, none hit accepted.
    ASSERT_EQ(got.size(), expected.size()) << "chunks up to " << max_chunk;
    EXPECT_TRUE(got == expected) << "chunks up to " << max_chunk;
    const LmsDecoderStatistics& st = codec.getStatistics();
    EXPECT_EQ(st.telegrams_ok, expected.size());
    EXPECT_EQ(st.telegram_bytes, intact_bytes);
    EXPECT_EQ(st.bytes_skipped, hit_bytes); // every byte of a hit telegram, and nothing else
    EXPECT_EQ(codec.getBufferedSize(), 0u);
    EXPECT_GE(st.crc_failures, s.header_intact); // each hit telegram with an intact header fails its CRC
    expectStatisticsBalance(codec);
  }
}

INSTANTIATE_TEST_SUITE_P(RatesAndSeeds, Lms2xxCodecCorruption,
                         ::testing::Combine(::testing::Values(1e-4, 1e-3, 1e-2), ::testing::Values(1u, 2u, 3u)),
                         [](const auto& test_info) {
                           const double rate = std::get<0>(test_info.param);
                           const std::string r = rate < 5e-4 ? "1e4" : rate < 5e-3 ? "1e3" : "1e2";
                           return "rate" + r + "_seed" + std::to_string(std::get<1>(test_info.param));
                         });

// --- requests and replies -----------------------------------------------------------------------

namespace {

LmsTelegram
decodeOne(const Bytes& bytes)
{
  LmsTelegram t;
  EXPECT_EQ(decodeLmsTelegram(bytes.data(), bytes.size(), t), LmsError::None);
  return t;
}

} // namespace

TEST(Lms2xxCodec, OperatingModeRequestsRoundTrip)
{
  LmsOperatingModeRequest r;
  ASSERT_EQ(parseOperatingModeRequest(decodeOne(encodeInstallationModeRequest("ABCDEFGH")), r), LmsError::None);
  EXPECT_EQ(r.mode, lms::kModeInstallation);
  EXPECT_EQ(std::string(r.parameters.begin(), r.parameters.end()), "ABCDEFGH");
  for (int baud : {9600, 19200, 38400, 500000}) {
    ASSERT_EQ(parseOperatingModeRequest(decodeOne(encodeBaudRateRequest(baud)), r), LmsError::None);
    EXPECT_EQ(lmsBaudRateFromMode(r.mode), baud);
    EXPECT_TRUE(r.parameters.empty());
  }
  ASSERT_EQ(parseOperatingModeRequest(decodeOne(encodeContinuousModeRequest()), r), LmsError::None);
  EXPECT_EQ(r.mode, lms::kModeContinuous);
  EXPECT_EQ(lmsBaudRateFromMode(lms::kModeContinuous), 0);
  EXPECT_THROW(encodeBaudRateRequest(115200), std::invalid_argument);
  EXPECT_THROW(encodeInstallationModeRequest("short"), std::invalid_argument);
  EXPECT_EQ(parseOperatingModeRequest(decodeOne(encodeStatusRequest()), r), LmsError::WrongCommand);
  LmsTelegram empty;
  empty.command = lms::kOperatingMode;
  EXPECT_EQ(parseOperatingModeRequest(empty, r), LmsError::WrongSize);
}

TEST(Lms2xxCodec, VariantRequestAndReplyRoundTrip)
{
  for (LmsVariant v : {LmsVariant{180, 50}, LmsVariant{100, 25}, LmsVariant{180, 100}}) {
    LmsVariant parsed{0, 0};
    ASSERT_EQ(parseVariantRequest(decodeOne(encodeVariantRequest(v)), parsed), LmsError::None);
    EXPECT_EQ(parsed.angle, v.angle);
    EXPECT_EQ(parsed.resolution, v.resolution);
    LmsVariantReply reply{false, v, 0x12};
    LmsVariantReply back;
    ASSERT_EQ(parseVariantReply(decodeOne(encodeVariantReply(reply)), back), LmsError::None);
    EXPECT_FALSE(back.success);
    EXPECT_EQ(back.variant.angle, v.angle);
    EXPECT_EQ(back.variant.resolution, v.resolution);
    EXPECT_EQ(back.status, 0x12);
  }
  EXPECT_EQ(lmsValueCount({180, 50}), 361);
  EXPECT_EQ(lmsValueCount({180, 100}), 181);
  EXPECT_EQ(lmsValueCount({100, 25}), 401);
  EXPECT_THROW(encodeVariantRequest({90, 50}), std::invalid_argument);
  EXPECT_THROW(encodeVariantRequest({180, 30}), std::invalid_argument);
  LmsTelegram odd = decodeOne(encodeVariantRequest({180, 50}));
  odd.data[0] = 90;
  LmsVariant parsed;
  EXPECT_EQ(parseVariantRequest(odd, parsed), LmsError::BadValue);
}

TEST(Lms2xxCodec, ConfigurationRequestPutsTheBlocksAtTheListingsOffsets)
{
  LmsConfiguration c = LmsConfiguration::defaults();
  EXPECT_FALSE(c.getRealtimeIndices());
  EXPECT_EQ(c.getUnit(), 1);
  c.setBlanking(0x1234);
  c.configureForStreaming(LmsMeasuringMode::FieldsAB16m);
  EXPECT_TRUE(c.getRealtimeIndices());
  const Bytes t = encodeConfigurationRequest(c);
  ASSERT_EQ(t.size(), 35u + 6u);
  EXPECT_EQ(t[2], 0x23); // length: command + 34 bytes
  EXPECT_EQ(t[4], 0x77);
  EXPECT_EQ(t[5], 0x34); // block A blanking, low byte (payload[1])
  EXPECT_EQ(t[6], 0x12);
  EXPECT_EQ(t[9], 0x02);  // block C availability: bit 1 = real-time indices (payload[5])
  EXPECT_EQ(t[10], 0x04); // block D measuring mode (payload[6])
  EXPECT_EQ(t[11], 0x01); // block E unit mm (payload[7])
  LmsConfiguration back;
  ASSERT_EQ(parseConfigurationRequest(decodeOne(t), back), LmsError::None);
  EXPECT_EQ(back, c);
  c.setRealtimeIndices(false);
  EXPECT_FALSE(c.getRealtimeIndices());
  EXPECT_EQ(c.getMeasuringMode(), 0x04);
  EXPECT_EQ(c.getBlanking(), 0x1234);
}

TEST(Lms2xxCodec, ConfigurationRepliesRoundTrip)
{
  LmsConfiguration c = LmsConfiguration::defaults();
  c.configureForStreaming();
  LmsConfigurationReply reply{true, c, 0x10};
  const Bytes f7 = encodeConfigurationReply(reply);
  EXPECT_EQ(f7[2], 0x25); // command, accepted byte, 34 bytes, status
  LmsConfigurationReply back;
  back.accepted = false;
  ASSERT_EQ(parseConfigurationReply(decodeOne(f7), back), LmsError::None);
  EXPECT_TRUE(back.accepted);
  EXPECT_EQ(back.configuration, c);
  EXPECT_EQ(back.status, 0x10);

  const Bytes f4 = encodeReadConfigurationReply(c, 0x11);
  EXPECT_EQ(f4[2], 0x24); // as the listing's F4h example: 02 80 24 00 F4 <34 bytes> 10 CRC
  EXPECT_EQ(f4[4], 0xF4);
  LmsConfiguration read_back;
  std::uint8_t status = 0;
  ASSERT_EQ(parseReadConfigurationReply(decodeOne(f4), read_back, status), LmsError::None);
  EXPECT_EQ(read_back, c);
  EXPECT_EQ(status, 0x11);
  EXPECT_EQ(parseConfigurationReply(decodeOne(f4), back), LmsError::WrongCommand);
  EXPECT_TRUE(isLmsRequest(decodeOne(encodeReadConfigurationRequest()), lms::kReadConfiguration));
}

TEST(Lms2xxCodec, StatusAndModeRepliesRoundTrip)
{
  LmsStatusReply status;
  status.software_version = "V02.30 ";
  status.operating_mode = lms::kModeContinuous;
  const Bytes b1 = encodeStatusReply(status);
  EXPECT_EQ(b1.size(), lms::kStatusDataSize + 2 + lms::kOverhead);
  LmsStatusReply back;
  ASSERT_EQ(parseStatusReply(decodeOne(b1), back), LmsError::None);
  EXPECT_EQ(back.software_version, "V02.30 ");
  EXPECT_EQ(back.operating_mode, lms::kModeContinuous);
  EXPECT_EQ(back.data.size(), lms::kStatusDataSize);
  EXPECT_EQ(back.status, lms::kStatusOk);
  EXPECT_EQ(encodeStatusReply(back), b1); // a parsed reply re-encodes byte for byte
  EXPECT_TRUE(isLmsRequest(decodeOne(encodeStatusRequest()), lms::kStatus));

  LmsOperatingModeReply mode;
  ASSERT_EQ(parseOperatingModeReply(decodeOne(encodeOperatingModeReply({false, 0x13})), mode), LmsError::None);
  EXPECT_FALSE(mode.success);
  EXPECT_EQ(mode.status, 0x13);
  LmsTelegram bad = decodeOne(encodeOperatingModeReply({true, 0x10}));
  bad.data[0] = 7;
  EXPECT_EQ(parseOperatingModeReply(bad, mode), LmsError::BadValue);
  bad.data.pop_back();
  EXPECT_EQ(parseOperatingModeReply(bad, mode), LmsError::WrongSize);
  std::uint8_t s = 0;
  EXPECT_TRUE(lmsReplyStatus(decodeOne(encodeIncorrectCommandReply(0x14)), s));
  EXPECT_EQ(s, 0x14);
  EXPECT_STREQ(lmsErrorString(LmsError::BadCrc), "bad CRC");
}
