// SPDX-License-Identifier: BSD-3-Clause
// Replay transports: a raw serial capture file and a candump-format CAN log, fast or paced.
#pragma once

#include <roomscan/io/transport.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

namespace roomscan {

namespace detail {
class Interrupter;
} // namespace detail

/** \brief Reads a raw serial capture (the bytes as they came from the LMS) in chunks.
  *
  * Without pacing read() returns chunks as fast as they are asked for. With bytes_per_second > 0 the
  * bytes are released at that rate from the first read() on (e.g. 50000 for 500 kBd at 10 bits per byte),
  * so a grabber sees roughly the live timing. Threading as ByteSource.
  */
class SerialReplay : public ByteSource
{
public:
  using Ptr = std::shared_ptr<SerialReplay>;

  struct Params
  {
    std::size_t chunk_size = 4096; ///< largest chunk one read() returns [bytes], >= 1
    double bytes_per_second = 0.0; ///< release rate [bytes/s]; 0 = as fast as possible
    /** \brief \throws std::invalid_argument naming roomscan::SerialReplay::Params::<field> */
    void validate() const;
  };

  /** \throws IOError when the file cannot be opened, std::invalid_argument for bad params */
  explicit SerialReplay(const std::string& path);
  SerialReplay(const std::string& path, const Params& params);
  ~SerialReplay() override;
  SerialReplay(const SerialReplay&) = delete;
  SerialReplay& operator=(const SerialReplay&) = delete;

  /** \return Ok, Timeout (pacing: the next bytes are not due yet), Interrupted, EndOfStream \throws IOError */
  ReadResult read(std::uint8_t* buffer, std::size_t capacity, std::size_t& count, TransportTimeout timeout) override;
  void interrupt() override;
  void clearInterrupt() override;

  std::uint64_t getBytesRead() const { return bytes_read_; }
  std::uint64_t getFileSize() const { return file_size_; }
  const std::string& getPath() const { return path_; }

private:
  std::string path_;
  Params params_;
  std::FILE* file_ = nullptr;
  std::uint64_t file_size_ = 0;
  std::uint64_t bytes_read_ = 0;
  bool started_ = false;
  std::chrono::steady_clock::time_point start_;
  std::unique_ptr<detail::Interrupter> interrupter_;
};

/** \brief Counters of a CandumpReplay. */
struct CandumpReplayStatistics
{
  std::uint64_t lines = 0;       ///< lines read
  std::uint64_t frames = 0;      ///< frames returned
  std::uint64_t bad_lines = 0;   ///< lines starting with '(' that did not parse (skipped)
  std::uint64_t other_lines = 0; ///< blank lines, comments, other text (skipped, as canplayer does)
  std::uint64_t filtered = 0;    ///< frames of other interfaces (skipped)
};

/** \brief Reads a candump -l log ("(1436509052.249713) can0 301#0102...") frame by frame.
  *
  * Timestamps of the returned frames are the log's. Paced replay releases frame k at
  * first_read_time + (t_k - t_0) / speed, where t_0 is the first frame's timestamp; a timestamp that
  * goes backwards releases its frame at once. Threading as CanFrameSource.
  */
class CandumpReplay : public CanFrameSource
{
public:
  using Ptr = std::shared_ptr<CandumpReplay>;

  struct Params
  {
    bool paced = false;         ///< follow the log's timestamps; false = as fast as possible
    double speed = 1.0;         ///< pacing speed-up factor (2 = twice as fast), > 0
    std::string interface;      ///< only frames of this interface; empty = all
    bool skip_bad_lines = true; ///< false: a malformed frame line throws DataError with its line number
    /** \brief \throws std::invalid_argument naming roomscan::CandumpReplay::Params::speed */
    void validate() const;
  };

  /** \throws IOError when the file cannot be opened, std::invalid_argument for bad params */
  explicit CandumpReplay(const std::string& path);
  CandumpReplay(const std::string& path, const Params& params);
  ~CandumpReplay() override;
  CandumpReplay(const CandumpReplay&) = delete;
  CandumpReplay& operator=(const CandumpReplay&) = delete;

  /** \return Ok, Timeout (pacing: next frame not due yet), Interrupted, EndOfStream
    * \throws IOError (read error), DataError (bad line with skip_bad_lines = false)
    */
  ReadResult read(TimedCanFrame& frame, TransportTimeout timeout) override;
  void interrupt() override;
  void clearInterrupt() override;

  const CandumpReplayStatistics& getStatistics() const { return stats_; }
  const std::string& getPath() const { return path_; }

private:
  /** Reads lines until a frame is found. \return false at end of file */
  bool readNextFrame();

  std::string path_;
  Params params_;
  std::FILE* file_ = nullptr;
  CandumpReplayStatistics stats_;
  bool have_pending_ = false;
  TimedCanFrame pending_;
  bool started_ = false;
  std::int64_t first_timestamp_ns_ = 0;
  std::chrono::steady_clock::time_point start_;
  std::unique_ptr<detail::Interrupter> interrupter_;
};

} // namespace roomscan
