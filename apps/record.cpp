// SPDX-License-Identifier: BSD-3-Clause
// roomscan record: raw LMS200 serial bytes and the tilt unit's CAN frames to DIR/serial.bin + DIR/can.log.
#include "acquisition.h"
#include "command.h"
#include "progress.h"

#include <roomscan/exceptions.h>
#include <roomscan/io/can_transports.h>
#include <roomscan/io/serial_port.h>
#include <roomscan/io/tilt_scanner_grabber.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <vector>

namespace roomscan::apps {

namespace {

struct RecordOptions
{
  std::string serial, can, out_dir;
  int baud = 9600;
  double duration = 0.0;
  bool no_startup = false;
  TiltScannerGrabber::Params params;
};

/** Reads from a port and keeps a copy of every byte (the start-up replies belong to the capture too). */
class KeepingSource : public ByteSource
{
public:
  KeepingSource(ByteSource& source, std::vector<std::uint8_t>& kept) : source_(source), kept_(kept) {}
  ReadResult read(std::uint8_t* buffer, std::size_t capacity, std::size_t& count, TransportTimeout timeout) override
  {
    const ReadResult r = source_.read(buffer, capacity, count, timeout);
    if (r == ReadResult::Ok)
      kept_.insert(kept_.end(), buffer, buffer + count);
    return r;
  }
  void interrupt() override { source_.interrupt(); }
  void clearInterrupt() override { source_.clearInterrupt(); }

private:
  ByteSource& source_;
  std::vector<std::uint8_t>& kept_;
};

/** The two files of a recording, written as the data comes. */
class RecordingFiles
{
public:
  RecordingFiles(const std::string& dir, const std::string& interface) : dir_(dir), interface_(interface)
  {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec)
      throw IOError("cannot create directory '" + dir + "': " + ec.message());
    serial_ = open(dir + "/serial.bin");
    can_ = open(dir + "/can.log");
    if (!serial_ || !can_) {
      close();
      std::filesystem::remove(dir + "/serial.bin", ec);
      std::filesystem::remove(dir + "/can.log", ec);
      throw IOError("cannot create '" + dir + "/serial.bin' and '" + dir + "/can.log' for writing");
    }
  }
  ~RecordingFiles() { close(); }
  RecordingFiles(const RecordingFiles&) = delete;
  RecordingFiles& operator=(const RecordingFiles&) = delete;

  void serial(const std::uint8_t* data, std::size_t n)
  {
    if (n > 0 && std::fwrite(data, 1, n, serial_) != n)
      fail("serial.bin");
    serial_bytes_ += n;
  }
  void can(const TimedCanFrame& f)
  {
    CandumpRecord r;
    r.timestamp_ns = f.timestamp_ns;
    r.interface = interface_;
    r.frame = f.frame;
    const std::string line = formatCandumpLine(r) + "\n";
    if (std::fwrite(line.data(), 1, line.size(), can_) != line.size())
      fail("can.log");
    ++can_frames_;
  }
  /** Flushes and closes both files. \throws IOError */
  void finish()
  {
    const bool ok = std::fflush(serial_) == 0 && std::fflush(can_) == 0;
    close();
    if (!ok)
      throw IOError("cannot write the recording in '" + dir_ + "' (disk full?)");
  }
  std::uint64_t serialBytes() const { return serial_bytes_; }
  std::uint64_t canFrames() const { return can_frames_; }

private:
  static std::FILE* open(const std::string& path) { return std::fopen(path.c_str(), "wb"); }
  void close()
  {
    if (serial_)
      std::fclose(serial_);
    if (can_)
      std::fclose(can_);
    serial_ = can_ = nullptr;
  }
  [[noreturn]] void fail(const char* name) { throw IOError("cannot write '" + dir_ + "/" + name + "' (disk full?)"); }

