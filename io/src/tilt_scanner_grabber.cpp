// SPDX-License-Identifier: BSD-3-Clause
// TiltScannerGrabber: start-up sequence, reader thread (serial + CAN interleaved), assembler, signals.
#include <roomscan/io/tilt_scanner_grabber.h>

#include <roomscan/exceptions.h>
#include <roomscan/io/can_transports.h>
#include <roomscan/io/replay.h>
#include <roomscan/io/serial_port.h>

#include <pcl/console/print.h>

#include <chrono>
#include <deque>
#include <stdexcept>

namespace roomscan {

namespace {

using Clock = std::chrono::steady_clock;

std::int64_t
nowNs()
{
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
    .count();
}

[[noreturn]] void
invalidParam(const char* field, const std::string& value, const char* range)
{
  throw std::invalid_argument(std::string("roomscan::TiltScannerGrabber::Params::") + field + " = " + value +
                              " is out of range (valid: " + range + ")");
}

/** Signed distance of an 8-bit telegram index from an unwrapped one, -128 .. 127 [measurements]. */
std::int64_t
indexAhead(std::uint8_t index, std::int64_t from)
{
  const std::int64_t d = (static_cast<std::int64_t>(index) - from) & 0xFF;
  return d >= 128 ? d - 256 : d;
}

/** Recording replay: where the serial stream is [measurements], to hold the CAN frames back to it. Its index
  * is that of the newest decoded telegram plus the bytes consumed since, counted in telegrams of its size, so
  * lost telegrams advance it too. Before any telegram, the stream is taken to start with the first tag's
  * measurement. Compared mod 256, as the assembler pairs: by indices, not times, since a clock of decoded
  * telegrams lags after lost ones and candump may have started before the serial capture (tags held back by
  * time came after their telegrams had aged out, and those were dropped).
  */
class SerialClock
{
public:
  /** \param consumed bytes the decoder consumed, up to the end of this telegram */
  void onTelegram(std::uint8_t telegram_index, std::size_t size, std::uint64_t consumed)
  {
    const std::int64_t expected = started_ ? at(consumed) : telegram_index;
    index_ = expected + indexAhead(telegram_index, expected);
    consumed_at_ = consumed;
    size_ = size;
    started_ = true;
  }

  /** Whether a CAN frame may go to the assembler: ANGLE_TAG and TURN frames once the serial stream is less
    * than `lead` measurements behind their index; other frames at once. */
  bool admits(const TiltCanMessage& message, std::uint64_t consumed, std::int64_t lead)
  {
    std::uint8_t index = 0;
    if (const auto* tag = std::get_if<AngleTag>(&message))
      index = tag->telegram_index;
    else if (const auto* turn = std::get_if<TurnEvent>(&message))
      index = turn->telegram_index;
    else
      return true;
    if (!started_) {
      started_ = true;
      index_ = index;
    }
    return indexAhead(index, at(consumed)) < lead;
  }

private:
  std::int64_t at(std::uint64_t consumed) const
  {
    return index_ + static_cast<std::int64_t>((consumed - consumed_at_) / size_);
  }

