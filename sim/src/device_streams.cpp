// SPDX-License-Identifier: BSD-3-Clause
// Device byte streams of the simulator: LMS200 B0 telegrams and the tilt DSP's CAN frames (TILT_UNIT.md).
#include <roomscan/sim/device_streams.h>

#include <roomscan/cloud_io.h>
#include <roomscan/exceptions.h>
#include <roomscan/io/tilt_can_codec.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace roomscan {

namespace {

[[noreturn]] void
invalidParam(const char* field, const std::string& value, const char* range)
{
  throw std::invalid_argument(std::string("roomscan::DeviceStreamParams::") + field + " = " + value +
                              " is out of range (valid: " + range + ")");
}

/** The replies an LMS sends to the grabber's start-up requests. */
std::vector<std::uint8_t>
startupReplies()
{
  LmsConfiguration config = LmsConfiguration::defaults();
  config.configureForStreaming();
  const std::vector<std::vector<std::uint8_t>> requests = {
    encodeVariantRequest(LmsVariant{180, 50}), encodeInstallationModeRequest(), encodeReadConfigurationRequest(),
    encodeConfigurationRequest(config),        encodeBaudRateRequest(500000),   encodeContinuousModeRequest()};
  std::vector<std::uint8_t> out;
  for (const auto& r : requests) {
    LmsTelegram t;
    decodeLmsTelegram(r.data(), r.size(), t);
    const auto answer = simulatedLmsAnswer(t);
    out.insert(out.end(), answer.begin(), answer.end());
  }
  return out;
}

} // namespace

void
DeviceStreamParams::validate() const
{
  if (sweeps < 1 || sweeps > 100000)
    invalidParam("sweeps", std::to_string(sweeps), "1 .. 100000");
  if (tail_measurements < 1 || tail_measurements > 1000)
    invalidParam("tail_measurements", std::to_string(tail_measurements), "1 .. 1000");
  if (can_base_id > 0x7FC)
    invalidParam("can_base_id", std::to_string(can_base_id), "0 .. 0x7FC");
  if (baud != 9600 && baud != 19200 && baud != 38400 && baud != 500000)
    invalidParam("baud", std::to_string(baud), "9600, 19200, 38400, 500000");
  if (!(epoch >= 0.0) || epoch > 4e9)
    invalidParam("epoch", std::to_string(epoch), "0 .. 4e9 s");
}

DeviceStreams
makeDeviceStreams(const VirtualTiltScanner& scanner, const DeviceStreamParams& params)
{
  params.validate();
  const ScannerModel& sc = scanner.params().scanner;
  if (sc.name != "lms200" || sc.beams() != 361)
    throw std::invalid_argument("roomscan::makeDeviceStreams: device streams exist only for the LMS200 at 180 deg / "
                                "0.5 deg (361 values); the scanner is '" +
                                sc.name + "' with " + std::to_string(sc.beams()) + " beams");
  const double T2 = sc.measurementDuration();
  const std::int64_t last_turn = scanner.turnMeasurement(params.sweeps);
  const std::int64_t M = last_turn + params.tail_measurements;
  const SimulatedSweep run = scanner.simulateRange(0, M);
  const int W = static_cast<int>(run.cloud.width);
  const double byte_time = 10.0 / params.baud; // 8N1
  const TiltCanCodec codec(TiltCanCodec::Params{params.can_base_id});
  const auto epoch_ns = static_cast<std::int64_t>(std::llround(params.epoch * 1e6)) * 1000;
  const auto stamp = [&](double t) { return epoch_ns + static_cast<std::int64_t>(std::llround(t * 1e9)); };
  const auto clock = [](double t) { return static_cast<std::uint16_t>(std::llround(t * 1000.0) & 0xFFFF); };

  DeviceStreams out;
  out.measurements = M;
  if (params.startup_replies)
    out.serial = startupReplies();
  out.startup_bytes = out.serial.size();
  out.serial.reserve(out.serial.size() + static_cast<std::size_t>(M) * kLms361TelegramBytes);
  std::vector<std::uint16_t> words(W);
  for (std::int64_t m = 0; m < M; ++m) {
    for (int j = 0; j < W; ++j) {
      const double r = run.cloud[static_cast<std::size_t>(m) * W + j].range;
      words[j] = lmsDistanceWord(r, LmsUnit::Millimetre, LmsMeasuringMode::FieldsAndDazzle8m);
    }
    out.telegram_offset.push_back(out.serial.size());
    out.telegram_time.push_back((m + 1) * T2);
    appendB0(out.serial, words.data(), words.size(), LmsUnit::Millimetre, true,
             static_cast<std::uint8_t>((2 * m) & 0xFF), static_cast<std::uint8_t>(m & 0xFF));
  }
  const std::size_t telegram_bytes =
    out.telegram_offset.size() > 1 ? out.telegram_offset[1] - out.telegram_offset[0] : kLms361TelegramBytes;

  const double speed_deg_s = scanner.ticksPerMeasurement() * VirtualTiltScanner::kTickDeg / T2;
  const auto status = [&](double t, int direction) {
    TiltStatus st;
    st.state = TiltState::Sweeping;
    st.speed = static_cast<std::int16_t>(std::lround(direction * speed_deg_s * 100.0));
    out.can.push_back({codec.encode(st), stamp(t)});
  };
  status(0.0, scanner.directionOfMeasurement(0));
  for (int k = 0;; ++k) {
    const std::int64_t b = scanner.turnMeasurement(k);
    if (b >= M)
      break;
    out.turn_boundaries.push_back(b);
    if (b < 1)
      continue;
    TurnEvent turn;
    turn.telegram_index = static_cast<std::uint8_t>((b - 1) & 0xFF);
    turn.increasing = scanner.directionOfMeasurement(b) > 0;
    turn.encoder_ticks = scanner.ticksAtMeasurement(b);
    turn.dsp_clock = clock(b * T2);
    out.can.push_back({codec.encode(turn), stamp(b * T2)});
    status(b * T2 + 1e-6, scanner.directionOfMeasurement(b));
  }
  for (std::int64_t m = 0; m < M; ++m) {
    AngleTag tag;
    tag.telegram_index = static_cast<std::uint8_t>(m & 0xFF);
    tag.increasing = scanner.directionOfMeasurement(m) > 0;
    tag.moving = true;
    tag.encoder_ticks = scanner.ticksAtMeasurement(m);
    tag.dsp_clock = clock(m * T2);
    out.can.push_back({codec.encode(tag), stamp(m * T2 + T2 + telegram_bytes * byte_time)});
  }
  std::stable_sort(out.can.begin(), out.can.end(),
                   [](const TimedCanFrame& a, const TimedCanFrame& b) { return a.timestamp_ns < b.timestamp_ns; });
  out.first_full = out.turn_boundaries.empty() ? 0 : out.turn_boundaries.front();
  return out;
}

