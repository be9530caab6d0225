// SPDX-License-Identifier: BSD-3-Clause
// SerialPort (termios2 raw mode, standard or BOTHER baud rates) and PseudoTerminal.
#include <roomscan/io/serial_port.h>

#include "fd_wait.h"

#include <roomscan/exceptions.h>

// termios2 lives in the kernel header; it cannot be mixed with glibc's <termios.h> in one file.
#include <asm/termbits.h>
#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <stdexcept>

namespace roomscan {

namespace {

struct BaudConstant
{
  int rate;
  unsigned int code;
};

constexpr BaudConstant kBaudConstants[] = {
  {1200, B1200},       {2400, B2400},       {4800, B4800},       {9600, B9600},       {19200, B19200},
  {38400, B38400},     {57600, B57600},     {115200, B115200},   {230400, B230400},   {460800, B460800},
  {500000, B500000},   {576000, B576000},   {921600, B921600},   {1000000, B1000000}, {1152000, B1152000},
  {1500000, B1500000}, {2000000, B2000000}, {2500000, B2500000}, {3000000, B3000000}, {3500000, B3500000},
  {4000000, B4000000}};

void
checkBaud(const char* where, int baud)
{
  if (baud <= 0)
    throw std::invalid_argument(std::string("roomscan::SerialPort::") + where + ": baud rate " + std::to_string(baud) +
                                " is not positive; LMS2xx rates: 9600, 19200, 38400, 500000");
}

termios2
getTermios(int fd, const std::string& what)
{
  termios2 t{};
  if (::ioctl(fd, TCGETS2, &t) != 0)
    throw IOError(detail::errnoMessage(what + ": cannot read the terminal settings (not a tty?)", errno));
  return t;
}

void
setTermios(int fd, const termios2& t, const std::string& what)
{
  if (::ioctl(fd, TCSETS2, &t) != 0)
    throw IOError(detail::errnoMessage(what + ": the driver refused the terminal settings", errno));
}

/** cfmakeraw() plus 8N1, receiver on, modem lines ignored, no flow control. */
void
makeRaw(termios2& t)
{
  t.c_iflag &= ~static_cast<tcflag_t>(IGNBRK | BRKINT | PARMRK | ISTRIP | INLCR | IGNCR | ICRNL | IXON | IXOFF | IXANY);
  t.c_oflag &= ~static_cast<tcflag_t>(OPOST);
  t.c_lflag &= ~static_cast<tcflag_t>(ECHO | ECHONL | ICANON | ISIG | IEXTEN);
  t.c_cflag &= ~static_cast<tcflag_t>(CSIZE | PARENB | CSTOPB | CRTSCTS);
  t.c_cflag |= CS8 | CLOCAL | CREAD;
  t.c_cc[VMIN] = 1;
  t.c_cc[VTIME] = 0;
}

void
applyBaud(termios2& t, int baud)
{
  unsigned int code = BOTHER;
  for (const BaudConstant& b : kBaudConstants)
    if (b.rate == baud)
      code = b.code;
  t.c_cflag &= ~static_cast<tcflag_t>(CBAUD | (CBAUD << IBSHIFT)); // input rate follows the output rate
  t.c_cflag |= code;
  t.c_ispeed = static_cast<speed_t>(baud);
  t.c_ospeed = static_cast<speed_t>(baud);
}

ReadResult
readFd(int fd, const detail::Interrupter& interrupter, std::uint8_t* buffer, std::size_t capacity, std::size_t& count,
       TransportTimeout timeout, const char* cls, const std::string& path)
{
  const auto name = [&] { return std::string("roomscan::") + cls + "(" + path + ")"; };
  count = 0;
  if (interrupter.isSignalled())
    return ReadResult::Interrupted;
  if (capacity == 0)
    return ReadResult::Ok;
  const auto deadline = std::chrono::steady_clock::now() + (timeout.count() < 0 ? TransportTimeout(0) : timeout);
  for (;;) {
    const TransportTimeout left = detail::remaining(deadline, timeout);
    short revents = 0;
    switch (detail::waitFor(fd, POLLIN, interrupter, left, &revents)) {
      case detail::WaitResult::Interrupted:
        return ReadResult::Interrupted;
      case detail::WaitResult::Timeout:
        return ReadResult::Timeout;
      case detail::WaitResult::Error:
        if (revents & POLLHUP)
          return ReadResult::EndOfStream;
        throw IOError(name() + ": device error while reading");
      case detail::WaitResult::Ready:
        break;
    }
    const ssize_t n = ::read(fd, buffer, capacity);
    if (n > 0) {
      count = static_cast<std::size_t>(n);
      return ReadResult::Ok;
    }
    if (n == 0)
      return ReadResult::EndOfStream;
    if (errno == EAGAIN || errno == EINTR)
      continue;
    if (errno == EIO)
      return ReadResult::EndOfStream; // pty hang-up
    throw IOError(detail::errnoMessage(name() + ": read failed", errno));
  }
}

std::size_t
writeFd(int fd, const detail::Interrupter& interrupter, const std::uint8_t* data, std::size_t size,
        TransportTimeout timeout, const char* cls, const std::string& path)
{
  const auto name = [&] { return std::string("roomscan::") + cls + "(" + path + ")"; };
  const auto deadline = std::chrono::steady_clock::now() + (timeout.count() < 0 ? TransportTimeout(0) : timeout);
  std::size_t written = 0;
  while (written < size) {
    if (interrupter.isSignalled())
      return written;
    const ssize_t n = ::write(fd, data + written, size - written);
    if (n > 0) {
      written += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR)
      continue;
    if (n < 0 && errno != EAGAIN)
      throw IOError(detail::errnoMessage(name() + ": write failed", errno));
    const TransportTimeout left = detail::remaining(deadline, timeout);
    if (timeout.count() >= 0 && left.count() <= 0)
      return written;
    short revents = 0;
    switch (detail::waitFor(fd, POLLOUT, interrupter, left, &revents)) {
      case detail::WaitResult::Ready:
        break;
      case detail::WaitResult::Error:
        throw IOError(name() + ": device error or hang-up while writing");
      case detail::WaitResult::Interrupted:
      case detail::WaitResult::Timeout:
        return written;
    }
  }
  return written;
}

} // namespace

// --- SerialPort -------------------------------------------------------------------------------

SerialPort::SerialPort()
  : fd_(std::make_unique<detail::UniqueFd>()), interrupter_(std::make_unique<detail::Interrupter>())
{}

SerialPort::SerialPort(const std::string& path, int baud) : SerialPort()
{
  open(path, baud);
}

SerialPort::~SerialPort() = default;

void
SerialPort::open(const std::string& path, int baud)
{
  checkBaud("open", baud);
  close();
  const std::string what = "roomscan::SerialPort::open(" + path + ")";
  detail::UniqueFd fd(::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC));
  if (!fd.valid())
    throw IOError(detail::errnoMessage(what, errno));
  termios2 t = getTermios(fd.get(), what);
  makeRaw(t);
  applyBaud(t, baud);
  setTermios(fd.get(), t, what);
  ::ioctl(fd.get(), TCFLSH, TCIOFLUSH); // stale bytes from before the open
  *fd_ = std::move(fd);
  path_ = path;
}

