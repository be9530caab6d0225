// SPDX-License-Identifier: BSD-3-Clause
// SICK LMS2xx telegram codec: CRC16, framing, incremental decoder, B0 values, requests and replies.
#include <roomscan/io/lms2xx_codec.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <stdexcept>

namespace roomscan {

namespace {

constexpr std::uint16_t kCrcPolynomial = 0x8005;
constexpr std::size_t kCompactThreshold = 1 << 16; ///< consumed bytes before the buffer is compacted [bytes]

inline std::uint16_t
readLe16(const std::uint8_t* p)
{
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}

inline void
pushLe16(std::vector<std::uint8_t>& out, std::uint16_t value)
{
  out.push_back(static_cast<std::uint8_t>(value & 0xFF));
  out.push_back(static_cast<std::uint8_t>(value >> 8));
}

/** Writes STX, address, length (to be patched), command; returns the offset of the STX. */
std::size_t
beginTelegram(std::vector<std::uint8_t>& out, std::uint8_t address, std::uint8_t command)
{
  const std::size_t start = out.size();
  out.push_back(lms::kStx);
  out.push_back(address);
  out.push_back(0);
  out.push_back(0);
  out.push_back(command);
  return start;
}

/** Patches the length field and appends the CRC of the telegram starting at start. */
void
finishTelegram(std::vector<std::uint8_t>& out, std::size_t start)
{
  const std::size_t length = out.size() - start - 4; // command + data
  if (length > 0xFFFF)
    throw std::invalid_argument("roomscan::encodeLmsTelegram: data of " + std::to_string(length - 1) +
                                " bytes does not fit the 16-bit length field (at most 65534)");
  out[start + 2] = static_cast<std::uint8_t>(length & 0xFF);
  out[start + 3] = static_cast<std::uint8_t>(length >> 8);
  pushLe16(out, lmsCrc16(out.data() + start, out.size() - start));
}

std::vector<std::uint8_t>
telegramOf(std::uint8_t address, std::uint8_t command, std::initializer_list<std::uint8_t> data)
{
  std::vector<std::uint8_t> out;
  out.reserve(data.size() + 1 + lms::kOverhead);
  const std::size_t start = beginTelegram(out, address, command);
  out.insert(out.end(), data.begin(), data.end());
  finishTelegram(out, start);
  return out;
}

bool
validVariant(const LmsVariant& v)
{
  return (v.angle == 100 || v.angle == 180) && (v.resolution == 25 || v.resolution == 50 || v.resolution == 100);
}

LmsError
expectReply(const LmsTelegram& telegram, std::uint8_t command, std::size_t size)
{
  if (telegram.command != command)
    return LmsError::WrongCommand;
  if (telegram.data.size() != size)
    return LmsError::WrongSize;
  return LmsError::None;
}

} // namespace

const char*
lmsErrorString(LmsError error)
{
  switch (error) {
    case LmsError::None:
      return "ok";
    case LmsError::BadFrame:
      return "not a complete telegram";
    case LmsError::BadCrc:
      return "bad CRC";
    case LmsError::WrongCommand:
      return "unexpected command code";
    case LmsError::WrongSize:
      return "wrong data size for this command";
    case LmsError::LengthMismatch:
      return "value count disagrees with the telegram length";
    case LmsError::IndexMismatch:
      return "telegram length disagrees with the real-time index setting";
    case LmsError::ReservedUnit:
      return "reserved unit code in the count word";
    case LmsError::BadValue:
      return "field value not allowed by the telegram listing";
  }
  return "unknown error";
}

std::uint16_t
lmsCrc16(const std::uint8_t* data, std::size_t size)
{
  std::uint32_t crc = 0;
  std::uint32_t previous = 0;
  for (std::size_t i = 0; i < size; ++i) {
    const std::uint32_t current = data[i];
    const std::uint32_t feedback = (0u - (crc >> 15)) & kCrcPolynomial; // branch-free: bit 15 is random
    crc = ((crc << 1) & 0xFFFFu) ^ feedback;
    crc ^= current | (previous << 8);
    previous = current;
  }
  return static_cast<std::uint16_t>(crc);
}

std::vector<std::uint8_t>
encodeLmsTelegram(std::uint8_t address, std::uint8_t command, const std::vector<std::uint8_t>& data)
{
  std::vector<std::uint8_t> out;
  appendLmsTelegram(out, address, command, data.data(), data.size());
  return out;
}

void
appendLmsTelegram(std::vector<std::uint8_t>& out, std::uint8_t address, std::uint8_t command, const std::uint8_t* data,
                  std::size_t size)
{
  if (size > 0xFFFE)
    throw std::invalid_argument("roomscan::encodeLmsTelegram: data of " + std::to_string(size) +
                                " bytes does not fit the 16-bit length field (at most 65534)");
  out.reserve(out.size() + size + 1 + lms::kOverhead);
  const std::size_t start = beginTelegram(out, address, command);
  if (size > 0)
    out.insert(out.end(), data, data + size);
  finishTelegram(out, start);
}

LmsError
decodeLmsTelegram(const std::uint8_t* bytes, std::size_t size, LmsTelegram& telegram)
{
  if (bytes == nullptr || size < lms::kOverhead + 1 || bytes[0] != lms::kStx)
    return LmsError::BadFrame;
  const std::size_t length = readLe16(bytes + 2);
  if (length == 0 || length + lms::kOverhead != size)
    return LmsError::BadFrame;
  if (lmsCrc16(bytes, size - 2) != readLe16(bytes + size - 2))
    return LmsError::BadCrc;
  telegram.address = bytes[1];
  telegram.command = bytes[4];
  telegram.data.assign(bytes + 5, bytes + size - 2);
  return LmsError::None;
}

// --- Lms2xxCodec ------------------------------------------------------------------------------

void
Lms2xxCodec::Params::validate() const
{
  if (max_length < 1 || max_length > 0xFFFF)
    throw std::invalid_argument("roomscan::Lms2xxCodec::Params::max_length is " + std::to_string(max_length) +
                                "; valid: 1..65535 (the LMS2xx reply limit is 812)");
}

Lms2xxCodec::Lms2xxCodec() : Lms2xxCodec(Params{}) {}

Lms2xxCodec::Lms2xxCodec(const Params& params)
{
  setParams(params);
}

void
Lms2xxCodec::setParams(const Params& params)
{
  params.validate();
  params_ = params;
}

void
Lms2xxCodec::feed(const std::uint8_t* data, std::size_t size)
{
  if (pos_ == buffer_.size()) {
    buffer_.clear();
    pos_ = 0;
  } else if (pos_ >= kCompactThreshold && pos_ * 2 >= buffer_.size()) {
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(pos_));
    pos_ = 0;
  }
  if (size > 0 && data != nullptr) {
    buffer_.insert(buffer_.end(), data, data + size);
    end_of_stream_ = false;
  }
  stats_.bytes_fed += size;
}