  bool started_ = false;
  std::int64_t index_ = 0;        ///< unwrapped index of the measurement at consumed_at_
  std::uint64_t consumed_at_ = 0; ///< [bytes]
  std::uint64_t size_ = 734;      ///< bytes per measurement: the newest telegram's size (361 values, indices)
};

/** The start-up sequence's connection to the LMS. */
struct StartupLink
{
  ByteSource& in;
  ByteSink& out;
  Lms2xxCodec& codec;
  const TiltScannerGrabberParams& params;
  const std::string& device;
};

/** Sends a request and waits for ACK and the reply code. \throws DeviceError */
LmsTelegram
request(const StartupLink& link, const std::vector<std::uint8_t>& bytes, std::uint8_t reply_code, const char* what)
{
  const TiltScannerGrabberParams& params = link.params;
  const std::string& device = link.device;
  LmsEvent event;
  std::uint8_t buffer[1024];
  for (int attempt = 0; attempt < params.retries; ++attempt) {
    if (link.out.write(bytes.data(), bytes.size(), std::chrono::milliseconds(params.ack_timeout_ms)) < bytes.size())
      throw DeviceError("roomscan::TiltScannerGrabber::runStartupSequence: could not send " + std::string(what) +
                        " to " + device);
    bool acked = false, nak = false;
    auto deadline = Clock::now() + std::chrono::milliseconds(params.ack_timeout_ms);
    while (Clock::now() < deadline) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
      std::size_t n = 0;
      const ReadResult r = link.in.read(buffer, sizeof(buffer), n, std::max(left, std::chrono::milliseconds(1)));
      if (r == ReadResult::Interrupted || r == ReadResult::EndOfStream)
        throw DeviceError("roomscan::TiltScannerGrabber::runStartupSequence: " + std::string(readResultString(r)) +
                          " on " + device + " while waiting for the LMS to acknowledge " + what);
      if (r != ReadResult::Ok)
        continue;
      link.codec.feed(buffer, n);
      while (link.codec.next(event)) {
        if (!acked && event.type == LmsEvent::Type::Ack) {
          acked = true;
          deadline = Clock::now() + std::chrono::milliseconds(params.reply_timeout_ms);
        } else if (!acked && event.type == LmsEvent::Type::Nak) {
          nak = true;
        } else if (acked && event.type == LmsEvent::Type::Telegram) {
          if (event.telegram.command == reply_code)
            return event.telegram;
          if (event.telegram.command == lms::kIncorrectCommandReply)
            throw DeviceError("roomscan::TiltScannerGrabber::runStartupSequence: the LMS on " + device + " refused " +
                              what + " (reply 92h, incorrect command)");
        }
      }
      if (nak)
        break;
    }
    if (acked)
      throw DeviceError("roomscan::TiltScannerGrabber::runStartupSequence: the LMS on " + device + " acknowledged " +
                        what + " but sent no reply within " + std::to_string(params.reply_timeout_ms) + " ms");
    std::this_thread::sleep_for(std::chrono::milliseconds(30)); // listing: >= 30 ms before resending
  }
  throw DeviceError("roomscan::TiltScannerGrabber::runStartupSequence: the LMS on " + device + " did not acknowledge " +
                    what + " within " + std::to_string(params.ack_timeout_ms) + " ms (" +
                    std::to_string(params.retries) +
                    " tries); check power, cable and baud rate (the LMS starts at 9600 Bd)");
}

} // namespace

void
TiltScannerGrabberParams::validate() const
{
  assembler.validate();
  TiltCanCodec::Params{can_base_id}.validate();
  if (streaming_baud != 9600 && streaming_baud != 19200 && streaming_baud != 38400 && streaming_baud != 500000)
    invalidParam("streaming_baud", std::to_string(streaming_baud), "9600, 19200, 38400, 500000");
  if (ack_timeout_ms < 1 || ack_timeout_ms > 60000)
    invalidParam("ack_timeout_ms", std::to_string(ack_timeout_ms), "1 .. 60000 ms");
  if (reply_timeout_ms < 1 || reply_timeout_ms > 60000)
    invalidParam("reply_timeout_ms", std::to_string(reply_timeout_ms), "1 .. 60000 ms");
  if (retries < 1 || retries > 100)
    invalidParam("retries", std::to_string(retries), "1 .. 100");
}

TiltScannerGrabber::TiltScannerGrabber(ByteSource::Ptr serial_in, ByteSink::Ptr serial_out, CanFrameSource::Ptr can,
                                       const Params& params, const std::string& name, bool recording)
  : name_(name),
    params_(params),
    recording_(recording),
    serial_in_(std::move(serial_in)),
    serial_out_(std::move(serial_out)),
    can_(std::move(can))
{
  params_.validate();
  if (!serial_in_ || !can_)
    throw std::invalid_argument("roomscan::TiltScannerGrabber: the serial source and the CAN source must not be null");
  serial_port_ = std::dynamic_pointer_cast<SerialPort>(serial_in_);
  initialize();
}

TiltScannerGrabber::TiltScannerGrabber(const std::string& serial_path, int baud, const std::string& can_interface,
                                       const Params& params)
  : name_("TiltScannerGrabber"), params_(params)
{
  params_.validate();
  auto port = std::make_shared<SerialPort>(serial_path, baud);
  serial_port_ = port;
  serial_in_ = port;
  serial_out_ = port;
  can_ = std::make_shared<SocketCanTransport>(can_interface);
  initialize();
}

std::unique_ptr<TiltScannerGrabber>
TiltScannerGrabber::fromRecording(const std::string& serial_file, const std::string& can_log, const Params& params)
{
  params.validate();
  SerialReplay::Params sp;
  if (params.realtime) // one 361-value telegram per measurement
    sp.bytes_per_second = 734.0 / (2.0 * params.assembler.mirror_period);
  CandumpReplay::Params cp;
  cp.paced = params.realtime;
  auto serial = std::make_shared<SerialReplay>(serial_file, sp);
  auto can = std::make_shared<CandumpReplay>(can_log, cp);
  return std::make_unique<TiltScannerGrabber>(serial, nullptr, can, params, "TiltScannerGrabber (recording)", true);
}

