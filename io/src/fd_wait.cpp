// SPDX-License-Identifier: BSD-3-Clause
// Interrupt eventfd and poll() with a deadline for the transports; ReadResult names.
#include "fd_wait.h"

#include <roomscan/exceptions.h>

#include <poll.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>

namespace roomscan {

const char*
readResultString(ReadResult result)
{
  switch (result) {
    case ReadResult::Ok:
      return "ok";
    case ReadResult::Timeout:
      return "timeout";
    case ReadResult::Interrupted:
      return "interrupted";
    case ReadResult::EndOfStream:
      return "end of stream";
  }
  return "unknown";
}

namespace detail {

UniqueFd&
UniqueFd::operator=(UniqueFd&& other) noexcept
{
  if (this != &other)
    reset(other.release());
  return *this;
}

int
UniqueFd::release()
{
  const int fd = fd_;
  fd_ = -1;
  return fd;
}

void
UniqueFd::reset(int fd)
{
  if (fd_ >= 0)
    ::close(fd_);
  fd_ = fd;
}

Interrupter::Interrupter() : fd_(::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC))
{
  if (!fd_.valid())
    throw IOError(errnoMessage("roomscan: cannot create the interrupt eventfd", errno));
}

void
Interrupter::signal()
{
  const std::uint64_t one = 1;
  // A full counter (EAGAIN) is still signalled; nothing else can fail here.
  [[maybe_unused]] const ssize_t n = ::write(fd_.get(), &one, sizeof(one));
}

void
Interrupter::clear()
{
  std::uint64_t value = 0;
  while (::read(fd_.get(), &value, sizeof(value)) > 0) {
  }
}

bool
Interrupter::isSignalled() const
{
  pollfd p{fd_.get(), POLLIN, 0};
  return ::poll(&p, 1, 0) > 0 && (p.revents & POLLIN);
}

namespace {

int
remainingMs(std::chrono::steady_clock::time_point deadline)
{
  const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
  if (left.count() <= 0)
    return 0;
  // Rounded up, so that a wait never ends just before the deadline.
  return static_cast<int>(std::min<long long>(left.count(), 1 << 30));
}

} // namespace

WaitResult
waitFor(int fd, short events, const Interrupter& interrupter, TransportTimeout timeout, short* revents)
{
  const bool forever = timeout.count() < 0;
  const auto deadline = std::chrono::steady_clock::now() + (forever ? TransportTimeout(0) : timeout);
  for (;;) {
    pollfd p[2] = {{interrupter.fd(), POLLIN, 0}, {fd, events, 0}};
    const int wait_ms = forever ? -1 : remainingMs(deadline);
    const int n = ::poll(p, 2, wait_ms);
    if (n < 0) {
      if (errno == EINTR)
        continue;
      throw IOError(errnoMessage("roomscan: poll failed", errno));
    }
    if (revents)
      *revents = p[1].revents;
    if (p[0].revents & POLLIN)
      return WaitResult::Interrupted;
    if (p[1].revents & events)
      return WaitResult::Ready;
    if (p[1].revents & (POLLERR | POLLHUP | POLLNVAL))
      return WaitResult::Error;
    if (n == 0 && (forever || wait_ms == 0 || std::chrono::steady_clock::now() >= deadline))
      return WaitResult::Timeout;
  }
}

WaitResult
sleepUntil(const Interrupter& interrupter, std::chrono::steady_clock::time_point deadline)
{
  for (;;) {
    pollfd p{interrupter.fd(), POLLIN, 0};
    const int wait_ms = remainingMs(deadline);
    const int n = ::poll(&p, 1, wait_ms);
    if (n < 0 && errno == EINTR)
      continue;
    if (n > 0 && (p.revents & POLLIN))
      return WaitResult::Interrupted;
    if (wait_ms == 0 || std::chrono::steady_clock::now() >= deadline)
      return WaitResult::Timeout;
  }
}

std::string
errnoMessage(const std::string& what, int error)
{
  return what + ": " + std::strerror(error);
}

std::int64_t
realtimeNs()
{
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

} // namespace detail
} // namespace roomscan