std::size_t
Lms2xxCodec::feed(const std::uint8_t* data, std::size_t size, const std::function<void(const LmsEvent&)>& on_event)
{
  feed(data, size);
  LmsEvent event;
  std::size_t events = 0;
  while (next(event)) {
    ++events;
    if (on_event)
      on_event(event);
  }
  return events;
}

Lms2xxCodec::Candidate
Lms2xxCodec::matchTelegram(LmsEvent& event)
{
  const std::uint8_t* frame = buffer_.data() + pos_;
  const std::size_t available = buffer_.size() - pos_;
  if (available < 2)
    return Candidate::Incomplete;
  if (!params_.any_address && frame[1] != params_.address)
    return Candidate::Rejected;
  if (available < 4)
    return Candidate::Incomplete;
  const std::size_t length = readLe16(frame + 2);
  if (length == 0 || length > params_.max_length) {
    ++stats_.bad_lengths;
    return Candidate::Rejected;
  }
  const std::size_t total = length + lms::kOverhead;
  if (available < total)
    return Candidate::Incomplete;
  if (lmsCrc16(frame, total - 2) != readLe16(frame + total - 2)) {
    ++stats_.crc_failures;
    return Candidate::Rejected;
  }
  event.type = LmsEvent::Type::Telegram;
  event.telegram.address = frame[1];
  event.telegram.command = frame[4];
  event.telegram.data.assign(frame + 5, frame + total - 2);
  pos_ += total;
  ++stats_.telegrams_ok;
  stats_.telegram_bytes += total;
  return Candidate::Telegram;
}