void
SerialPort::close()
{
  fd_->reset();
  path_.clear();
}

bool
SerialPort::isOpen() const
{
  return fd_->valid();
}

void
SerialPort::setBaudRate(int baud)
{
  checkBaud("setBaudRate", baud);
  const std::string what = "roomscan::SerialPort::setBaudRate(" + std::to_string(baud) + ") on " + path_;
  if (!isOpen())
    throw IOError(what + ": port not open");
  termios2 t = getTermios(fd_->get(), what);
  applyBaud(t, baud);
  setTermios(fd_->get(), t, what);
  const int now = getBaudRate();
  if (now != baud)
    throw IOError(what + ": the driver set " + std::to_string(now) + " Bd instead");
}

int
SerialPort::getBaudRate() const
{
  if (!isOpen())
    throw IOError("roomscan::SerialPort::getBaudRate: port not open");
  return static_cast<int>(getTermios(fd_->get(), "roomscan::SerialPort::getBaudRate(" + path_ + ")").c_ospeed);
}

ReadResult
SerialPort::read(std::uint8_t* buffer, std::size_t capacity, std::size_t& count, TransportTimeout timeout)
{
  if (!isOpen())
    throw IOError("roomscan::SerialPort::read: port not open");
  return readFd(fd_->get(), *interrupter_, buffer, capacity, count, timeout, "SerialPort", path_);
}

