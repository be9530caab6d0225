// SPDX-License-Identifier: BSD-3-Clause
// The tilt unit's CAN frames (ANGLE_TAG, TURN, STATUS of TILT_UNIT.md) and candump log lines.
#pragma once

// Pure codec: no I/O, no threads, no PCL (the fuzzers compile this file alone).
#include <roomscan/io/can_frame.h>

#include <cstdint>
#include <string>
#include <variant>

namespace roomscan {

constexpr double kTiltTickDegrees = 0.09;           ///< one encoder tick [deg]
constexpr std::uint32_t kTiltDefaultBaseId = 0x300; ///< default base identifier of the tilt unit

/** \brief Encoder ticks to radians (positive = nose up). */
double tiltTicksToRadians(std::int32_t ticks);
/** \brief Radians to the nearest encoder tick (saturates at the i32 range). */
std::int32_t tiltRadiansToTicks(double radians);
/** \brief STATUS tilt speed (0.01 deg/s) to rad/s. */
double tiltSpeedToRadiansPerSecond(std::int16_t centidegrees_per_second);

/** \brief ANGLE_TAG (base+1, dlc 8): the encoder position at the start of a measurement. */
struct AngleTag
{
  std::uint8_t telegram_index = 0; ///< LMS real-time telegram index of that measurement (mod 256)
  bool increasing = false;         ///< flags bit 0: tilt angle increasing
  bool moving = false;             ///< flags bit 1
  bool encoder_fault = false;      ///< flags bit 7
  std::int32_t encoder_ticks = 0;  ///< position at the start of the measurement [0.09 deg], 0 = level
  std::uint16_t dsp_clock = 0;     ///< DSP clock at that start [ms], wraps

  double radians() const { return tiltTicksToRadians(encoder_ticks); }
  bool operator==(const AngleTag& o) const;
};

/** \brief TURN (base+2, dlc 8): the tilt direction reversed. */
struct TurnEvent
{
  std::uint8_t telegram_index = 0; ///< last measurement that started before the turn
  bool increasing = false;         ///< new direction: true = now increasing
  std::int32_t encoder_ticks = 0;  ///< position at the turn [0.09 deg]
  std::uint16_t dsp_clock = 0;     ///< DSP clock at the turn [ms], wraps

  double radians() const { return tiltTicksToRadians(encoder_ticks); }
  bool operator==(const TurnEvent& o) const;
};

/** \brief State byte of STATUS. */
enum class TiltState : std::uint8_t
{
  Idle = 0,
  Sweeping = 1,
  Fault = 2
};

/** \brief STATUS (base+3, dlc 4). */
struct TiltStatus
{
  TiltState state = TiltState::Idle;
  std::int16_t speed = 0; ///< tilt speed [0.01 deg/s], signed

  double radiansPerSecond() const { return tiltSpeedToRadiansPerSecond(speed); }
  bool operator==(const TiltStatus& o) const;
};

/** \brief Any frame of the tilt unit. */
using TiltCanMessage = std::variant<AngleTag, TurnEvent, TiltStatus>;

/** \brief Why a frame was not decoded. */
enum class TiltCanError : std::uint8_t
{
  None = 0,
  UnknownId, ///< not base+1..base+3 (also every extended, remote or error frame)
  WrongDlc,  ///< known id, wrong length
  BadValue   ///< a byte outside its range (TURN direction not 0/1, STATUS state > 2)
};

/** \brief Short English description of a TiltCanError. */
const char* tiltCanErrorString(TiltCanError error);

/** \brief Encodes and decodes the tilt unit's frames; stateless apart from the base identifier. */
class TiltCanCodec
{
public:
  struct Params
  {
    std::uint32_t base_id = kTiltDefaultBaseId; ///< ANGLE_TAG is base+1; base+3 must fit 11 bits (0..0x7FC)
    /** \brief \throws std::invalid_argument naming roomscan::TiltCanCodec::Params::base_id */
    void validate() const;
  };

  TiltCanCodec();
  explicit TiltCanCodec(const Params& params);
  void setParams(const Params& params); ///< \throws std::invalid_argument
  const Params& getParams() const { return params_; }

  std::uint32_t angleTagId() const { return params_.base_id + 1; }
  std::uint32_t turnId() const { return params_.base_id + 2; }
  std::uint32_t statusId() const { return params_.base_id + 3; }

  CanFrame encode(const AngleTag& tag) const;
  CanFrame encode(const TurnEvent& turn) const;
  CanFrame encode(const TiltStatus& status) const;
  CanFrame encode(const TiltCanMessage& message) const;

  /** \brief Decodes a frame; never throws. \param[out] message set only on success */
  TiltCanError decode(const CanFrame& frame, TiltCanMessage& message) const;

private:
  Params params_;
};

// ---------------------------------------------------------------------------------------------
// candump log lines: "(1436509052.249713) can0 301#0102030405060708"
// ---------------------------------------------------------------------------------------------

/** \brief One line of a candump -l log. */
struct CandumpRecord
{
  std::int64_t timestamp_ns = 0; ///< time since the epoch [ns] (the log has microseconds, or ns with -N)
  std::string interface = "can0";
  CanFrame frame;
};

/** \brief Why a candump line was not parsed. */
enum class CandumpError : std::uint8_t
{
  None = 0,
  NotAFrame,    ///< empty line or one not starting with '(' (canplayer skips these too)
  BadTimestamp, ///< no "(seconds.fraction)" with 6 or 9 fraction digits
  BadInterface, ///< missing interface name
  BadId,        ///< identifier not 3 (standard) or 8 (extended) hex digits, or no '#'
  BadData,      ///< odd number of hex digits, non-hex characters, more than 8 bytes, bad RTR length
  Unsupported,  ///< CAN FD ("##") or CAN XL frames
  TrailingText  ///< unexpected text after the frame (only " R"/" T" are allowed)
};

/** \brief Short English description of a CandumpError. */
const char* candumpErrorString(CandumpError error);

/** \brief Formats a record as candump -l does: "(%010llu.%06llu) iface ID#DATA" (upper-case hex, no newline).
  * Standard ids get 3 digits, extended ids 8; remote frames are "ID#R" (+ the length when not 0).
  */
std::string formatCandumpLine(const CandumpRecord& record);

/** \brief Parses one line (trailing "\r", "\n", spaces and " R"/" T" direction markers are accepted).
  * Never throws; on error record is unspecified.
  */
CandumpError parseCandumpLine(const std::string& line, CandumpRecord& record);

} // namespace roomscan
