// SPDX-License-Identifier: BSD-3-Clause
// SerialReplay (raw capture in chunks) and CandumpReplay (candump log), fast or paced.
#include <roomscan/io/replay.h>

#include "fd_wait.h"

#include <roomscan/exceptions.h>
#include <roomscan/io/tilt_can_codec.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace roomscan {

namespace {

using Clock = std::chrono::steady_clock;

std::FILE*
openForReading(const std::string& path, const char* cls)
{
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr)
    throw IOError(detail::errnoMessage(std::string("roomscan::") + cls + ": cannot open " + path, errno));
  return file;
}

Clock::time_point
deadlineOf(TransportTimeout timeout)
{
  return timeout.count() < 0 ? Clock::time_point::max() : Clock::now() + timeout;
}

/** Waits until due or deadline (whichever first). \return Ok when due was reached */
ReadResult
waitUntilDue(const detail::Interrupter& interrupter, Clock::time_point due, Clock::time_point deadline)
{
  if (Clock::now() >= due)
    return ReadResult::Ok;
  const Clock::time_point until = std::min(due, deadline);
  if (detail::sleepUntil(interrupter, until) == detail::WaitResult::Interrupted)
    return ReadResult::Interrupted;
  return Clock::now() >= due ? ReadResult::Ok : ReadResult::Timeout;
}

} // namespace

// --- SerialReplay -----------------------------------------------------------------------------

void
SerialReplay::Params::validate() const
{
  if (chunk_size < 1)
    throw std::invalid_argument("roomscan::SerialReplay::Params::chunk_size is 0; valid: >= 1 byte");
  if (!(bytes_per_second >= 0.0) || std::isinf(bytes_per_second))
    throw std::invalid_argument("roomscan::SerialReplay::Params::bytes_per_second is " +
                                std::to_string(bytes_per_second) + "; valid: 0 (as fast as possible) or > 0 [bytes/s]");
}

SerialReplay::SerialReplay(const std::string& path) : SerialReplay(path, Params{}) {}

SerialReplay::SerialReplay(const std::string& path, const Params& params)
  : path_(path), params_(params), interrupter_(std::make_unique<detail::Interrupter>())
{
  params_.validate();
  file_ = openForReading(path, "SerialReplay");
  if (std::fseek(file_, 0, SEEK_END) == 0) {
    const long size = std::ftell(file_);
    file_size_ = size > 0 ? static_cast<std::uint64_t>(size) : 0;
  }
  std::rewind(file_);
}

SerialReplay::~SerialReplay()
{
  if (file_)
    std::fclose(file_);
}

ReadResult
SerialReplay::read(std::uint8_t* buffer, std::size_t capacity, std::size_t& count, TransportTimeout timeout)
{
  count = 0;
  if (interrupter_->isSignalled())
    return ReadResult::Interrupted;
  std::size_t wanted = std::min(capacity, params_.chunk_size);
  if (wanted == 0)
    return ReadResult::Ok;
  const int next = std::getc(file_); // end of file is known before any pacing wait
  if (next == EOF) {
    if (std::ferror(file_))
      throw IOError(detail::errnoMessage("roomscan::SerialReplay: read error in " + path_, errno));
    return ReadResult::EndOfStream;
  }
  std::ungetc(next, file_);
  if (params_.bytes_per_second > 0.0) {
    const Clock::time_point now = Clock::now();
    if (!started_) {
      started_ = true;
      start_ = now;
    }
    const double rate = params_.bytes_per_second;
    auto at = [&](std::uint64_t bytes) {
      return start_ + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(bytes / rate));
    };
    const ReadResult due = waitUntilDue(*interrupter_, at(bytes_read_), deadlineOf(timeout)); // byte n at n / rate
    if (due != ReadResult::Ok)
      return due;
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    const auto released = static_cast<std::uint64_t>(elapsed * rate) + 1; // bytes 0 .. floor(elapsed * rate)
    const std::uint64_t allowed = released > bytes_read_ ? released - bytes_read_ : 1;
    wanted = static_cast<std::size_t>(std::min<std::uint64_t>(wanted, allowed));
  }
  const std::size_t n = std::fread(buffer, 1, wanted, file_);
  if (n == 0) {
    if (std::ferror(file_))
      throw IOError(detail::errnoMessage("roomscan::SerialReplay: read error in " + path_, errno));
    return ReadResult::EndOfStream;
  }
  bytes_read_ += n;
  count = n;
  return ReadResult::Ok;
}

