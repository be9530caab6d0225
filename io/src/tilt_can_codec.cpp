// SPDX-License-Identifier: BSD-3-Clause
// Tilt unit CAN frames and candump log lines.
#include <roomscan/io/tilt_can_codec.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace roomscan {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::uint8_t kFlagIncreasing = 0x01;
constexpr std::uint8_t kFlagMoving = 0x02;
constexpr std::uint8_t kFlagEncoderFault = 0x80;

void
putLe32(std::uint8_t* p, std::int32_t value)
{
  const auto u = static_cast<std::uint32_t>(value);
  p[0] = static_cast<std::uint8_t>(u & 0xFF);
  p[1] = static_cast<std::uint8_t>((u >> 8) & 0xFF);
  p[2] = static_cast<std::uint8_t>((u >> 16) & 0xFF);
  p[3] = static_cast<std::uint8_t>(u >> 24);
}

std::int32_t
getLe32(const std::uint8_t* p)
{
  const std::uint32_t u = static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
                          (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
  return static_cast<std::int32_t>(u); // two's complement (well defined since C++20, universal in practice)
}

void
putLe16(std::uint8_t* p, std::uint16_t value)
{
  p[0] = static_cast<std::uint8_t>(value & 0xFF);
  p[1] = static_cast<std::uint8_t>(value >> 8);
}

std::uint16_t
getLe16(const std::uint8_t* p)
{
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}

int
hexValue(char c)
{
  if (c >= '0' && c <= '9')
    return c - '0';
  if (c >= 'A' && c <= 'F')
    return c - 'A' + 10;
  if (c >= 'a' && c <= 'f')
    return c - 'a' + 10;
  return -1;
}

bool
isSpace(char c)
{
  return c == ' ' || c == '\t';
}

CandumpError
parseFrame(const std::string& token, CanFrame& frame)
{
  if (token.find(':') != std::string::npos)
    return CandumpError::Unsupported; // CAN XL
  const std::size_t hash = token.find('#');
  if (hash == std::string::npos)
    return CandumpError::BadId;
  std::uint32_t id = 0;
  for (std::size_t i = 0; i < hash; ++i) {
    const int v = hexValue(token[i]);
    if (v < 0)
      return CandumpError::BadId;
    id = (id << 4) | static_cast<std::uint32_t>(v);
  }
  if (hash == 3) {
    if (id > kCanSffMask)
      return CandumpError::BadId;
  } else if (hash == 8) {
    if (id & kCanErrFlag) {
      if (id > (kCanErrFlag | kCanEffMask))
        return CandumpError::BadId;
    } else if (id > kCanEffMask) {
      return CandumpError::BadId;
    } else {
      id |= kCanEffFlag;
    }
  } else {
    return CandumpError::BadId;
  }
  frame = CanFrame{};
  std::size_t i = hash + 1;
  if (i < token.size() && token[i] == '#')
    return CandumpError::Unsupported; // CAN FD
  if (i < token.size() && (token[i] == 'R' || token[i] == 'r')) {
    frame.id = id | kCanRtrFlag;
    ++i;
    if (i < token.size()) {
      const int len = hexValue(token[i]);
      if (len < 0 || len > 8 || i + 1 != token.size())
        return CandumpError::BadData;
      frame.dlc = static_cast<std::uint8_t>(len);
    }
    return CandumpError::None;
  }
  frame.id = id;
  std::size_t count = 0;
  while (i < token.size()) {
    if (token[i] == '.') { // optional separator between bytes
      if (count == 0 || i + 1 >= token.size() || token[i + 1] == '.')
        return CandumpError::BadData;
      ++i;
      continue;
    }
    if (token[i] == '_') { // "_X": len8_dlc of a frame with 8 bytes; accepted, not kept
      if (count != 8 || i + 2 != token.size() || hexValue(token[i + 1]) < 9)
        return CandumpError::BadData;
      break;
    }
    if (i + 1 >= token.size())
      return CandumpError::BadData;
    const int hi = hexValue(token[i]);
    const int lo = hexValue(token[i + 1]);
    if (hi < 0 || lo < 0 || count >= 8)
      return CandumpError::BadData;
    frame.data[count++] = static_cast<std::uint8_t>((hi << 4) | lo);
    i += 2;
  }
  frame.dlc = static_cast<std::uint8_t>(count);
  return CandumpError::None;
}

} // namespace

bool
AngleTag::operator==(const AngleTag& o) const
{
  return telegram_index == o.telegram_index && increasing == o.increasing && moving == o.moving &&
         encoder_fault == o.encoder_fault && encoder_ticks == o.encoder_ticks && dsp_clock == o.dsp_clock;
}

bool
TurnEvent::operator==(const TurnEvent& o) const
{
  return telegram_index == o.telegram_index && increasing == o.increasing && encoder_ticks == o.encoder_ticks &&
         dsp_clock == o.dsp_clock;
}

bool
TiltStatus::operator==(const TiltStatus& o) const
{
  return state == o.state && speed == o.speed;
}

