// SPDX-License-Identifier: BSD-3-Clause
// Private helpers of the transports: an interrupt eventfd and poll() with a deadline.
#pragma once

#include <algorithm>

#include <roomscan/io/transport.h>

#include <chrono>
#include <string>

namespace roomscan {
namespace detail {

/** \brief Owns a file descriptor; closes it on destruction. */
class UniqueFd
{
public:
  UniqueFd() = default;
  explicit UniqueFd(int fd) : fd_(fd) {}
  UniqueFd(const UniqueFd&) = delete;
  UniqueFd& operator=(const UniqueFd&) = delete;
  UniqueFd(UniqueFd&& other) noexcept : fd_(other.release()) {}
  UniqueFd& operator=(UniqueFd&& other) noexcept;
  ~UniqueFd() { reset(); }

  int get() const { return fd_; }
  bool valid() const { return fd_ >= 0; }
  int release();
  void reset(int fd = -1);

private:
  int fd_ = -1;
};

/** \brief A sticky wake-up flag usable in poll(): signal() from any thread, clear() to rearm. */
class Interrupter
{
public:
  Interrupter(); ///< \throws IOError when no eventfd can be created
  void signal();
  void clear();
  bool isSignalled() const;
  int fd() const { return fd_.get(); }

private:
  UniqueFd fd_;
};

/** \brief What waitFor() saw. */
enum class WaitResult
{
  Ready,
  Timeout,
  Interrupted,
  Error ///< POLLERR/POLLHUP/POLLNVAL without the wanted event; revents tells which
};

/** \brief Waits until fd has `events` (POLLIN/POLLOUT), the interrupter fires, or the timeout expires.
  * Restarts on EINTR with the remaining time. \param[out] revents the fd's poll result
  * \throws IOError when poll() itself fails
  */
WaitResult waitFor(int fd, short events, const Interrupter& interrupter, TransportTimeout timeout, short* revents);

/** \brief Waits for the interrupter only, until deadline (steady clock). \return Interrupted or Timeout */
WaitResult sleepUntil(const Interrupter& interrupter, std::chrono::steady_clock::time_point deadline);

/** \brief What is left of `timeout` (started so that it ends at `deadline`), never negative; a negative timeout
  * (kWaitForever) stays as it is.
  */
inline TransportTimeout
remaining(std::chrono::steady_clock::time_point deadline, TransportTimeout timeout)
{
  if (timeout.count() < 0)
    return timeout;
  return std::max(TransportTimeout(0),
                  std::chrono::duration_cast<TransportTimeout>(deadline - std::chrono::steady_clock::now()));
}

/** \brief "what: strerror(errno)". */
std::string errnoMessage(const std::string& what, int error);

/** \brief CLOCK_REALTIME now [ns]. */
std::int64_t realtimeNs();

} // namespace detail
} // namespace roomscan