bool
Lms2xxCodec::next(LmsEvent& event)
{
  while (pos_ < buffer_.size()) {
    const std::uint8_t byte = buffer_[pos_];
    if (byte == lms::kStx) {
      const Candidate candidate = matchTelegram(event);
      if (candidate == Candidate::Telegram)
        return true;
      if (candidate == Candidate::Incomplete && !end_of_stream_)
        return false; // wait for the rest of this candidate
      // Not a telegram here: drop only the STX; one may start inside the rejected (or waited-for) bytes.
      ++stats_.bytes_skipped;
      ++pos_;
      continue;
    }
    if (params_.report_handshake && (byte == lms::kAck || byte == lms::kNak)) {
      event.type = byte == lms::kAck ? LmsEvent::Type::Ack : LmsEvent::Type::Nak;
      event.telegram.data.clear();
      ++(byte == lms::kAck ? stats_.acks : stats_.naks);
      ++pos_;
      return true;
    }
    ++stats_.bytes_skipped;
    ++pos_;
  }
  return false;
}

void
Lms2xxCodec::dropPendingHeader()
{
  if (pos_ < buffer_.size() && buffer_[pos_] == lms::kStx) {
    ++stats_.bytes_skipped;
    ++pos_;
  }
}

void
Lms2xxCodec::reset()
{
  buffer_.clear();
  pos_ = 0;
  end_of_stream_ = false;
  stats_ = LmsDecoderStatistics{};
}

// --- B0 measured values -----------------------------------------------------------------------

bool
lmsMeasuringModeFromCode(std::uint8_t code, LmsMeasuringMode& mode)
{
  switch (code) {
    case 0x00:
    case 0x01:
    case 0x02:
    case 0x03:
    case 0x04:
    case 0x05:
    case 0x06:
    case 0x0F:
      mode = static_cast<LmsMeasuringMode>(code);
      return true;
    default:
      return false;
  }
}

int
lmsDistanceBits(LmsMeasuringMode mode)
{
  switch (mode) {
    case LmsMeasuringMode::FieldsAndDazzle8m:
    case LmsMeasuringMode::Reflector8Levels8m:
    case LmsMeasuringMode::FieldsABC8m:
      return 13;
    case LmsMeasuringMode::Reflector4Levels16m:
    case LmsMeasuringMode::FieldsAB16m:
      return 14;
    case LmsMeasuringMode::Reflector2Levels32m:
    case LmsMeasuringMode::FieldA32m:
    case LmsMeasuringMode::Immediate32m:
      return 15;
  }
  return 13;
}

std::uint16_t
lmsFirstErrorCode(LmsMeasuringMode mode)
{
  return static_cast<std::uint16_t>((1u << lmsDistanceBits(mode)) - 9u);
}

LmsRangeCode
lmsClassifyDistance(std::uint16_t distance, LmsMeasuringMode mode)
{
  const std::uint32_t top = (1u << lmsDistanceBits(mode)) - 1u; // xFFFh
  if (distance < lmsFirstErrorCode(mode))
    return LmsRangeCode::Valid;
  switch (top - distance) {
    case 0:
      return LmsRangeCode::NoReturn;
    case 1:
      return LmsRangeCode::Dazzle;
    case 2:
      return LmsRangeCode::Overflow;
    case 4:
      return LmsRangeCode::SnrTooSmall;
    case 5:
      return LmsRangeCode::ChannelError;
    case 8:
      return LmsRangeCode::OverRange;
    default:
      return LmsRangeCode::OtherError;
  }
}

double
lmsRangeMetres(std::uint16_t distance, LmsUnit unit, LmsMeasuringMode mode)
{
  if (distance >= lmsFirstErrorCode(mode))
    return std::numeric_limits<double>::quiet_NaN();
  return unit == LmsUnit::Centimetre ? distance * 0.01 : distance * 0.001;
}

std::uint16_t
lmsDistanceWord(double metres, LmsUnit unit, LmsMeasuringMode mode, std::uint8_t flags)
{
  const int bits = lmsDistanceBits(mode);
  const std::uint32_t top = (1u << bits) - 1u;
  const std::uint32_t first_error = lmsFirstErrorCode(mode);
  std::uint32_t distance = 0;
  if (std::isnan(metres)) {
    distance = top;
  } else if (metres > 0.0) {
    const double scaled = metres * (unit == LmsUnit::Centimetre ? 100.0 : 1000.0);
    distance = scaled >= first_error - 0.5 ? first_error : static_cast<std::uint32_t>(std::lround(scaled));
  }
  const std::uint32_t flag_bits = (static_cast<std::uint32_t>(flags) << bits) & 0xFFFFu;
  return static_cast<std::uint16_t>(distance | flag_bits);
}