double
tiltTicksToRadians(std::int32_t ticks)
{
  return ticks * (kTiltTickDegrees * kPi / 180.0);
}

std::int32_t
tiltRadiansToTicks(double radians)
{
  const double ticks = std::round(radians * (180.0 / kPi) / kTiltTickDegrees);
  if (!(ticks > std::numeric_limits<std::int32_t>::min()))
    return std::numeric_limits<std::int32_t>::min(); // also NaN
  if (ticks >= std::numeric_limits<std::int32_t>::max())
    return std::numeric_limits<std::int32_t>::max();
  return static_cast<std::int32_t>(ticks);
}

double
tiltSpeedToRadiansPerSecond(std::int16_t centidegrees_per_second)
{
  return centidegrees_per_second * (0.01 * kPi / 180.0);
}

const char*
tiltCanErrorString(TiltCanError error)
{
  switch (error) {
    case TiltCanError::None:
      return "ok";
    case TiltCanError::UnknownId:
      return "not a tilt unit frame";
    case TiltCanError::WrongDlc:
      return "wrong data length for this frame";
    case TiltCanError::BadValue:
      return "field value out of range";
  }
  return "unknown error";
}

void
TiltCanCodec::Params::validate() const
{
  if (base_id > kCanSffMask - 3)
    throw std::invalid_argument("roomscan::TiltCanCodec::Params::base_id is " + std::to_string(base_id) +
                                "; valid: 0..2044 (0x7FC), so that base+3 is an 11-bit identifier");
}

TiltCanCodec::TiltCanCodec() : TiltCanCodec(Params{}) {}

TiltCanCodec::TiltCanCodec(const Params& params)
{
  setParams(params);
}

void
TiltCanCodec::setParams(const Params& params)
{
  params.validate();
  params_ = params;
}

CanFrame
TiltCanCodec::encode(const AngleTag& tag) const
{
  CanFrame f;
  f.id = angleTagId();
  f.dlc = 8;
  f.data[0] = tag.telegram_index;
  f.data[1] = static_cast<std::uint8_t>((tag.increasing ? kFlagIncreasing : 0) | (tag.moving ? kFlagMoving : 0) |
                                        (tag.encoder_fault ? kFlagEncoderFault : 0));
  putLe32(&f.data[2], tag.encoder_ticks);
  putLe16(&f.data[6], tag.dsp_clock);
  return f;
}

CanFrame
TiltCanCodec::encode(const TurnEvent& turn) const
{
  CanFrame f;
  f.id = turnId();
  f.dlc = 8;
  f.data[0] = turn.telegram_index;
  f.data[1] = turn.increasing ? 1 : 0;
  putLe32(&f.data[2], turn.encoder_ticks);
  putLe16(&f.data[6], turn.dsp_clock);
  return f;
}

CanFrame
TiltCanCodec::encode(const TiltStatus& status) const
{
  CanFrame f;
  f.id = statusId();
  f.dlc = 4;
  f.data[0] = static_cast<std::uint8_t>(status.state);
  f.data[1] = 0;
  putLe16(&f.data[2], static_cast<std::uint16_t>(status.speed));
  return f;
}

CanFrame
TiltCanCodec::encode(const TiltCanMessage& message) const
{
  return std::visit([this](const auto& m) { return encode(m); }, message);
}

TiltCanError
TiltCanCodec::decode(const CanFrame& frame, TiltCanMessage& message) const
{
  if (frame.id & (kCanEffFlag | kCanRtrFlag | kCanErrFlag))
    return TiltCanError::UnknownId;
  const std::uint8_t* d = frame.data.data();
  if (frame.id == angleTagId()) {
    if (frame.dlc != 8)
      return TiltCanError::WrongDlc;
    AngleTag tag;
    tag.telegram_index = d[0];
    tag.increasing = (d[1] & kFlagIncreasing) != 0;
    tag.moving = (d[1] & kFlagMoving) != 0;
    tag.encoder_fault = (d[1] & kFlagEncoderFault) != 0;
    tag.encoder_ticks = getLe32(d + 2);
    tag.dsp_clock = getLe16(d + 6);
    message = tag;
    return TiltCanError::None;
  }
  if (frame.id == turnId()) {
    if (frame.dlc != 8)
      return TiltCanError::WrongDlc;
    if (d[1] > 1)
      return TiltCanError::BadValue;
    TurnEvent turn;
    turn.telegram_index = d[0];
    turn.increasing = d[1] == 1;
    turn.encoder_ticks = getLe32(d + 2);
    turn.dsp_clock = getLe16(d + 6);
    message = turn;
    return TiltCanError::None;
  }
  if (frame.id == statusId()) {
    if (frame.dlc != 4)
      return TiltCanError::WrongDlc;
    if (d[0] > static_cast<std::uint8_t>(TiltState::Fault))
      return TiltCanError::BadValue;
    TiltStatus status;
    status.state = static_cast<TiltState>(d[0]);
    status.speed = static_cast<std::int16_t>(getLe16(d + 2));
    message = status;
    return TiltCanError::None;
  }
  return TiltCanError::UnknownId;
}

// --- candump ----------------------------------------------------------------------------------

