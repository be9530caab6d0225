// SPDX-License-Identifier: BSD-3-Clause
// The simulated LMS200 serial byte stream and tilt-unit CAN frames of a VirtualTiltScanner run.
#pragma once

#include <roomscan/io/lms2xx_codec.h>
#include <roomscan/io/tilt_can_codec.h>
#include <roomscan/io/transport.h>
#include <roomscan/sim/virtual_tilt_scanner.h>

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

namespace roomscan {

/** \brief What makeDeviceStreams() produces. */
struct DeviceStreamParams
{
  int sweeps = 1;               ///< full sweeps after the lead-in, >= 1
  int tail_measurements = 3;    ///< measurements after the last turn, so its sweep can be closed, >= 1
  bool startup_replies = false; ///< begin the serial stream with the replies to the grabber's start-up requests
  std::uint32_t can_base_id = kTiltDefaultBaseId; ///< tilt unit base identifier
  int baud = 500000;                              ///< serial rate used for the frame timing [Bd]
  double epoch = 1700000000.0;                    ///< candump time of simulation time 0 [s since 1970]
  /** \brief \throws std::invalid_argument naming roomscan::DeviceStreamParams::<field> */
  void validate() const;
};

/** \brief The two device streams of a simulated run (measurements 0 .. measurements-1, lead-in included). */
struct DeviceStreams
{
  std::vector<std::uint8_t> serial;          ///< LMS output: [start-up replies] + B0 telegrams
  std::vector<std::size_t> telegram_offset;  ///< byte offset of the telegram of measurement m in serial
  std::vector<double> telegram_time;         ///< start of transmission of telegram m [s]
  std::vector<TimedCanFrame> can;            ///< CAN frames in time order (timestamps: epoch + time)
  std::int64_t measurements = 0;             ///< number of measurements (= telegrams)
  std::int64_t first_full = 0;               ///< first measurement of the first full sweep (first TURN + 1)
  std::vector<std::int64_t> turn_boundaries; ///< first measurement after each turn
  std::size_t startup_bytes = 0;             ///< bytes before the first telegram
};

/** \brief Size of one 361-value B0 telegram with real-time indices [bytes] (TILT_UNIT.md timing). */
constexpr std::size_t kLms361TelegramBytes = 734;

/** \brief Renders the run as the LMS200 and the tilt DSP would send it (TILT_UNIT.md):
  * - serial: continuous B0 telegrams, real-time indices on, mm, status 10h; telegram index = measurement
  *   mod 256, scan index += 2 per telegram; distances from lmsDistanceWord() (NaN -> "no return" code);
  * - CAN: STATUS (sweeping, signed speed) at time 0 and after each turn, ANGLE_TAG for each measurement
  *   when its telegram has been transmitted (start + 2T + 734 bytes at `baud`), TURN at each turning
  *   point with the index of the last measurement started before it.
  * The lead-in before the first turn is included, so a consumer must drop it.
  * \throws std::invalid_argument for a scanner other than the LMS200 180/0.5 or bad params
  */
DeviceStreams makeDeviceStreams(const VirtualTiltScanner& scanner, const DeviceStreamParams& params);

/** \brief Writes DIR/serial.bin and DIR/can.log (candump -l format, interface `interface`), each atomically;
  * creates DIR when missing. \throws IOError
  */
void writeDeviceRecording(const DeviceStreams& streams, const std::string& dir, const std::string& interface = "can0");

/** \brief Pushes both streams into live transports in time order from the calling thread (one telegram or
  * one frame per write), so neither stream runs ahead of the other by more than the transport buffers.
  * The consumer must read both transports with timeouts. Pacing: none (as fast as the consumer reads).
  * \param[in] stop checked between writes; set it (and interrupt the transports) to end early
  * \return false when stopped or a write timed out
  * \throws IOError from the transports
  */
bool pushDeviceStreams(const DeviceStreams& streams, ByteSink& serial, CanFrameSink& can,
                       const std::atomic<bool>* stop = nullptr, TransportTimeout timeout = std::chrono::seconds(10));

/** \brief The simulated LMS's answer to a host request: ACK byte + reply telegram (variant 3Bh -> BBh, 20h ->
  * A0h, 74h -> F4h, 77h -> F7h, 31h -> B1h, 10h -> 91h), or a 92h reply for anything else.
  */
std::vector<std::uint8_t> simulatedLmsAnswer(const LmsTelegram& request);

} // namespace roomscan
