// SPDX-License-Identifier: BSD-3-Clause
// CAN transports over struct can_frame records: SocketCAN raw sockets and UNIX socketpairs.
#include <roomscan/io/can_transports.h>

#include "fd_wait.h"

#include <roomscan/exceptions.h>

#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace roomscan {

static_assert(sizeof(can_frame) == 16, "struct can_frame must be 16 bytes (CAN_MTU)");
static_assert(kCanEffFlag == CAN_EFF_FLAG && kCanRtrFlag == CAN_RTR_FLAG && kCanErrFlag == CAN_ERR_FLAG,
              "roomscan's CAN flags must match SocketCAN's");

namespace {

void
makeNonBlocking(int fd, const std::string& what)
{
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags < 0 || ::fcntl(fd, F_SETFL, flags | O_NONBLOCK) != 0 || ::fcntl(fd, F_SETFD, FD_CLOEXEC) != 0)
    throw IOError(detail::errnoMessage(what + ": fcntl", errno));
}

} // namespace

CanSocketTransport::CanSocketTransport(int fd, std::string name)
  : name_(std::move(name)),
    fd_(std::make_unique<detail::UniqueFd>(fd)),
    interrupter_(std::make_unique<detail::Interrupter>())
{
  makeNonBlocking(fd, "roomscan::CanSocketTransport(" + name_ + ")");
}

CanSocketTransport::~CanSocketTransport() = default;

ReadResult
CanSocketTransport::read(TimedCanFrame& frame, TransportTimeout timeout)
{
  if (interrupter_->isSignalled())
    return ReadResult::Interrupted;
  const auto deadline = std::chrono::steady_clock::now() + (timeout.count() < 0 ? TransportTimeout(0) : timeout);
  for (;;) {
    const TransportTimeout left = detail::remaining(deadline, timeout);
    short revents = 0;
    switch (detail::waitFor(fd_->get(), POLLIN, *interrupter_, left, &revents)) {
      case detail::WaitResult::Interrupted:
        return ReadResult::Interrupted;
      case detail::WaitResult::Timeout:
        return ReadResult::Timeout;
      case detail::WaitResult::Error:
        if (revents & POLLHUP)
          return ReadResult::EndOfStream;
        throw IOError("roomscan::CanSocketTransport(" + name_ + "): socket error while reading");
      case detail::WaitResult::Ready:
        break;
    }
    can_frame cf{};
    const ssize_t n = ::recv(fd_->get(), &cf, sizeof(cf), 0);
    if (n < 0) {
      if (errno == EAGAIN || errno == EINTR)
        continue;
      throw IOError(detail::errnoMessage("roomscan::CanSocketTransport(" + name_ + "): recv", errno));
    }
    if (n == 0)
      return ReadResult::EndOfStream;
    if (n != static_cast<ssize_t>(sizeof(cf)))
      throw DataError("roomscan::CanSocketTransport(" + name_ + "): incomplete CAN frame record of " +
                      std::to_string(n) + " bytes (expected 16)");
    frame.timestamp_ns = detail::realtimeNs();
    frame.frame.id = cf.can_id;
    frame.frame.dlc = cf.len > CAN_MAX_DLEN ? static_cast<std::uint8_t>(CAN_MAX_DLEN) : cf.len;
    frame.frame.data.fill(0);
    std::memcpy(frame.frame.data.data(), cf.data, frame.frame.dlc);
    return ReadResult::Ok;
  }
}