LmsError
decodeB0Data(const std::uint8_t* data, std::size_t size, LmsMeasuringMode mode, bool with_indices,
             LmsMeasuredValues& out)
{
  if (data == nullptr || size < 3)
    return LmsError::LengthMismatch;
  const std::uint16_t count_word = readLe16(data);
  const std::size_t n = count_word & 0x3FFu;
  const std::size_t size_with = 2 * n + 5;
  const std::size_t size_without = 2 * n + 3;
  if (size != (with_indices ? size_with : size_without))
    return size == (with_indices ? size_without : size_with) ? LmsError::IndexMismatch : LmsError::LengthMismatch;
  const unsigned unit_bits = count_word >> 14;
  if (unit_bits > 1)
    return LmsError::ReservedUnit;

  out.count_word = count_word;
  out.partial_scan = static_cast<std::uint8_t>((count_word >> 11) & 0x3u);
  out.partial = (count_word & (1u << 13)) != 0;
  out.unit = static_cast<LmsUnit>(unit_bits);
  out.mode = mode;
  const int bits = lmsDistanceBits(mode);
  const std::uint16_t mask = static_cast<std::uint16_t>((1u << bits) - 1u);
  out.raw.resize(n);
  out.distance.resize(n);
  out.flags.resize(n);
  const std::uint8_t* values = data + 2;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint16_t word = readLe16(values + 2 * i);
    out.raw[i] = word;
    out.distance[i] = static_cast<std::uint16_t>(word & mask);
    out.flags[i] = static_cast<std::uint8_t>(word >> bits);
  }
  const std::uint8_t* tail = values + 2 * n;
  out.has_indices = with_indices;
  out.scan_index = with_indices ? tail[0] : 0;
  out.telegram_index = with_indices ? tail[1] : 0;
  out.status = tail[with_indices ? 2 : 0];
  return LmsError::None;
}

LmsError
decodeB0(const LmsTelegram& telegram, LmsMeasuringMode mode, bool with_indices, LmsMeasuredValues& out)
{
  if (telegram.command != lms::kMeasuredValuesReply)
    return LmsError::WrongCommand;
  return decodeB0Data(telegram.data.data(), telegram.data.size(), mode, with_indices, out);
}

void
appendB0(std::vector<std::uint8_t>& out, const std::uint16_t* values, std::size_t count, LmsUnit unit,
         bool with_indices, std::uint8_t scan_index, std::uint8_t telegram_index, std::uint8_t status, int partial_scan,
         std::uint8_t address)
{
  if (count > 0x3FF)
    throw std::invalid_argument("roomscan::encodeB0: " + std::to_string(count) +
                                " values do not fit the 10-bit count (at most 1023; an LMS sends at most 401)");
  if (partial_scan < -1 || partial_scan > 3)
    throw std::invalid_argument("roomscan::encodeB0: partial_scan is " + std::to_string(partial_scan) +
                                "; valid: -1 (complete scan) or 0..3 (x.00, x.25, x.50, x.75 deg)");
  std::uint32_t count_word = static_cast<std::uint32_t>(count) | (static_cast<std::uint32_t>(unit) << 14);
  if (partial_scan >= 0)
    count_word |= (1u << 13) | (static_cast<std::uint32_t>(partial_scan) << 11);
  out.reserve(out.size() + 2 * count + 12);
  const std::size_t start = beginTelegram(out, address, lms::kMeasuredValuesReply);
  pushLe16(out, static_cast<std::uint16_t>(count_word));
  for (std::size_t i = 0; i < count; ++i)
    pushLe16(out, values[i]);
  if (with_indices) {
    out.push_back(scan_index);
    out.push_back(telegram_index);
  }
  out.push_back(status);
  finishTelegram(out, start);
}

std::vector<std::uint8_t>
encodeB0(const std::vector<std::uint16_t>& values, LmsUnit unit, bool with_indices, std::uint8_t scan_index,
         std::uint8_t telegram_index, std::uint8_t status, int partial_scan, std::uint8_t address)
{
  std::vector<std::uint8_t> out;
  appendB0(out, values.data(), values.size(), unit, with_indices, scan_index, telegram_index, status, partial_scan,
           address);
  return out;
}