const char*
candumpErrorString(CandumpError error)
{
  switch (error) {
    case CandumpError::None:
      return "ok";
    case CandumpError::NotAFrame:
      return "not a frame line";
    case CandumpError::BadTimestamp:
      return "bad timestamp, expected (seconds.microseconds)";
    case CandumpError::BadInterface:
      return "missing interface name";
    case CandumpError::BadId:
      return "bad identifier, expected 3 or 8 hex digits and '#'";
    case CandumpError::BadData:
      return "bad data bytes";
    case CandumpError::Unsupported:
      return "CAN FD/XL frames are not supported";
    case CandumpError::TrailingText:
      return "unexpected text after the frame";
  }
  return "unknown error";
}

std::string
formatCandumpLine(const CandumpRecord& record)
{
  const std::int64_t ns = std::max<std::int64_t>(record.timestamp_ns, 0);
  const auto seconds = static_cast<unsigned long long>(ns / 1000000000);
  const auto micros = static_cast<unsigned long long>((ns % 1000000000) / 1000);
  char head[48];
  std::snprintf(head, sizeof(head), "(%010llu.%06llu) ", seconds, micros);
  std::string line(head);
  line += record.interface;
  line += ' ';
  const CanFrame& f = record.frame;
  char id[16];
  if (f.id & kCanErrFlag)
    std::snprintf(id, sizeof(id), "%08X#", static_cast<unsigned>(f.id & (kCanErrFlag | kCanEffMask)));
  else if (f.id & kCanEffFlag)
    std::snprintf(id, sizeof(id), "%08X#", static_cast<unsigned>(f.id & kCanEffMask));
  else
    std::snprintf(id, sizeof(id), "%03X#", static_cast<unsigned>(f.id & kCanSffMask));
  line += id;
  const unsigned dlc = std::min<unsigned>(f.dlc, 8);
  static const char kHex[] = "0123456789ABCDEF";
  if (f.id & kCanRtrFlag) {
    line += 'R';
    if (dlc > 0)
      line += kHex[dlc];
    return line;
  }
  for (unsigned i = 0; i < dlc; ++i) {
    line += kHex[f.data[i] >> 4];
    line += kHex[f.data[i] & 0xF];
  }
  return line;
}

CandumpError
parseCandumpLine(const std::string& line, CandumpRecord& record)
{
  std::size_t end = line.size();
  while (end > 0 && (line[end - 1] == '\n' || line[end - 1] == '\r' || isSpace(line[end - 1])))
    --end;
  if (end == 0 || line[0] != '(')
    return CandumpError::NotAFrame;

  // (seconds.fraction)
  std::size_t i = 1;
  std::int64_t seconds = 0;
  std::size_t digits = 0;
  while (i < end && line[i] >= '0' && line[i] <= '9') {
    if (++digits > 10)
      return CandumpError::BadTimestamp;
    seconds = seconds * 10 + (line[i] - '0');
    ++i;
  }
  if (digits == 0 || i >= end || line[i] != '.')
    return CandumpError::BadTimestamp;
  ++i;
  std::int64_t fraction = 0;
  std::size_t fraction_digits = 0;
  while (i < end && line[i] >= '0' && line[i] <= '9') {
    if (++fraction_digits > 9)
      return CandumpError::BadTimestamp;
    fraction = fraction * 10 + (line[i] - '0');
    ++i;
  }
  if ((fraction_digits != 6 && fraction_digits != 9) || i >= end || line[i] != ')')
    return CandumpError::BadTimestamp;
  ++i;
  const std::int64_t fraction_ns = fraction_digits == 6 ? fraction * 1000 : fraction;
  if (seconds > std::numeric_limits<std::int64_t>::max() / 1000000000 - 1)
    return CandumpError::BadTimestamp;

  // interface
  if (i >= end || !isSpace(line[i]))
    return CandumpError::BadInterface;
  while (i < end && isSpace(line[i]))
    ++i;
  const std::size_t iface_begin = i;
  while (i < end && !isSpace(line[i]))
    ++i;
  if (i == iface_begin || i >= end)
    return i == iface_begin ? CandumpError::BadInterface : CandumpError::BadId;
  const std::size_t iface_end = i;

  // frame
  while (i < end && isSpace(line[i]))
    ++i;
  const std::size_t frame_begin = i;
  while (i < end && !isSpace(line[i]))
    ++i;
  if (i == frame_begin)
    return CandumpError::BadId;
  CanFrame frame;
  const CandumpError error = parseFrame(line.substr(frame_begin, i - frame_begin), frame);
  if (error != CandumpError::None)
    return error;

  // optional direction marker
  while (i < end && isSpace(line[i]))
    ++i;
  if (i < end) {
    if (!(i + 1 == end && (line[i] == 'R' || line[i] == 'T')))
      return CandumpError::TrailingText;
  }

  record.timestamp_ns = seconds * 1000000000 + fraction_ns;
  record.interface.assign(line, iface_begin, iface_end - iface_begin);
  record.frame = frame;
  return CandumpError::None;
}

} // namespace roomscan