  std::string dir_, interface_;
  std::FILE* serial_ = nullptr;
  std::FILE* can_ = nullptr;
  std::uint64_t serial_bytes_ = 0, can_frames_ = 0;
};

/** Start-up sequence (unless --no-startup), then the recording until a signal or --duration. The files are
  * created only once the LMS streams. \throws DeviceError, IOError
  */
int
recordStreams(const RecordOptions& o, SerialPort& port, CanFrameSource& can)
{
  std::vector<std::uint8_t> startup_bytes;
  if (!o.no_startup) {
    KeepingSource in(port, startup_bytes);
    Lms2xxCodec codec;
    TiltScannerGrabber::runStartupSequence(in, port, &port, codec, o.params, o.serial);
    TimedCanFrame stale; // frames queued during the start-up belong to no recorded telegram
    while (can.read(stale, std::chrono::milliseconds(0)) == ReadResult::Ok) {
    }
  }
  if (StopOnSignal::requested())
    throw IOError("stopped during the LMS start-up sequence; nothing was recorded");

  RecordingFiles files(o.out_dir, o.can);
  Lms2xxCodec counter; // counts the telegrams for the summary
  LmsEvent event;
  std::uint64_t telegrams = 0;
  const auto count = [&](const std::uint8_t* data, std::size_t n) {
    counter.feed(data, n);
    while (counter.next(event))
      telegrams += event.type == LmsEvent::Type::Telegram && event.telegram.command == lms::kMeasuredValuesReply;
  };
  files.serial(startup_bytes.data(), startup_bytes.size());
  count(startup_bytes.data(), startup_bytes.size());

  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const auto elapsed = [&t0] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  ProgressBar progress("record", o.duration > 0.0 ? static_cast<std::size_t>(std::ceil(o.duration)) : 0);
  std::vector<std::uint8_t> buffer(65536);
  std::string failure;
  try {
    while (!StopOnSignal::requested() && (o.duration <= 0.0 || elapsed() < o.duration)) {
      TimedCanFrame frame;
      for (int k = 0; k < 1024 && can.read(frame, std::chrono::milliseconds(0)) == ReadResult::Ok; ++k)
        files.can(frame);
      std::size_t n = 0;
      const ReadResult r = port.read(buffer.data(), buffer.size(), n, std::chrono::milliseconds(10));
      if (r == ReadResult::EndOfStream)
        throw IOError("roomscan record: " + o.serial + " hung up");
      if (r == ReadResult::Ok) {
        files.serial(buffer.data(), n);
        count(buffer.data(), n);
      }
      progress.update(static_cast<std::size_t>(elapsed()), std::to_string(telegrams) + " telegrams");
    }
  } catch (const std::exception& e) {
    failure = describe(e);
  }
  progress.finish();
  files.finish();
  if (!failure.empty())
    throw IOError(failure + " (what was recorded until then is in " + o.out_dir + ")");
  std::printf("recorded %llu telegrams (%llu bytes) and %llu CAN frames in %.1f s -> %s/serial.bin, %s/can.log\n",
              static_cast<unsigned long long>(telegrams), static_cast<unsigned long long>(files.serialBytes()),
              static_cast<unsigned long long>(files.canFrames()), elapsed(), o.out_dir.c_str(), o.out_dir.c_str());
  return 0;
}

int
runRecord(RecordOptions& o)
{
  if (!(o.duration >= 0.0) || !std::isfinite(o.duration))
    throw std::invalid_argument("--duration must be >= 0 s (0 = until SIGINT/SIGTERM), got " +
                                std::to_string(o.duration));
  if (o.baud <= 0)
    throw std::invalid_argument("--baud must be > 0, got " + std::to_string(o.baud));
  o.params.validate();
  const StopOnSignal signals;
  // Both devices are opened before any file exists: a failure leaves nothing behind.
  SerialPort port(o.serial, o.baud);
  SocketCanTransport can(o.can);
  return recordStreams(o, port, can);
}

} // namespace

Runner
addRecord(CLI::App& sub)
{
  auto o = std::make_shared<RecordOptions>();
  sub.add_option("--serial", o->serial, "Serial device of the LMS200 (e.g. /dev/ttyUSB0)")->required();
  sub.add_option("--baud", o->baud, "Current rate of the LMS [Bd] (9600 after power-on)")->capture_default_str();
  sub.add_option("--can", o->can, "SocketCAN interface of the tilt unit (e.g. can0)")->required();
  sub.add_option("-o,--out-dir", o->out_dir, "Directory for serial.bin and can.log (roomscan replay reads them)")
    ->required();
  sub.add_option("--duration", o->duration, "Stop after this many seconds (0 = at SIGINT/SIGTERM) [s]")
    ->capture_default_str();
  sub.add_option("--streaming-baud", o->params.streaming_baud, "Rate the start-up sequence switches the LMS to [Bd]")
    ->capture_default_str();
  sub.add_flag("--no-startup", o->no_startup, "Skip the LMS start-up sequence (it already streams at --baud)");
  return [o] { return runRecord(*o); };
}

} // namespace roomscan::apps