// --- requests ---------------------------------------------------------------------------------

std::vector<std::uint8_t>
encodeOperatingModeRequest(std::uint8_t mode, const std::vector<std::uint8_t>& parameters, std::uint8_t address)
{
  std::vector<std::uint8_t> data;
  data.reserve(parameters.size() + 1);
  data.push_back(mode);
  data.insert(data.end(), parameters.begin(), parameters.end());
  return encodeLmsTelegram(address, lms::kOperatingMode, data);
}

std::vector<std::uint8_t>
encodeInstallationModeRequest(const std::string& password, std::uint8_t address)
{
  if (password.size() != 8)
    throw std::invalid_argument("roomscan::encodeInstallationModeRequest: password has " +
                                std::to_string(password.size()) + " characters; valid: exactly 8 (default SICK_LMS)");
  return encodeOperatingModeRequest(lms::kModeInstallation, std::vector<std::uint8_t>(password.begin(), password.end()),
                                    address);
}

std::vector<std::uint8_t>
encodeContinuousModeRequest(std::uint8_t address)
{
  return encodeOperatingModeRequest(lms::kModeContinuous, {}, address);
}

std::vector<std::uint8_t>
encodeOnRequestModeRequest(std::uint8_t address)
{
  return encodeOperatingModeRequest(lms::kModeOnRequest, {}, address);
}

std::uint8_t
lmsBaudRateMode(int baud)
{
  switch (baud) {
    case 9600:
      return lms::kModeBaud9600;
    case 19200:
      return lms::kModeBaud19200;
    case 38400:
      return lms::kModeBaud38400;
    case 500000:
      return lms::kModeBaud500000;
    default:
      throw std::invalid_argument("roomscan::lmsBaudRateMode: baud rate " + std::to_string(baud) +
                                  " is not an LMS2xx rate; valid: 9600, 19200, 38400, 500000");
  }
}

int
lmsBaudRateFromMode(std::uint8_t mode)
{
  switch (mode) {
    case lms::kModeBaud9600:
      return 9600;
    case lms::kModeBaud19200:
      return 19200;
    case lms::kModeBaud38400:
      return 38400;
    case lms::kModeBaud500000:
      return 500000;
    default:
      return 0;
  }
}

std::vector<std::uint8_t>
encodeBaudRateRequest(int baud, std::uint8_t address)
{
  return encodeOperatingModeRequest(lmsBaudRateMode(baud), {}, address);
}

LmsError
parseOperatingModeRequest(const LmsTelegram& telegram, LmsOperatingModeRequest& request)
{
  if (telegram.command != lms::kOperatingMode)
    return LmsError::WrongCommand;
  if (telegram.data.empty())
    return LmsError::WrongSize;
  request.mode = telegram.data[0];
  request.parameters.assign(telegram.data.begin() + 1, telegram.data.end());
  return LmsError::None;
}

int
lmsValueCount(const LmsVariant& variant)
{
  if (variant.resolution == 0)
    return 0;
  return variant.angle * 100 / variant.resolution + 1;
}

std::vector<std::uint8_t>
encodeVariantRequest(const LmsVariant& variant, std::uint8_t address)
{
  if (!validVariant(variant))
    throw std::invalid_argument("roomscan::encodeVariantRequest: variant " + std::to_string(variant.angle) + " deg / " +
                                std::to_string(variant.resolution) +
                                " (1/100 deg); valid: angle 100 or 180, resolution 25, 50 or 100");
  return telegramOf(address, lms::kVariant,
                    {static_cast<std::uint8_t>(variant.angle & 0xFF), static_cast<std::uint8_t>(variant.angle >> 8),
                     static_cast<std::uint8_t>(variant.resolution & 0xFF),
                     static_cast<std::uint8_t>(variant.resolution >> 8)});
}

LmsError
parseVariantRequest(const LmsTelegram& telegram, LmsVariant& variant)
{
  const LmsError error = expectReply(telegram, lms::kVariant, 4);
  if (error != LmsError::None)
    return error;
  variant.angle = readLe16(telegram.data.data());
  variant.resolution = readLe16(telegram.data.data() + 2);
  return validVariant(variant) ? LmsError::None : LmsError::BadValue;
}

