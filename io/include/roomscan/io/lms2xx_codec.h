// SPDX-License-Identifier: BSD-3-Clause
// SICK LMS2xx serial telegrams: CRC16, framing, incremental decoder, B0 measured values, requests and replies.
#pragma once

// Pure codec: no I/O, no threads, no PCL (the fuzzers compile this file alone).
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace roomscan {

/** \brief Byte values and command codes of the LMS2xx telegram listing (SICK 8007954, V2.30). */
namespace lms {
constexpr std::uint8_t kStx = 0x02;            ///< first byte of every telegram
constexpr std::uint8_t kAck = 0x06;            ///< raw acknowledge byte, not framed
constexpr std::uint8_t kNak = 0x15;            ///< raw "bad CRC" byte, not framed
constexpr std::uint8_t kReplyBit = 0x80;       ///< reply code = command | 80h; reply address = address | 80h
constexpr std::uint8_t kDeviceAddress = 0x00;  ///< default LMS address (host -> LMS)
constexpr std::uint8_t kReplyAddress = 0x80;   ///< address byte of replies of the default LMS
constexpr std::size_t kMaxLength = 812;        ///< largest accepted length field [bytes]
constexpr std::size_t kOverhead = 6;           ///< STX, address, 2 length bytes, 2 CRC bytes [bytes]
constexpr std::size_t kConfigurationSize = 34; ///< configuration data of 77h/F4h/F7h [bytes]
constexpr std::size_t kStatusDataSize = 152;   ///< B1h data before the status byte (S1 Table 7-34) [bytes]

// Host requests.
constexpr std::uint8_t kReset = 0x10;
constexpr std::uint8_t kOperatingMode = 0x20;
constexpr std::uint8_t kRequestValues = 0x30;
constexpr std::uint8_t kStatus = 0x31;
constexpr std::uint8_t kVariant = 0x3B;
constexpr std::uint8_t kReadConfiguration = 0x74;
constexpr std::uint8_t kConfiguration = 0x77;
// Replies.
constexpr std::uint8_t kPowerOnReply = 0x90;
constexpr std::uint8_t kResetReply = 0x91;
constexpr std::uint8_t kIncorrectCommandReply = 0x92;
constexpr std::uint8_t kOperatingModeReply = 0xA0;
constexpr std::uint8_t kMeasuredValuesReply = 0xB0;
constexpr std::uint8_t kStatusReply = 0xB1;
constexpr std::uint8_t kVariantReply = 0xBB;
constexpr std::uint8_t kReadConfigurationReply = 0xF4;
constexpr std::uint8_t kConfigurationReply = 0xF7;

// Sub-modes of the operating-mode command 20h.
constexpr std::uint8_t kModeInstallation = 0x00;     ///< + 8-byte password
constexpr std::uint8_t kModeDiagnostic = 0x10;       ///<
constexpr std::uint8_t kModeContinuous = 0x24;       ///< all values of every scan, continuously
constexpr std::uint8_t kModeOnRequest = 0x25;        ///< values on request only (power-on default)
constexpr std::uint8_t kModePartialScans = 0x2A;     ///< partial scans directly after measurement
constexpr std::uint8_t kModeTestPassword = 0x30;     ///< + 8-byte password
constexpr std::uint8_t kModeBaud38400 = 0x40;        ///<
constexpr std::uint8_t kModeBaud19200 = 0x41;        ///<
constexpr std::uint8_t kModeBaud9600 = 0x42;         ///< power-on default rate
constexpr std::uint8_t kModeBaud500000 = 0x48;       ///< RS-422 only
constexpr const char* kDefaultPassword = "SICK_LMS"; ///< factory password of installation mode

constexpr std::uint8_t kStatusOk = 0x10; ///< status byte "LMS type 6, no error"
} // namespace lms

/** \brief Result of every parse/decode function of this codec; never an exception on bad data. */
enum class LmsError : std::uint8_t
{
  None = 0,       ///< success
  BadFrame,       ///< not a complete telegram (no STX, size and length field disagree)
  BadCrc,         ///< CRC mismatch
  WrongCommand,   ///< the telegram is another command/reply than the parser handles
  WrongSize,      ///< the data field has the wrong size for this command
  LengthMismatch, ///< B0: the value count disagrees with the telegram length
  IndexMismatch,  ///< B0: the length says real-time indices are on/off, but the caller said otherwise
  ReservedUnit,   ///< B0: unit bits 14-15 hold a reserved code (1x)
  BadValue        ///< a field holds a value the listing does not allow (e.g. a variant of 90 deg)
};

/** \brief Short English description of an LmsError ("bad CRC", ...). */
const char* lmsErrorString(LmsError error);

/** \brief SICK's CRC16 of the telegram listing (§9): generator 8005h over a sliding 2-byte window,
  * register starts at 0. Covers STX up to and including the last data (status) byte; sent low byte first.
  * \param[in] data bytes (may be nullptr when size is 0)
  * \param[in] size number of bytes
  * \return the CRC ("123456789" gives A656h, no bytes give 0)
  */
std::uint16_t lmsCrc16(const std::uint8_t* data, std::size_t size);

/** \brief One framed telegram without STX, length and CRC. */
struct LmsTelegram
{
  std::uint8_t address = 0;       ///< 00h..7Fh from the host, address | 80h from the LMS
  std::uint8_t command = 0;       ///< command or reply code
  std::vector<std::uint8_t> data; ///< bytes between command and CRC; in replies the last one is the status byte
};

/** \brief Frames a telegram: STX, address, little-endian length (1 + data size), command, data, CRC.
  * \throws std::invalid_argument when data has more than 65534 bytes (no 16-bit length field)
  */
std::vector<std::uint8_t> encodeLmsTelegram(std::uint8_t address, std::uint8_t command,
                                            const std::vector<std::uint8_t>& data);

/** \brief As encodeLmsTelegram(), appending to out (streams without reallocation per telegram). */
void appendLmsTelegram(std::vector<std::uint8_t>& out, std::uint8_t address, std::uint8_t command,
                       const std::uint8_t* data, std::size_t size);

/** \brief Decodes exactly one complete telegram (STX .. CRC, nothing before or after).
  * \return None, BadFrame (size, STX or length field wrong) or BadCrc
  */
LmsError decodeLmsTelegram(const std::uint8_t* bytes, std::size_t size, LmsTelegram& telegram);

/** \brief What the incremental decoder found next in the byte stream. */
struct LmsEvent
{
  enum class Type : std::uint8_t
  {
    Telegram, ///< a telegram with a good CRC, in `telegram`
    Ack,      ///< a raw 06h between telegrams
    Nak       ///< a raw 15h between telegrams
  };
  Type type = Type::Telegram;
  LmsTelegram telegram; ///< valid for Type::Telegram only
};

/** \brief Counters of an Lms2xxCodec since construction or reset(). Every fed byte ends up in exactly one of
  * telegram_bytes, acks, naks or bytes_skipped, or is still buffered.
  */
struct LmsDecoderStatistics
{
  std::uint64_t bytes_fed = 0;      ///< all bytes passed to feed()
  std::uint64_t telegrams_ok = 0;   ///< telegrams with a good CRC
  std::uint64_t telegram_bytes = 0; ///< bytes inside those telegrams (STX to CRC)
  std::uint64_t crc_failures = 0;   ///< complete candidate telegrams whose CRC did not match
  std::uint64_t bad_lengths = 0;    ///< candidate headers with length 0 or above Params::max_length
  std::uint64_t bytes_skipped = 0;  ///< bytes discarded while searching for a telegram
  std::uint64_t acks = 0;           ///< raw ACK bytes between telegrams
  std::uint64_t naks = 0;           ///< raw NAK bytes between telegrams
};

/** \brief Incremental LMS2xx telegram decoder: feed it arbitrary chunks of the serial stream, pull events.
  *
  * Search: a 2-byte window looks for STX followed by the expected address; the length must be 1 ..
  * max_length; the CRC must match. A rejected candidate (bad length or CRC) drops only its STX byte and the
  * search resumes at the next byte, so a good telegram starting inside the bytes of a bad one is not lost.
  * ACK (06h) and NAK (15h) bytes met while searching are reported as events (handshake of every request).
  * They are meaningful only while a host waits for the answer to a request: the bytes of a rejected
  * telegram are searched again, and a 06h/15h among them is reported too.
  *
  * A false header with a long length field makes the decoder wait for that many bytes (so a corrupted length
  * delays the telegrams after it but never swallows them); a driver that sees the line idle for longer than
  * the LMS's 14 ms inter-byte limit can call dropPendingHeader(), and at the end of the stream finish().
  *
  * Not thread-safe; one instance per stream. No I/O, no allocation per telegram once the buffers are warm
  * (reuse the LmsEvent passed to next()).
  */
class Lms2xxCodec
{
public:
  struct Params
  {
    std::uint8_t address = lms::kReplyAddress; ///< expected address byte (80h: replies of LMS 0; 00h: host requests)
    bool any_address = false;                  ///< accept any address byte after STX (CRC still checked)
    std::size_t max_length = lms::kMaxLength;  ///< largest length field accepted [bytes], 1..65535
    bool report_handshake = true;              ///< report 06h/15h as events; false: count them as skipped bytes

    /** \brief \throws std::invalid_argument naming roomscan::Lms2xxCodec::Params::max_length */
    void validate() const;
  };

  Lms2xxCodec();
  explicit Lms2xxCodec(const Params& params);

  void setParams(const Params& params); ///< \throws std::invalid_argument; keeps buffered bytes
  const Params& getParams() const { return params_; }

  /** \brief Appends bytes to the internal buffer; call next() until it returns false. */
  void feed(const std::uint8_t* data, std::size_t size);

  /** \brief Feeds and calls on_event for every event found. \return number of events */
  std::size_t feed(const std::uint8_t* data, std::size_t size, const std::function<void(const LmsEvent&)>& on_event);

  /** \brief The next telegram, ACK or NAK in the buffered bytes.
    * \param[out] event overwritten (its data vector's capacity is reused)
    * \return false when more bytes are needed
    */
  bool next(LmsEvent& event);

  /** \brief Gives up on a candidate header that waits for more bytes (its STX counts as skipped). */
  void dropPendingHeader();

  /** \brief The stream has ended: from now on next() rejects every candidate that waits for more bytes (its
    * STX counts as skipped) and searches on, so the telegrams buffered behind a false header are returned and
    * getBufferedSize() ends at 0. A telegram cut off by the end is not returned. The next feed() of at least
    * one byte ends this state.
    */
  void finish() { end_of_stream_ = true; }

  /** \brief Bytes fed but not yet consumed (a partial telegram or a header waiting for its data). */
  std::size_t getBufferedSize() const { return buffer_.size() - pos_; }

  const LmsDecoderStatistics& getStatistics() const { return stats_; }

  /** \brief Drops buffered bytes and zeroes the statistics. */
  void reset();

private:
  /** What the bytes at pos_ (an STX) are. */
  enum class Candidate : std::uint8_t
  {
    Telegram,  ///< a telegram with a good CRC, copied into the event and consumed
    Rejected,  ///< another address, a bad length or a bad CRC
    Incomplete ///< plausible so far, more bytes are needed to decide
  };
  Candidate matchTelegram(LmsEvent& event);

  Params params_;
  std::vector<std::uint8_t> buffer_;
  std::size_t pos_ = 0;        ///< first unconsumed byte of buffer_
  bool end_of_stream_ = false; ///< finish() was called and no byte came since
  LmsDecoderStatistics stats_;
};

// ---------------------------------------------------------------------------------------------
// B0h measured values
// ---------------------------------------------------------------------------------------------

/** \brief Unit of distance values (count word bits 14-15, configuration block E). */
enum class LmsUnit : std::uint8_t
{
  Centimetre = 0, ///< max 80 m in the 13-bit modes
  Millimetre = 1  ///< standard setting; 8/16/32 m
};

/** \brief Measuring mode (configuration block D): how a distance word splits into distance and flag bits. */
enum class LmsMeasuringMode : std::uint8_t
{
  FieldsAndDazzle8m = 0x00,   ///< bits 0-12 distance; 13 field A, 14 field B, 15 dazzle (default)
  Reflector8Levels8m = 0x01,  ///< bits 0-12 distance; 13-15 reflector value in 8 levels
  FieldsABC8m = 0x02,         ///< bits 0-12 distance; 13 field A, 14 field B, 15 field C
  Reflector4Levels16m = 0x03, ///< bits 0-13 distance; 14-15 reflector value in 4 levels
  FieldsAB16m = 0x04,         ///< bits 0-13 distance; 14 field A, 15 field B
  Reflector2Levels32m = 0x05, ///< bits 0-14 distance; 15 reflector (as sicktoolbox; S1's table prints 0-13)
  FieldA32m = 0x06,           ///< bits 0-14 distance; 15 field A
  Immediate32m = 0x0F         ///< bits 0-14 distance; bit 15 unused (immediate transmission)
};

/** \brief The mode of a configuration byte. \return false for codes not listed (e.g. 3Fh reflectivity) */
bool lmsMeasuringModeFromCode(std::uint8_t code, LmsMeasuringMode& mode);

/** \brief Number of distance bits of a mode: 13 (8 m/80 m), 14 (16 m) or 15 (32 m). */
int lmsDistanceBits(LmsMeasuringMode mode);

/** \brief Smallest distance code that is not a range in this mode: 1FF7h, 3FF7h or 7FF7h
  * ("measured value > maximum"; the codes above it are no stop signal, dazzle, overflow, ...).
  */
std::uint16_t lmsFirstErrorCode(LmsMeasuringMode mode);

/** \brief Meaning of a distance code (after the flag bits are removed). */
enum class LmsRangeCode : std::uint8_t
{
  Valid = 0,    ///< a range
  OverRange,    ///< xFF7h: measured value > maximum
  ChannelError, ///< xFFAh: error reading channel 1
  SnrTooSmall,  ///< xFFBh: signal-to-noise ratio too small
  Overflow,     ///< xFFDh: operation overflow
  Dazzle,       ///< xFFEh: dazzling
  NoReturn,     ///< xFFFh: not valid, no stop signal
  OtherError    ///< xFF8h, xFF9h, xFFCh: reserved codes
};

/** \brief Classifies a distance code of the given mode. */
LmsRangeCode lmsClassifyDistance(std::uint16_t distance, LmsMeasuringMode mode);

/** \brief Range in metres of a distance code, or quiet NaN for any code >= lmsFirstErrorCode(mode). */
double lmsRangeMetres(std::uint16_t distance, LmsUnit unit, LmsMeasuringMode mode);

/** \brief The distance word a scanner would send for a range (simulator side).
  * \param[in] metres range [m]; NaN gives the "no stop signal" code xFFFh; +inf and ranges at or beyond
  *            the mode's maximum give xFF7h ("measured value > maximum"); negative ranges give 0
  * \param[in] flags flag bits, already shifted down (bit 0 = the mode's lowest flag bit); extra bits ignored
  */
std::uint16_t lmsDistanceWord(double metres, LmsUnit unit, LmsMeasuringMode mode, std::uint8_t flags = 0);

/** \brief A decoded B0h telegram (reply to 30h and continuous output). */
struct LmsMeasuredValues
{
  std::uint16_t count_word = 0;  ///< block A as received
  std::uint8_t partial_scan = 0; ///< bits 11-12: 0 = x.00, 1 = x.25, 2 = x.50, 3 = x.75 deg raster
  bool partial = false;          ///< bit 13: partial (interlaced) scan
  LmsUnit unit = LmsUnit::Millimetre;
  LmsMeasuringMode mode = LmsMeasuringMode::FieldsAndDazzle8m; ///< mode the words were split with
  std::vector<std::uint16_t> raw;                              ///< distance words as received, ascending angle
  std::vector<std::uint16_t> distance;                         ///< distance bits of each word
  std::vector<std::uint8_t> flags;                             ///< flag bits of each word, shifted down to bit 0
  bool has_indices = false;                                    ///< real-time indices present
  std::uint8_t scan_index = 0;                                 ///< mirror-rotation counter (mod 256), when has_indices
  std::uint8_t telegram_index = 0; ///< measured-value telegram counter (mod 256), when has_indices
  std::uint8_t status = 0;         ///< status byte (10h = no error)

  std::size_t size() const { return raw.size(); }
  /** \brief Range of value i [m], NaN for error codes. */
  double metres(std::size_t i) const { return lmsRangeMetres(distance[i], unit, mode); }
};

/** \brief Decodes the data of a B0h telegram (count word, values, [indices], status).
  * \param[in] with_indices whether "send real-time indices" is configured; the length is checked against it
  *            (2N+6 with, 2N+4 without) and a disagreement gives IndexMismatch
  * \return None, WrongCommand (not B0h), LengthMismatch, IndexMismatch or ReservedUnit
  */
LmsError decodeB0(const LmsTelegram& telegram, LmsMeasuringMode mode, bool with_indices, LmsMeasuredValues& out);

/** \brief As above on the data field alone (the bytes after the B0h command byte). */
LmsError decodeB0Data(const std::uint8_t* data, std::size_t size, LmsMeasuringMode mode, bool with_indices,
                      LmsMeasuredValues& out);

/** \brief A complete B0h telegram, byte-exact as an LMS sends it.
  * \param[in] values raw distance words (distance and flag bits, see lmsDistanceWord()), at most 1023
  * \param[in] partial_scan -1 for a complete scan, 0..3 for a partial scan of that raster (sets bit 13)
  * \param[in] address address byte (80h for the default LMS)
  * \throws std::invalid_argument for more than 1023 values or partial_scan outside -1..3
  */
std::vector<std::uint8_t> encodeB0(const std::vector<std::uint16_t>& values, LmsUnit unit, bool with_indices,
                                   std::uint8_t scan_index, std::uint8_t telegram_index,
                                   std::uint8_t status = lms::kStatusOk, int partial_scan = -1,
                                   std::uint8_t address = lms::kReplyAddress);

/** \brief As encodeB0(), appending to out. */
void appendB0(std::vector<std::uint8_t>& out, const std::uint16_t* values, std::size_t count, LmsUnit unit,
              bool with_indices, std::uint8_t scan_index, std::uint8_t telegram_index,
              std::uint8_t status = lms::kStatusOk, int partial_scan = -1, std::uint8_t address = lms::kReplyAddress);

// ---------------------------------------------------------------------------------------------
// Requests (host -> LMS) and their parsers (simulator side)
// ---------------------------------------------------------------------------------------------

/** \brief 20h request: sub-mode and its parameters (password for 00h/30h, none for most). */
struct LmsOperatingModeRequest
{
  std::uint8_t mode = lms::kModeOnRequest;
  std::vector<std::uint8_t> parameters;
};

/** \brief 20h with any sub-mode and raw parameters. */
std::vector<std::uint8_t> encodeOperatingModeRequest(std::uint8_t mode,
                                                     const std::vector<std::uint8_t>& parameters = {},
                                                     std::uint8_t address = lms::kDeviceAddress);

/** \brief 20h/00h installation mode with the password. \throws std::invalid_argument unless 8 characters */
std::vector<std::uint8_t> encodeInstallationModeRequest(const std::string& password = lms::kDefaultPassword,
                                                        std::uint8_t address = lms::kDeviceAddress);

/** \brief 20h/24h: continuous output of all values. */
std::vector<std::uint8_t> encodeContinuousModeRequest(std::uint8_t address = lms::kDeviceAddress);

/** \brief 20h/25h: values on request only. */
std::vector<std::uint8_t> encodeOnRequestModeRequest(std::uint8_t address = lms::kDeviceAddress);

/** \brief 20h/40h, 41h, 42h or 48h. \throws std::invalid_argument unless baud is 9600, 19200, 38400, 500000 */
std::vector<std::uint8_t> encodeBaudRateRequest(int baud, std::uint8_t address = lms::kDeviceAddress);

/** \brief The 20h sub-mode of a baud rate. \throws std::invalid_argument for other rates */
std::uint8_t lmsBaudRateMode(int baud);

/** \brief The baud rate of a 20h sub-mode, 0 when the mode is not a baud-rate mode. */
int lmsBaudRateFromMode(std::uint8_t mode);

/** \brief Parses a 20h request. \return None, WrongCommand */
LmsError parseOperatingModeRequest(const LmsTelegram& telegram, LmsOperatingModeRequest& request);

/** \brief Scan angle and resolution (3Bh request, BBh reply). */
struct LmsVariant
{
  std::uint16_t angle = 180;     ///< scan angle [deg]: 100 or 180
  std::uint16_t resolution = 50; ///< angular resolution [1/100 deg]: 25, 50 or 100
};

/** \brief Number of values per scan of a variant (181 for 180/1, 361 for 180/0.5, 401 for 100/0.25). */
int lmsValueCount(const LmsVariant& variant);

/** \brief 3Bh. \throws std::invalid_argument for an angle other than 100/180 or resolution other than 25/50/100 */
std::vector<std::uint8_t> encodeVariantRequest(const LmsVariant& variant, std::uint8_t address = lms::kDeviceAddress);

/** \brief Parses a 3Bh request. \return None, WrongCommand, WrongSize */
LmsError parseVariantRequest(const LmsTelegram& telegram, LmsVariant& variant);

/** \brief The 34 configuration bytes of 74h/77h/F4h/F7h (blocks A..A4 of S1 Table 7-122).
  * bytes[i] is request payload byte i + 1 (payload byte 0 is the 77h command).
  */
struct LmsConfiguration
{
  static constexpr std::size_t kBlankingOffset = 0;           ///< block A, WORD [cm]
  static constexpr std::size_t kAvailabilityOffset = 4;       ///< block C, bit 1 = send real-time indices
  static constexpr std::size_t kModeOffset = 5;               ///< block D, measuring mode
  static constexpr std::size_t kUnitOffset = 6;               ///< block E, 00h cm, 01h mm
  static constexpr std::size_t kMultipleEvaluationOffset = 9; ///< block H, 1..125
  static constexpr std::uint8_t kRealtimeIndicesBit = 0x02;

  std::array<std::uint8_t, lms::kConfigurationSize> bytes{};

  /** \brief Zero blocks except unit = mm and multiple evaluation = 2 (the listing's defaults). */
  static LmsConfiguration defaults();

  bool getRealtimeIndices() const { return (bytes[kAvailabilityOffset] & kRealtimeIndicesBit) != 0; }
  void setRealtimeIndices(bool on);
  std::uint8_t getMeasuringMode() const { return bytes[kModeOffset]; } ///< raw code, see lmsMeasuringModeFromCode()
  void setMeasuringMode(LmsMeasuringMode mode) { bytes[kModeOffset] = static_cast<std::uint8_t>(mode); }
  std::uint8_t getUnit() const { return bytes[kUnitOffset]; } ///< raw code: 0 cm, 1 mm, 2 reserved
  void setUnit(LmsUnit unit) { bytes[kUnitOffset] = static_cast<std::uint8_t>(unit); }
  std::uint16_t getBlanking() const; ///< [cm]
  void setBlanking(std::uint16_t blanking);

  /** \brief What a tilt-scanning grabber needs: real-time indices on, the given mode, millimetres.
    * The other blocks are kept (read them with 74h first).
    */
  void configureForStreaming(LmsMeasuringMode mode = LmsMeasuringMode::FieldsAndDazzle8m);

  bool operator==(const LmsConfiguration& other) const { return bytes == other.bytes; }
  bool operator!=(const LmsConfiguration& other) const { return bytes != other.bytes; }
};

/** \brief 77h: define the configuration (needs installation mode first). */
std::vector<std::uint8_t> encodeConfigurationRequest(const LmsConfiguration& configuration,
                                                     std::uint8_t address = lms::kDeviceAddress);

/** \brief Parses a 77h request. \return None, WrongCommand, WrongSize */
LmsError parseConfigurationRequest(const LmsTelegram& telegram, LmsConfiguration& configuration);

/** \brief 74h: read the configuration (reply F4h). */
std::vector<std::uint8_t> encodeReadConfigurationRequest(std::uint8_t address = lms::kDeviceAddress);

/** \brief 31h: status (reply B1h). */
std::vector<std::uint8_t> encodeStatusRequest(std::uint8_t address = lms::kDeviceAddress);

/** \brief 30h/01h: one scan (reply B0h). */
std::vector<std::uint8_t> encodeScanRequest(std::uint8_t address = lms::kDeviceAddress);

/** \brief 10h: reset (replies 91h, then 90h). */
std::vector<std::uint8_t> encodeResetRequest(std::uint8_t address = lms::kDeviceAddress);

/** \brief True when the telegram is the request `command` with no data (31h, 74h, 10h). */
bool isLmsRequest(const LmsTelegram& telegram, std::uint8_t command);

// ---------------------------------------------------------------------------------------------
// Replies (LMS -> host) and their encoders (simulator side)
// ---------------------------------------------------------------------------------------------

/** \brief A0h: reply to 20h. */
struct LmsOperatingModeReply
{
  bool success = true; ///< data byte 00h = switched, 01h = failed (wrong password, fault)
  std::uint8_t status = lms::kStatusOk;
};
std::vector<std::uint8_t> encodeOperatingModeReply(const LmsOperatingModeReply& reply,
                                                   std::uint8_t address = lms::kReplyAddress);
/** \return None, WrongCommand, WrongSize, BadValue (result byte neither 00h nor 01h) */
LmsError parseOperatingModeReply(const LmsTelegram& telegram, LmsOperatingModeReply& reply);

/** \brief BBh: reply to 3Bh. */
struct LmsVariantReply
{
  bool success = true; ///< 01h = success, 00h = aborted
  LmsVariant variant;
  std::uint8_t status = lms::kStatusOk;
};
std::vector<std::uint8_t> encodeVariantReply(const LmsVariantReply& reply, std::uint8_t address = lms::kReplyAddress);
/** \return None, WrongCommand, WrongSize, BadValue */
LmsError parseVariantReply(const LmsTelegram& telegram, LmsVariantReply& reply);

/** \brief F7h: reply to 77h (accepted flag and the configuration now in force). */
struct LmsConfigurationReply
{
  bool accepted = true; ///< 01h = accepted, 00h = not accepted
  LmsConfiguration configuration;
  std::uint8_t status = lms::kStatusOk;
};
std::vector<std::uint8_t> encodeConfigurationReply(const LmsConfigurationReply& reply,
                                                   std::uint8_t address = lms::kReplyAddress);
/** \return None, WrongCommand, WrongSize, BadValue */
LmsError parseConfigurationReply(const LmsTelegram& telegram, LmsConfigurationReply& reply);

/** \brief F4h: reply to 74h. */
std::vector<std::uint8_t> encodeReadConfigurationReply(const LmsConfiguration& configuration,
                                                       std::uint8_t status = lms::kStatusOk,
                                                       std::uint8_t address = lms::kReplyAddress);
/** \return None, WrongCommand, WrongSize */
LmsError parseReadConfigurationReply(const LmsTelegram& telegram, LmsConfiguration& configuration,
                                     std::uint8_t& status);

/** \brief B1h: reply to 31h. Only the software version (CHAR[7]) and the operating mode (next byte) are
  * decoded; the remaining bytes of the 152-byte block are kept raw.
  */
struct LmsStatusReply
{
  std::string software_version = "V02.10 "; ///< 7 characters
  std::uint8_t operating_mode = lms::kModeOnRequest;
  std::vector<std::uint8_t> data; ///< the whole block before the status byte (parse fills it)
  std::uint8_t status = lms::kStatusOk;
};
/** \brief B1h with the version and mode at their places, the rest of the 152 bytes zero (or taken from
  * reply.data when it has 152 bytes). */
std::vector<std::uint8_t> encodeStatusReply(const LmsStatusReply& reply, std::uint8_t address = lms::kReplyAddress);
/** \return None, WrongCommand, WrongSize (fewer than 8 data bytes before the status) */
LmsError parseStatusReply(const LmsTelegram& telegram, LmsStatusReply& reply);

/** \brief 92h "not acknowledge, incorrect command": `02 80 02 00 92 <status> CRC`. */
std::vector<std::uint8_t> encodeIncorrectCommandReply(std::uint8_t status = lms::kStatusOk,
                                                      std::uint8_t address = lms::kReplyAddress);

/** \brief 91h: reset acknowledged. */
std::vector<std::uint8_t> encodeResetReply(std::uint8_t status = lms::kStatusOk,
                                           std::uint8_t address = lms::kReplyAddress);

/** \brief 90h power-on telegram with its ASCII text (the listing's example: "LMS200;301063;V02.10 "). */
std::vector<std::uint8_t> encodePowerOnReply(const std::string& text = "LMS200;301063;V02.10 ",
                                             std::uint8_t status = lms::kStatusOk,
                                             std::uint8_t address = lms::kReplyAddress);

/** \brief The status byte of a reply (its last data byte). \return false when the reply has no data */
bool lmsReplyStatus(const LmsTelegram& telegram, std::uint8_t& status);

} // namespace roomscan
