// SPDX-License-Identifier: BSD-3-Clause
// Serial line in raw mode (termios2, any baud rate incl. 500 kBd) and a pseudo-terminal for simulators.
#pragma once

#include <roomscan/io/transport.h>

#include <memory>
#include <string>

namespace roomscan {

namespace detail {
class UniqueFd;
class Interrupter;
} // namespace detail

/** \brief A serial device (e.g. /dev/ttyUSB0 or a pty slave) in raw 8N1 mode, no flow control.
  *
  * Baud rates with a Bxxx constant (9600, 19200, 38400, 500000, ...) are set through it; any other
  * positive rate goes through Linux's termios2 BOTHER interface. The LMS2xx uses 9600 (power-on),
  * 19200, 38400 and 500000 (RS-422 only).
  *
  * Threading: one reader thread and one writer thread may use the port at the same time; interrupt() from
  * any thread. open()/close()/setBaudRate() must not race with read()/write().
  */
class SerialPort
  : public ByteSource
  , public ByteSink
{
public:
  using Ptr = std::shared_ptr<SerialPort>;

  SerialPort();
  /** \brief Opens at once. \throws IOError, std::invalid_argument (baud <= 0) */
  SerialPort(const std::string& path, int baud);
  ~SerialPort() override;
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  /** \brief Opens the device non-blocking, raw, 8N1, CLOCAL|CREAD, and sets the baud rate.
    * \throws IOError naming the path (missing device, no permission, not a tty), std::invalid_argument
    */
  void open(const std::string& path, int baud = 9600);
  void close();
  bool isOpen() const;
  const std::string& getPath() const { return path_; }

  /** \brief Changes the line rate (e.g. to 500000 after the LMS acknowledged 20h/48h).
    * \param[in] baud [Bd], > 0 \throws IOError when not open or the driver refuses, std::invalid_argument
    */
  void setBaudRate(int baud);
  /** \brief The output rate the driver reports [Bd]. \throws IOError when not open */
  int getBaudRate() const;

  ReadResult read(std::uint8_t* buffer, std::size_t capacity, std::size_t& count, TransportTimeout timeout) override;
  std::size_t write(const std::uint8_t* data, std::size_t size, TransportTimeout timeout = kWaitForever) override;

  /** \brief Waits until all written bytes are transmitted (tcdrain). \throws IOError */
  void drain();
  /** \brief Discards received bytes not yet read (tcflush TCIFLUSH). \throws IOError */
  void flushInput();

  void interrupt() override;
  void clearInterrupt() override;

private:
  std::string path_;
  std::unique_ptr<detail::UniqueFd> fd_;
  std::unique_ptr<detail::Interrupter> interrupter_;
};

/** \brief The master side of a pseudo-terminal: what a simulated LMS reads and writes. Open the slave
  * (getSlavePath()) with SerialPort. The pair is put in raw mode at creation, and the object keeps a slave
  * descriptor of its own open, so the master never sees EIO while the client reopens the slave.
  *
  * Threading: as SerialPort.
  */
class PseudoTerminal
  : public ByteSource
  , public ByteSink
{
public:
  using Ptr = std::shared_ptr<PseudoTerminal>;

  /** \throws IOError when no pty can be allocated */
  PseudoTerminal();
  ~PseudoTerminal() override;
  PseudoTerminal(const PseudoTerminal&) = delete;
  PseudoTerminal& operator=(const PseudoTerminal&) = delete;

  /** \brief e.g. "/dev/pts/3". */
  const std::string& getSlavePath() const { return slave_path_; }
  /** \brief The rate the slave side was last set to [Bd] (a pty does not emulate timing). \throws IOError */
  int getSlaveBaudRate() const;

  ReadResult read(std::uint8_t* buffer, std::size_t capacity, std::size_t& count, TransportTimeout timeout) override;
  std::size_t write(const std::uint8_t* data, std::size_t size, TransportTimeout timeout = kWaitForever) override;

  void interrupt() override;
  void clearInterrupt() override;

private:
  std::string slave_path_;
  std::unique_ptr<detail::UniqueFd> master_;
  std::unique_ptr<detail::UniqueFd> slave_;
  std::unique_ptr<detail::Interrupter> interrupter_;
};

} // namespace roomscan