void
writeDeviceRecording(const DeviceStreams& streams, const std::string& dir, const std::string& interface)
{
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec)
    throw IOError("roomscan::writeDeviceRecording: cannot create directory '" + dir + "': " + ec.message());
  writeFileAtomic(dir + "/serial.bin", std::string(streams.serial.begin(), streams.serial.end()));
  std::string log;
  log.reserve(streams.can.size() * 44);
  for (const auto& f : streams.can) {
    CandumpRecord r;
    r.timestamp_ns = f.timestamp_ns;
    r.interface = interface;
    r.frame = f.frame;
    log += formatCandumpLine(r);
    log += '\n';
  }
  writeFileAtomic(dir + "/can.log", log);
}

bool
pushDeviceStreams(const DeviceStreams& streams, ByteSink& serial, CanFrameSink& can, const std::atomic<bool>* stop,
                  TransportTimeout timeout)
{
  const auto stopped = [stop] { return stop != nullptr && stop->load(); };
  if (streams.startup_bytes > 0 &&
      serial.write(streams.serial.data(), streams.startup_bytes, timeout) < streams.startup_bytes)
    return false;
  const std::int64_t epoch_ns = streams.can.empty() ? 0 : streams.can.front().timestamp_ns;
  std::size_t f = 0;
  const std::size_t M = streams.telegram_offset.size();
  for (std::size_t m = 0; m <= M; ++m) {
    // CAN frames due before this telegram starts.
    const double t_tel = m < M ? streams.telegram_time[m] : 1e300;
    while (f < streams.can.size() && (streams.can[f].timestamp_ns - epoch_ns) * 1e-9 < t_tel) {
      if (stopped() || !can.write(streams.can[f].frame, timeout))
        return false;
      ++f;
    }
    if (m == M)
      break;
    const std::size_t begin = streams.telegram_offset[m];
    const std::size_t end = m + 1 < M ? streams.telegram_offset[m + 1] : streams.serial.size();
    if (stopped() || serial.write(streams.serial.data() + begin, end - begin, timeout) < end - begin)
      return false;
  }
  return true;
}

std::vector<std::uint8_t>
simulatedLmsAnswer(const LmsTelegram& request)
{
  std::vector<std::uint8_t> out{lms::kAck};
  std::vector<std::uint8_t> reply;
  LmsVariant variant;
  LmsConfiguration config;
  LmsOperatingModeRequest mode;
  if (request.command == lms::kVariant && parseVariantRequest(request, variant) == LmsError::None) {
    LmsVariantReply r;
    r.variant = variant;
    reply = encodeVariantReply(r);
  } else if (request.command == lms::kOperatingMode && parseOperatingModeRequest(request, mode) == LmsError::None) {
    reply = encodeOperatingModeReply(LmsOperatingModeReply{});
  } else if (isLmsRequest(request, lms::kReadConfiguration)) {
    reply = encodeReadConfigurationReply(LmsConfiguration::defaults());
  } else if (request.command == lms::kConfiguration && parseConfigurationRequest(request, config) == LmsError::None) {
    LmsConfigurationReply r;
    r.configuration = config;
    reply = encodeConfigurationReply(r);
  } else if (isLmsRequest(request, lms::kStatus)) {
    reply = encodeStatusReply(LmsStatusReply{});
  } else if (isLmsRequest(request, lms::kReset)) {
    reply = encodeResetReply();
  } else {
    reply = encodeIncorrectCommandReply();
  }
  out.insert(out.end(), reply.begin(), reply.end());
  return out;
}

} // namespace roomscan
