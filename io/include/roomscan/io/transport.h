// SPDX-License-Identifier: BSD-3-Clause
// Byte and CAN-frame transports: the interfaces a grabber thread reads with a timeout and interrupts to stop.
#pragma once

#include <roomscan/io/can_frame.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>

namespace roomscan {

/** \brief Outcome of a transport read. */
enum class ReadResult : std::uint8_t
{
  Ok,          ///< data was read
  Timeout,     ///< nothing arrived within the timeout
  Interrupted, ///< interrupt() was called (sticky until clearInterrupt())
  EndOfStream  ///< end of a recording, peer closed, or the pty/serial line hung up
};

/** \brief "ok", "timeout", "interrupted", "end of stream". */
const char* readResultString(ReadResult result);

/** \brief A CAN frame with the time it was received (live) or logged (replay). */
struct TimedCanFrame
{
  CanFrame frame;
  std::int64_t timestamp_ns = 0; ///< [ns] since the epoch: host receive time (live) or log time (replay)
};

/** \brief Timeouts of the transports: negative = wait forever, 0 = poll once. */
using TransportTimeout = std::chrono::milliseconds;
constexpr TransportTimeout kWaitForever{-1};

/** \brief A stream of bytes (serial line, pseudo-terminal, recording).
  *
  * Threading: read() is called from one thread at a time; interrupt() and clearInterrupt() may be called
  * from any thread at any moment. Once interrupt() was called every read() (and write() of the same object)
  * returns at once with Interrupted (or a short count) until clearInterrupt(): a stop request that arrives
  * just before the reader blocks is never lost.
  */
class ByteSource
{
public:
  using Ptr = std::shared_ptr<ByteSource>;
  virtual ~ByteSource() = default;

  /** \brief Reads what is available, at most capacity bytes, waiting up to timeout for the first byte.
    * \param[out] count bytes stored in buffer (0 unless Ok)
    * \throws IOError on a device error
    */
  virtual ReadResult read(std::uint8_t* buffer, std::size_t capacity, std::size_t& count, TransportTimeout timeout) = 0;

  /** \brief Wakes a blocked read()/write() and makes further calls return Interrupted. Thread-safe. */
  virtual void interrupt() = 0;
  /** \brief Undoes interrupt(). Thread-safe. */
  virtual void clearInterrupt() = 0;
};

/** \brief Something bytes can be written to. */
class ByteSink
{
public:
  using Ptr = std::shared_ptr<ByteSink>;
  virtual ~ByteSink() = default;

  /** \brief Writes all bytes unless the timeout expires or the object is interrupted.
    * \return bytes written (less than size only on timeout or interrupt)
    * \throws IOError on a device error (including a closed peer)
    */
  virtual std::size_t write(const std::uint8_t* data, std::size_t size, TransportTimeout timeout = kWaitForever) = 0;
};

/** \brief A source of CAN frames (SocketCAN, socketpair, candump replay). Same threading rules as ByteSource. */
class CanFrameSource
{
public:
  using Ptr = std::shared_ptr<CanFrameSource>;
  virtual ~CanFrameSource() = default;

  /** \brief The next frame, waiting up to timeout. \throws IOError, DataError (malformed record) */
  virtual ReadResult read(TimedCanFrame& frame, TransportTimeout timeout) = 0;
  virtual void interrupt() = 0;
  virtual void clearInterrupt() = 0;
};

/** \brief Something CAN frames can be sent to. */
class CanFrameSink
{
public:
  using Ptr = std::shared_ptr<CanFrameSink>;
  virtual ~CanFrameSink() = default;

  /** \brief Sends one frame. \return false on timeout or interrupt \throws IOError */
  virtual bool write(const CanFrame& frame, TransportTimeout timeout = kWaitForever) = 0;
};

} // namespace roomscan