void
TiltScannerGrabber::initialize()
{
  assembler_.setParams(params_.assembler);
  sweep_scan_signal_ = createSignal<sig_cb_sweep_scan>();
  sweep_xyz_signal_ = createSignal<sig_cb_sweep_xyz>();
  scan_line_signal_ = createSignal<sig_cb_scan_line>();
}

TiltScannerGrabber::~TiltScannerGrabber() noexcept
{
  try {
    stop();
  } catch (...) {
  }
  disconnect_all_slots<sig_cb_sweep_scan>();
  disconnect_all_slots<sig_cb_sweep_xyz>();
  disconnect_all_slots<sig_cb_scan_line>();
}

void
TiltScannerGrabber::start()
{
  if (running_.load())
    return;
  if (thread_.joinable())
    thread_.join();
  serial_in_->clearInterrupt();
  can_->clearInterrupt();
  stop_requested_ = false;
  if (!recording_ && params_.startup && serial_out_)
    runStartupSequence(*serial_in_, *serial_out_, serial_port_.get(), codec_, params_,
                       serial_port_ ? serial_port_->getPath() : name_);
  running_ = true;
  thread_ = std::thread([this] { run(); });
}

void
TiltScannerGrabber::stop()
{
  stop_requested_ = true;
  if (thread_.joinable() && thread_.get_id() == std::this_thread::get_id())
    return; // called from a callback: the thread ends after it
  serial_in_->interrupt();
  can_->interrupt();
  if (thread_.joinable())
    thread_.join();
  running_ = false;
}

bool
TiltScannerGrabber::isRunning() const
{
  return running_.load();
}

float
TiltScannerGrabber::getFramesPerSecond() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<float>(frequency_.getFrequency());
}

LmsDecoderStatistics
TiltScannerGrabber::getDecoderStatistics() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return decoder_stats_;
}

TiltSweepStatistics
TiltScannerGrabber::getStatistics() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return assembler_stats_;
}

std::string
TiltScannerGrabber::getLastError() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return last_error_;
}

void
TiltScannerGrabber::runStartupSequence(ByteSource& in, ByteSink& out, SerialPort* port, Lms2xxCodec& codec,
                                       const Params& params, const std::string& device)
{
  params.validate();
  codec.reset();
  const StartupLink link{in, out, codec, params, device};
  const auto check = [](bool ok, const std::string& what) {
    if (!ok)
      throw DeviceError("roomscan::TiltScannerGrabber::runStartupSequence: the LMS rejected " + what);
  };
  LmsVariantReply variant;
  check(parseVariantReply(request(link, encodeVariantRequest(LmsVariant{180, 50}), lms::kVariantReply,
                                  "variant 180 deg / 0.5 deg (3Bh)"),
                          variant) == LmsError::None &&
          variant.success,
        "variant 180 deg / 0.5 deg (3Bh)");
  LmsOperatingModeReply mode;
  check(parseOperatingModeReply(
          request(link, encodeInstallationModeRequest(), lms::kOperatingModeReply, "installation mode (20h 00h)"),
          mode) == LmsError::None &&
          mode.success,
        "installation mode (20h 00h)");
  LmsConfiguration config;
  std::uint8_t status = 0;
  check(parseReadConfigurationReply(
          request(link, encodeReadConfigurationRequest(), lms::kReadConfigurationReply, "read configuration (74h)"),
          config, status) == LmsError::None,
        "read configuration (74h)");
  config.configureForStreaming();
  LmsConfigurationReply accepted;
  check(parseConfigurationReply(request(link, encodeConfigurationRequest(config), lms::kConfigurationReply,
                                        "configuration with real-time indices and mm (77h)"),
                                accepted) == LmsError::None &&
          accepted.accepted,
        "configuration with real-time indices and mm (77h)");
  const int baud = params.streaming_baud;
  check(parseOperatingModeReply(
          request(link, encodeBaudRateRequest(baud), lms::kOperatingModeReply, "baud rate change (20h 4xh)"), mode) ==
            LmsError::None &&
          mode.success,
        "baud rate change (20h 4xh)");
  if (port)
    port->setBaudRate(baud);
  check(parseOperatingModeReply(
          request(link, encodeContinuousModeRequest(), lms::kOperatingModeReply, "continuous output (20h 24h)"),
          mode) == LmsError::None &&
          mode.success,
        "continuous output (20h 24h)");
}