std::size_t
SerialPort::write(const std::uint8_t* data, std::size_t size, TransportTimeout timeout)
{
  if (!isOpen())
    throw IOError("roomscan::SerialPort::write: port not open");
  return writeFd(fd_->get(), *interrupter_, data, size, timeout, "SerialPort", path_);
}

void
SerialPort::drain()
{
  if (!isOpen() || ::ioctl(fd_->get(), TCSBRK, 1) != 0)
    throw IOError(detail::errnoMessage("roomscan::SerialPort::drain(" + path_ + ")", isOpen() ? errno : EBADF));
}

void
SerialPort::flushInput()
{
  if (!isOpen() || ::ioctl(fd_->get(), TCFLSH, TCIFLUSH) != 0)
    throw IOError(detail::errnoMessage("roomscan::SerialPort::flushInput(" + path_ + ")", isOpen() ? errno : EBADF));
}

void
SerialPort::interrupt()
{
  interrupter_->signal();
}

void
SerialPort::clearInterrupt()
{
  interrupter_->clear();
}

// --- PseudoTerminal ---------------------------------------------------------------------------

PseudoTerminal::PseudoTerminal()
  : master_(std::make_unique<detail::UniqueFd>()),
    slave_(std::make_unique<detail::UniqueFd>()),
    interrupter_(std::make_unique<detail::Interrupter>())
{
  const std::string what = "roomscan::PseudoTerminal";
  master_->reset(::posix_openpt(O_RDWR | O_NOCTTY));
  if (!master_->valid())
    throw IOError(detail::errnoMessage(what + ": posix_openpt", errno));
  if (::grantpt(master_->get()) != 0 || ::unlockpt(master_->get()) != 0)
    throw IOError(detail::errnoMessage(what + ": grantpt/unlockpt", errno));
  char name[128];
  if (::ptsname_r(master_->get(), name, sizeof(name)) != 0)
    throw IOError(detail::errnoMessage(what + ": ptsname_r", errno));
  slave_path_ = name;
  const int flags = ::fcntl(master_->get(), F_GETFL);
  if (flags < 0 || ::fcntl(master_->get(), F_SETFL, flags | O_NONBLOCK) != 0 ||
      ::fcntl(master_->get(), F_SETFD, FD_CLOEXEC) != 0)
    throw IOError(detail::errnoMessage(what + ": fcntl", errno));
  slave_->reset(::open(name, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC));
  if (!slave_->valid())
    throw IOError(detail::errnoMessage(what + ": open(" + slave_path_ + ")", errno));
  termios2 t = getTermios(slave_->get(), what);
  makeRaw(t);
  setTermios(slave_->get(), t, what);
}

PseudoTerminal::~PseudoTerminal() = default;

int
PseudoTerminal::getSlaveBaudRate() const
{
  return static_cast<int>(getTermios(slave_->get(), "roomscan::PseudoTerminal::getSlaveBaudRate").c_ospeed);
}

ReadResult
PseudoTerminal::read(std::uint8_t* buffer, std::size_t capacity, std::size_t& count, TransportTimeout timeout)
{
  return readFd(master_->get(), *interrupter_, buffer, capacity, count, timeout, "PseudoTerminal", slave_path_);
}

std::size_t
PseudoTerminal::write(const std::uint8_t* data, std::size_t size, TransportTimeout timeout)
{
  return writeFd(master_->get(), *interrupter_, data, size, timeout, "PseudoTerminal", slave_path_);
}

void
PseudoTerminal::interrupt()
{
  interrupter_->signal();
}

void
PseudoTerminal::clearInterrupt()
{
  interrupter_->clear();
}

} // namespace roomscan