LmsConfiguration
LmsConfiguration::defaults()
{
  LmsConfiguration c;
  c.bytes[kUnitOffset] = static_cast<std::uint8_t>(LmsUnit::Millimetre);
  c.bytes[kMultipleEvaluationOffset] = 2;
  return c;
}

void
LmsConfiguration::setRealtimeIndices(bool on)
{
  if (on)
    bytes[kAvailabilityOffset] = static_cast<std::uint8_t>(bytes[kAvailabilityOffset] | kRealtimeIndicesBit);
  else
    bytes[kAvailabilityOffset] = static_cast<std::uint8_t>(bytes[kAvailabilityOffset] & ~kRealtimeIndicesBit);
}

std::uint16_t
LmsConfiguration::getBlanking() const
{
  return readLe16(bytes.data() + kBlankingOffset);
}

void
LmsConfiguration::setBlanking(std::uint16_t blanking)
{
  bytes[kBlankingOffset] = static_cast<std::uint8_t>(blanking & 0xFF);
  bytes[kBlankingOffset + 1] = static_cast<std::uint8_t>(blanking >> 8);
}

void
LmsConfiguration::configureForStreaming(LmsMeasuringMode mode)
{
  setRealtimeIndices(true);
  setMeasuringMode(mode);
  setUnit(LmsUnit::Millimetre);
}

std::vector<std::uint8_t>
encodeConfigurationRequest(const LmsConfiguration& configuration, std::uint8_t address)
{
  std::vector<std::uint8_t> out;
  appendLmsTelegram(out, address, lms::kConfiguration, configuration.bytes.data(), configuration.bytes.size());
  return out;
}

LmsError
parseConfigurationRequest(const LmsTelegram& telegram, LmsConfiguration& configuration)
{
  const LmsError error = expectReply(telegram, lms::kConfiguration, lms::kConfigurationSize);
  if (error != LmsError::None)
    return error;
  std::copy(telegram.data.begin(), telegram.data.end(), configuration.bytes.begin());
  return LmsError::None;
}

std::vector<std::uint8_t>
encodeReadConfigurationRequest(std::uint8_t address)
{
  return telegramOf(address, lms::kReadConfiguration, {});
}

std::vector<std::uint8_t>
encodeStatusRequest(std::uint8_t address)
{
  return telegramOf(address, lms::kStatus, {});
}

std::vector<std::uint8_t>
encodeScanRequest(std::uint8_t address)
{
  return telegramOf(address, lms::kRequestValues, {0x01});
}

std::vector<std::uint8_t>
encodeResetRequest(std::uint8_t address)
{
  return telegramOf(address, lms::kReset, {});
}

bool
isLmsRequest(const LmsTelegram& telegram, std::uint8_t command)
{
  return telegram.command == command && telegram.data.empty();
}

// --- replies ----------------------------------------------------------------------------------

std::vector<std::uint8_t>
encodeOperatingModeReply(const LmsOperatingModeReply& reply, std::uint8_t address)
{
  return telegramOf(address, lms::kOperatingModeReply,
                    {static_cast<std::uint8_t>(reply.success ? 0 : 1), reply.status});
}

LmsError
parseOperatingModeReply(const LmsTelegram& telegram, LmsOperatingModeReply& reply)
{
  const LmsError error = expectReply(telegram, lms::kOperatingModeReply, 2);
  if (error != LmsError::None)
    return error;
  if (telegram.data[0] > 1)
    return LmsError::BadValue;
  reply.success = telegram.data[0] == 0;
  reply.status = telegram.data[1];
  return LmsError::None;
}

std::vector<std::uint8_t>
encodeVariantReply(const LmsVariantReply& reply, std::uint8_t address)
{
  const LmsVariant& v = reply.variant;
  return telegramOf(address, lms::kVariantReply,
                    {static_cast<std::uint8_t>(reply.success ? 1 : 0), static_cast<std::uint8_t>(v.angle & 0xFF),
                     static_cast<std::uint8_t>(v.angle >> 8), static_cast<std::uint8_t>(v.resolution & 0xFF),
                     static_cast<std::uint8_t>(v.resolution >> 8), reply.status});
}