void
TiltScannerGrabber::publish(const AssembledSweep& sweep)
{
  {
    std::lock_guard<std::mutex> lock(mutex_);
    frequency_.event();
  }
  pcl::PointCloud<PointScan>::ConstPtr scan = sweep.cloud;
  if (sweep_scan_signal_->num_slots() > 0)
    (*sweep_scan_signal_)(scan);
  if (sweep_xyz_signal_->num_slots() > 0) {
    pcl::PointCloud<pcl::PointXYZ>::Ptr xyz(new pcl::PointCloud<pcl::PointXYZ>);
    xyz->header = scan->header;
    xyz->is_dense = false;
    xyz->resize(scan->size());
    for (std::size_t i = 0; i < scan->size(); ++i)
      (*xyz)[i].getVector3fMap() = (*scan)[i].getVector3fMap();
    xyz->width = scan->width; // resize() made it unorganized
    xyz->height = scan->height;
    (*sweep_xyz_signal_)(xyz);
  }
}

void
TiltScannerGrabber::publishLine(const AssembledLine& line)
{
  (*scan_line_signal_)(line.cloud, line.sweep, line.row);
}

void
TiltScannerGrabber::publishReady()
{
  // One feed can project the last row of sweep k and the first of sweep k + 1: lines of sweep k first,
  // then sweep k, then the later lines.
  std::deque<AssembledLine> lines;
  AssembledLine line;
  while (assembler_.popLine(line))
    lines.push_back(std::move(line));
  AssembledSweep sweep;
  while (assembler_.popSweep(sweep)) {
    for (; !lines.empty() && lines.front().sweep <= sweep.cloud->header.seq; lines.pop_front())
      publishLine(lines.front());
    publish(sweep);
  }
  for (const auto& l : lines)
    publishLine(l);
}

void
TiltScannerGrabber::run()
{
  try {
    const TiltCanCodec can_codec(TiltCanCodec::Params{params_.can_base_id});
    std::vector<std::uint8_t> buffer(4096);
    LmsEvent event;
    LmsMeasuredValues values;
    bool serial_eof = false, can_eof = false;
    bool have_held = false;
    SerialClock serial_clock;
    const auto consumed = [this] { return codec_.getStatistics().bytes_fed - codec_.getBufferedSize(); };
    TimedCanFrame held;
    // Recording: tags may lead the telegrams by less than max_wait, so none ages out before its tags come.
    const std::int64_t can_lead = params_.assembler.max_wait;
    while (!stop_requested_.load()) {
      assembler_.setLineOutput(scan_line_signal_->num_slots() > 0);
      // CAN frames: all that are available (live), or those not ahead of the serial stream (recording).
      for (int k = 0; k < 512 && !can_eof && !stop_requested_.load(); ++k) {
        if (!have_held) {
          const ReadResult r =
            can_->read(held, serial_eof ? std::chrono::milliseconds(10) : std::chrono::milliseconds(0));
          if (r == ReadResult::EndOfStream)
            can_eof = true;
          if (r != ReadResult::Ok)
            break;
          have_held = true;
          ++can_frames_;
        }
        TiltCanMessage message;
        const bool decoded = can_codec.decode(held.frame, message) == TiltCanError::None;
        if (recording_ && !serial_eof && decoded && !serial_clock.admits(message, consumed(), can_lead))
          break; // wait until the telegrams caught up
        have_held = false;
        if (decoded)
          assembler_.addCanMessage(message);
      }
      // Serial bytes.
      if (!serial_eof && !stop_requested_.load()) {
        std::size_t n = 0;
        const ReadResult r = serial_in_->read(buffer.data(), buffer.size(), n, std::chrono::milliseconds(10));
        if (r == ReadResult::Ok || r == ReadResult::EndOfStream) {
          codec_.feed(buffer.data(), n);
          serial_eof = r == ReadResult::EndOfStream;
          if (serial_eof)
            codec_.finish(); // a header waiting for bytes that never come must not hide the telegrams behind it
          while (codec_.next(event)) {
            if (event.type != LmsEvent::Type::Telegram || event.telegram.command != lms::kMeasuredValuesReply ||
                decodeB0(event.telegram, LmsMeasuringMode::FieldsAndDazzle8m, true, values) != LmsError::None)
              continue;
            serial_clock.onTelegram(values.telegram_index, event.telegram.data.size() + 1 + lms::kOverhead, consumed());
            assembler_.addTelegram(values, nowNs());
          }
        }
      }
      if (serial_eof && can_eof)
        assembler_.flush();
      publishReady();
      {
        std::lock_guard<std::mutex> lock(mutex_);
        decoder_stats_ = codec_.getStatistics();
        assembler_stats_ = assembler_.getStatistics();
      }
      if (serial_eof && can_eof)
        break;
    }
  } catch (const std::exception& e) {
    std::lock_guard<std::mutex> lock(mutex_);
    last_error_ = describe(e);
    PCL_ERROR("[roomscan::TiltScannerGrabber] %s\n", last_error_.c_str());
  }
  running_ = false;
}

} // namespace roomscan
