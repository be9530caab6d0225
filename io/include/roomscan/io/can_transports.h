// SPDX-License-Identifier: BSD-3-Clause
// CAN transports: a SocketCAN raw socket, and a socketpair carrying struct can_frame records for tests.
#pragma once

#include <roomscan/io/transport.h>

#include <memory>
#include <string>
#include <utility>

namespace roomscan {

namespace detail {
class UniqueFd;
class Interrupter;
} // namespace detail

/** \brief Reads and writes 16-byte Linux `struct can_frame` records on a socket; the common part of
  * SocketCanTransport and SocketPairCanTransport.
  *
  * Threading: one reader and one writer thread may use it at the same time; interrupt() from any thread.
  * Receive timestamps are the host's CLOCK_REALTIME when the record was read.
  */
class CanSocketTransport
  : public CanFrameSource
  , public CanFrameSink
{
public:
  ~CanSocketTransport() override;
  CanSocketTransport(const CanSocketTransport&) = delete;
  CanSocketTransport& operator=(const CanSocketTransport&) = delete;

  /** \return Ok, Timeout, Interrupted, EndOfStream (peer closed) \throws IOError, DataError (record not 16 bytes) */
  ReadResult read(TimedCanFrame& frame, TransportTimeout timeout) override;
  /** \throws IOError (e.g. peer closed), std::invalid_argument (dlc > 8) */
  bool write(const CanFrame& frame, TransportTimeout timeout = kWaitForever) override;
  void interrupt() override;
  void clearInterrupt() override;

  /** \brief Name used in messages ("can0", "socketpair"). */
  const std::string& getName() const { return name_; }

protected:
  CanSocketTransport(int fd, std::string name); ///< takes ownership of fd (made non-blocking)

private:
  std::string name_;
  std::unique_ptr<detail::UniqueFd> fd_;
  std::unique_ptr<detail::Interrupter> interrupter_;
};

/** \brief A SocketCAN raw socket bound to one interface (e.g. "can0", "vcan0").
  *
  * Kernels without CAN support (socket(AF_CAN) fails with EAFNOSUPPORT, as on the development and CI
  * machines) make the constructor throw DeviceError saying so; isSupported() tests for that up front.
  */
class SocketCanTransport : public CanSocketTransport
{
public:
  using Ptr = std::shared_ptr<SocketCanTransport>;

  /** \brief Opens a raw CAN socket on the interface.
    * \throws DeviceError when the kernel has no SocketCAN (EAFNOSUPPORT) or the interface does not exist;
    *         IOError for other failures
    */
  explicit SocketCanTransport(const std::string& interface);

  /** \brief Whether socket(AF_CAN, SOCK_RAW, CAN_RAW) works here. \param[out] reason why not (may be null) */
  static bool isSupported(std::string* reason = nullptr);
};

/** \brief One end of a UNIX SOCK_SEQPACKET socketpair carrying raw 16-byte struct can_frame records: the CAN
  * test transport. Both ends read and write; a frame written at one end is read at the other.
  */
class SocketPairCanTransport : public CanSocketTransport
{
public:
  using Ptr = std::shared_ptr<SocketPairCanTransport>;

  /** \brief Takes ownership of a connected UNIX socket (SOCK_SEQPACKET or SOCK_DGRAM). */
  explicit SocketPairCanTransport(int fd);

  /** \brief Two connected ends. \throws IOError */
  static std::pair<std::unique_ptr<SocketPairCanTransport>, std::unique_ptr<SocketPairCanTransport>> createPair();
};

} // namespace roomscan