LmsError
parseVariantReply(const LmsTelegram& telegram, LmsVariantReply& reply)
{
  const LmsError error = expectReply(telegram, lms::kVariantReply, 6);
  if (error != LmsError::None)
    return error;
  if (telegram.data[0] > 1)
    return LmsError::BadValue;
  reply.success = telegram.data[0] == 1;
  reply.variant.angle = readLe16(telegram.data.data() + 1);
  reply.variant.resolution = readLe16(telegram.data.data() + 3);
  reply.status = telegram.data[5];
  return LmsError::None;
}

std::vector<std::uint8_t>
encodeConfigurationReply(const LmsConfigurationReply& reply, std::uint8_t address)
{
  std::vector<std::uint8_t> data;
  data.reserve(lms::kConfigurationSize + 2);
  data.push_back(reply.accepted ? 1 : 0);
  data.insert(data.end(), reply.configuration.bytes.begin(), reply.configuration.bytes.end());
  data.push_back(reply.status);
  return encodeLmsTelegram(address, lms::kConfigurationReply, data);
}

LmsError
parseConfigurationReply(const LmsTelegram& telegram, LmsConfigurationReply& reply)
{
  const LmsError error = expectReply(telegram, lms::kConfigurationReply, lms::kConfigurationSize + 2);
  if (error != LmsError::None)
    return error;
  if (telegram.data[0] > 1)
    return LmsError::BadValue;
  reply.accepted = telegram.data[0] == 1;
  std::copy(telegram.data.begin() + 1, telegram.data.begin() + 1 + lms::kConfigurationSize,
            reply.configuration.bytes.begin());
  reply.status = telegram.data.back();
  return LmsError::None;
}

std::vector<std::uint8_t>
encodeReadConfigurationReply(const LmsConfiguration& configuration, std::uint8_t status, std::uint8_t address)
{
  std::vector<std::uint8_t> data(configuration.bytes.begin(), configuration.bytes.end());
  data.push_back(status);
  return encodeLmsTelegram(address, lms::kReadConfigurationReply, data);
}

LmsError
parseReadConfigurationReply(const LmsTelegram& telegram, LmsConfiguration& configuration, std::uint8_t& status)
{
  const LmsError error = expectReply(telegram, lms::kReadConfigurationReply, lms::kConfigurationSize + 1);
  if (error != LmsError::None)
    return error;
  std::copy(telegram.data.begin(), telegram.data.begin() + lms::kConfigurationSize, configuration.bytes.begin());
  status = telegram.data.back();
  return LmsError::None;
}

std::vector<std::uint8_t>
encodeStatusReply(const LmsStatusReply& reply, std::uint8_t address)
{
  std::vector<std::uint8_t> data(lms::kStatusDataSize, 0);
  if (reply.data.size() == lms::kStatusDataSize)
    data = reply.data;
  for (std::size_t i = 0; i < 7; ++i)
    data[i] = i < reply.software_version.size() ? static_cast<std::uint8_t>(reply.software_version[i]) : ' ';
  data[7] = reply.operating_mode;
  data.push_back(reply.status);
  return encodeLmsTelegram(address, lms::kStatusReply, data);
}

LmsError
parseStatusReply(const LmsTelegram& telegram, LmsStatusReply& reply)
{
  if (telegram.command != lms::kStatusReply)
    return LmsError::WrongCommand;
  if (telegram.data.size() < 9)
    return LmsError::WrongSize;
  reply.software_version.assign(telegram.data.begin(), telegram.data.begin() + 7);
  reply.operating_mode = telegram.data[7];
  reply.data.assign(telegram.data.begin(), telegram.data.end() - 1);
  reply.status = telegram.data.back();
  return LmsError::None;
}

std::vector<std::uint8_t>
encodeIncorrectCommandReply(std::uint8_t status, std::uint8_t address)
{
  return telegramOf(address, lms::kIncorrectCommandReply, {status});
}

std::vector<std::uint8_t>
encodeResetReply(std::uint8_t status, std::uint8_t address)
{
  return telegramOf(address, lms::kResetReply, {status});
}

std::vector<std::uint8_t>
encodePowerOnReply(const std::string& text, std::uint8_t status, std::uint8_t address)
{
  std::vector<std::uint8_t> data(text.begin(), text.end());
  data.push_back(status);
  return encodeLmsTelegram(address, lms::kPowerOnReply, data);
}

bool
lmsReplyStatus(const LmsTelegram& telegram, std::uint8_t& status)
{
  if (telegram.data.empty())
    return false;
  status = telegram.data.back();
  return true;
}

} // namespace roomscan