bool
CanSocketTransport::write(const CanFrame& frame, TransportTimeout timeout)
{
  if (frame.dlc > CAN_MAX_DLEN)
    throw std::invalid_argument("roomscan::CanSocketTransport::write: dlc " + std::to_string(frame.dlc) +
                                "; valid: 0..8");
  can_frame cf{};
  cf.can_id = frame.id;
  cf.len = frame.dlc;
  std::memcpy(cf.data, frame.data.data(), frame.dlc);
  const auto deadline = std::chrono::steady_clock::now() + (timeout.count() < 0 ? TransportTimeout(0) : timeout);
  for (;;) {
    if (interrupter_->isSignalled())
      return false;
    const ssize_t n = ::send(fd_->get(), &cf, sizeof(cf), MSG_NOSIGNAL);
    if (n == static_cast<ssize_t>(sizeof(cf)))
      return true;
    if (n >= 0)
      throw IOError("roomscan::CanSocketTransport(" + name_ + "): short send of a CAN frame");
    if (errno == EINTR)
      continue;
    if (errno != EAGAIN && errno != ENOBUFS)
      throw IOError(detail::errnoMessage("roomscan::CanSocketTransport(" + name_ + "): send", errno));
    const TransportTimeout left = detail::remaining(deadline, timeout);
    if (timeout.count() >= 0 && left.count() <= 0)
      return false;
    short revents = 0;
    switch (detail::waitFor(fd_->get(), POLLOUT, *interrupter_, left, &revents)) {
      case detail::WaitResult::Ready:
        break;
      case detail::WaitResult::Error:
        throw IOError("roomscan::CanSocketTransport(" + name_ + "): socket error or peer closed while writing");
      case detail::WaitResult::Interrupted:
      case detail::WaitResult::Timeout:
        return false;
    }
  }
}

void
CanSocketTransport::interrupt()
{
  interrupter_->signal();
}

void
CanSocketTransport::clearInterrupt()
{
  interrupter_->clear();
}

// --- SocketCAN --------------------------------------------------------------------------------

namespace {

int
openCanSocket(const std::string& interface)
{
  const std::string what = "roomscan::SocketCanTransport(" + interface + ")";
  if (interface.empty() || interface.size() >= IFNAMSIZ)
    throw std::invalid_argument(what + ": interface name must have 1.." + std::to_string(IFNAMSIZ - 1) + " characters");
  detail::UniqueFd fd(::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW));
  if (!fd.valid()) {
    const int error = errno;
    if (error == EAFNOSUPPORT || error == EPROTONOSUPPORT)
      throw DeviceError(detail::errnoMessage(what + ": this kernel has no SocketCAN support (socket(AF_CAN) failed; "
                                                    "CONFIG_CAN is not set?); use a candump log or the socketpair "
                                                    "transport instead",
                                             error));
    throw IOError(detail::errnoMessage(what + ": socket(AF_CAN)", error));
  }
  const unsigned index = ::if_nametoindex(interface.c_str());
  if (index == 0)
    throw DeviceError(
      detail::errnoMessage(what + ": no such network interface (is it up? `ip link show " + interface + "`)", errno));
  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = static_cast<int>(index);
  if (::bind(fd.get(), reinterpret_cast<sockaddr*>(&address), sizeof(address)) != 0)
    throw IOError(detail::errnoMessage(what + ": bind", errno));
  return fd.release();
}

} // namespace

SocketCanTransport::SocketCanTransport(const std::string& interface)
  : CanSocketTransport(openCanSocket(interface), interface)
{}

bool
SocketCanTransport::isSupported(std::string* reason)
{
  detail::UniqueFd fd(::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW));
  if (fd.valid())
    return true;
  if (reason)
    *reason = detail::errnoMessage("socket(AF_CAN, SOCK_RAW, CAN_RAW)", errno);
  return false;
}

// --- socketpair -------------------------------------------------------------------------------

SocketPairCanTransport::SocketPairCanTransport(int fd) : CanSocketTransport(fd, "socketpair") {}

std::pair<std::unique_ptr<SocketPairCanTransport>, std::unique_ptr<SocketPairCanTransport>>
SocketPairCanTransport::createPair()
{
  int fds[2] = {-1, -1};
  if (::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, fds) != 0)
    throw IOError(detail::errnoMessage("roomscan::SocketPairCanTransport::createPair: socketpair", errno));
  detail::UniqueFd a(fds[0]);
  detail::UniqueFd b(fds[1]);
  auto first = std::make_unique<SocketPairCanTransport>(a.release());
  auto second = std::make_unique<SocketPairCanTransport>(b.release());
  return {std::move(first), std::move(second)};
}

} // namespace roomscan