void
SerialReplay::interrupt()
{
  interrupter_->signal();
}

void
SerialReplay::clearInterrupt()
{
  interrupter_->clear();
}

// --- CandumpReplay ----------------------------------------------------------------------------

void
CandumpReplay::Params::validate() const
{
  if (!(speed > 0.0) || std::isinf(speed))
    throw std::invalid_argument("roomscan::CandumpReplay::Params::speed is " + std::to_string(speed) +
                                "; valid: > 0 (1 = real time)");
}

CandumpReplay::CandumpReplay(const std::string& path) : CandumpReplay(path, Params{}) {}

CandumpReplay::CandumpReplay(const std::string& path, const Params& params)
  : path_(path), params_(params), interrupter_(std::make_unique<detail::Interrupter>())
{
  params_.validate();
  file_ = openForReading(path, "CandumpReplay");
}

CandumpReplay::~CandumpReplay()
{
  if (file_)
    std::fclose(file_);
}

bool
CandumpReplay::readNextFrame()
{
  char* line = nullptr;
  std::size_t capacity = 0;
  struct FreeLine
  {
    char*& p;
    ~FreeLine() { std::free(p); }
  } free_line{line};
  CandumpRecord record;
  for (;;) {
    const ssize_t n = ::getline(&line, &capacity, file_);
    if (n < 0) {
      if (std::ferror(file_))
        throw IOError(detail::errnoMessage("roomscan::CandumpReplay: read error in " + path_, errno));
      return false;
    }
    ++stats_.lines;
    const CandumpError error = parseCandumpLine(std::string(line, static_cast<std::size_t>(n)), record);
    if (error == CandumpError::NotAFrame) {
      ++stats_.other_lines;
      continue;
    }
    if (error != CandumpError::None) {
      if (!params_.skip_bad_lines)
        throw DataError("roomscan::CandumpReplay: " + path_ + ":" + std::to_string(stats_.lines) + ": " +
                        candumpErrorString(error));
      ++stats_.bad_lines;
      continue;
    }
    if (!params_.interface.empty() && record.interface != params_.interface) {
      ++stats_.filtered;
      continue;
    }
    pending_.frame = record.frame;
    pending_.timestamp_ns = record.timestamp_ns;
    have_pending_ = true;
    return true;
  }
}

ReadResult
CandumpReplay::read(TimedCanFrame& frame, TransportTimeout timeout)
{
  if (interrupter_->isSignalled())
    return ReadResult::Interrupted;
  if (!have_pending_ && !readNextFrame())
    return ReadResult::EndOfStream;
  if (params_.paced) {
    if (!started_) {
      started_ = true;
      start_ = Clock::now();
      first_timestamp_ns_ = pending_.timestamp_ns;
    }
    const double offset_ns = static_cast<double>(pending_.timestamp_ns - first_timestamp_ns_) / params_.speed;
    const Clock::time_point due = start_ + std::chrono::duration_cast<Clock::duration>(
                                             std::chrono::duration<double, std::nano>(std::max(0.0, offset_ns)));
    const ReadResult result = waitUntilDue(*interrupter_, due, deadlineOf(timeout));
    if (result != ReadResult::Ok)
      return result;
  }
  frame = pending_;
  have_pending_ = false;
  ++stats_.frames;
  return ReadResult::Ok;
}

void
CandumpReplay::interrupt()
{
  interrupter_->signal();
}

void
CandumpReplay::clearInterrupt()
{
  interrupter_->clear();
}

} // namespace roomscan
