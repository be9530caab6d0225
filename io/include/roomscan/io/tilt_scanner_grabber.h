// SPDX-License-Identifier: BSD-3-Clause
// TiltScannerGrabber: a pcl::Grabber for the tilting LMS200 (serial telegrams + tilt-unit CAN frames).
#pragma once

#include <roomscan/io/lms2xx_codec.h>
#include <roomscan/io/tilt_sweep_assembler.h>
#include <roomscan/io/transport.h>
#include <roomscan/point_types.h>

#include <pcl/common/time.h>
#include <pcl/io/grabber.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

namespace roomscan {

class SerialPort;

/** \brief Parameters of TiltScannerGrabber (TiltScannerGrabber::Params). */
struct TiltScannerGrabberParams
{
  TiltSweepAssembler::Params assembler; ///< pairing, mirror offset, keep_partial
  std::uint32_t can_base_id = 0x300;    ///< tilt unit base identifier
  bool startup = true;                  ///< live: run the LMS start-up sequence in start()
  int streaming_baud = 500000;          ///< live: rate requested from the LMS (9600/19200/38400/500000)
  int ack_timeout_ms = 60;              ///< live: ACK of a request (listing: 60 ms) [ms]
  int reply_timeout_ms = 3000;          ///< live: reply after the ACK (mode changes up to 3 s) [ms]
  int retries = 3;                      ///< live: tries per request (no ACK or NAK), >= 1
  bool realtime = false;                ///< recording: pace by the CAN log and the telegram rate
  /** \brief \throws std::invalid_argument naming roomscan::TiltScannerGrabber::Params::<field> */
  void validate() const;
};

/** \brief Acquires sweeps of the tilting LMS200 from its serial line and the tilt unit's CAN bus, live or
  * from a recording (DIR/serial.bin + DIR/can.log), and publishes each as an organized cloud.
  *
  * Signals (register with registerCallback<Sig>() or a std::function<Sig>):
  * - sig_cb_sweep_scan: `void(const pcl::PointCloud<roomscan::PointScan>::ConstPtr&)`, one per sweep
  *   (rows = measurements, columns = beams, NaN for no return, tilt and range per point);
  * - sig_cb_sweep_xyz: `void(const pcl::PointCloud<pcl::PointXYZ>::ConstPtr&)`, the same sweep as XYZ;
  * - sig_cb_scan_line: `void(const pcl::PointCloud<roomscan::PointScan>::ConstPtr& line, std::uint32_t sweep,
  *   std::uint32_t row)`, one per measurement as soon as the assembler has projected it (its tags are known):
  *   1 row x beams (width = beams, height = 1), NaN for no return, the tilt of every beam; `sweep` (also
  *   header.seq) = the header.seq of the sweep it belongs to, `row` (also every point's `line`) = its row
  *   there; header.stamp = host receive time of its telegram [us]. (A signature of its own: pcl::Grabber
  *   tells signals apart by type, so it cannot be the sweep's.)
  *   The lines of a sweep, in order, are exactly that sweep's rows except its NaN rows (telegrams lost or
  *   dropped for want of a tilt angle give no line), and all of them are delivered before the sweep's
  *   own signals. Unless keep_partial, the lead-in before the first turn gives no lines, while the lines of
  *   the sweep still open when a recording ends (or stop() is called) were delivered though that sweep is
  *   not. Lines are built only while this signal has slots (a slot connected later gets the next ones).
  *
  * Threading contract: start() runs the live start-up sequence in the calling thread (it throws there;
  * runStartupSequence() is the same code for callers with transports of their own), then one grabber thread
  * reads both transports (interleaved, with short timeouts), decodes, assembles and calls every callback.
  * Callbacks therefore run in the grabber thread, one at a time, in data order (the lines of a sweep, then
  * the sweep as PointScan, then as XYZ), and must not block for long: data waits in the transports
  * meanwhile, and a line callback has one measurement time (26.6 ms) on average. Each published cloud is new
  * and never changed afterwards, so callbacks may keep it. Inside a callback it is safe to call isRunning(),
  * getStatistics(), getFramesPerSecond() and stop() (which then only requests the stop; the thread ends
  * after the callback).
  * stop() and the destructor may be called from any other thread at any moment, also mid-telegram: they
  * interrupt the transports and join the thread. start/stop must not race with each other.
  * A recording ends by itself: isRunning() turns false once both files are consumed and the last sweep
  * was published (unless keep_partial, the unfinished last sweep is dropped).
  */
class TiltScannerGrabber : public pcl::Grabber
{
public:
  using sig_cb_sweep_scan = void(const pcl::PointCloud<PointScan>::ConstPtr&);
  using sig_cb_sweep_xyz = void(const pcl::PointCloud<pcl::PointXYZ>::ConstPtr&);
  using sig_cb_scan_line = void(const pcl::PointCloud<PointScan>::ConstPtr&, std::uint32_t, std::uint32_t);

  using Params = TiltScannerGrabberParams;

  /** \brief Live devices: opens the serial device at `baud` (the LMS's current rate; 9600 after power-on)
    * and a SocketCAN interface. \throws IOError, DeviceError (no SocketCAN, no such interface)
    */
  TiltScannerGrabber(const std::string& serial_path, int baud, const std::string& can_interface,
                     const Params& params = Params());

  /** \brief A recording: the raw serial capture and the candump log. \throws IOError when a file is missing */
  static std::unique_ptr<TiltScannerGrabber> fromRecording(const std::string& serial_file, const std::string& can_log,
                                                           const Params& params = Params());

  /** \brief Any transports (e.g. a pty-backed SerialPort and a socketpair CAN transport).
    * \param[in] serial_out where start-up requests go (null: no start-up sequence)
    * \param[in] recording true for files: CAN frames are released in step with the telegram indices
    */
  TiltScannerGrabber(ByteSource::Ptr serial_in, ByteSink::Ptr serial_out, CanFrameSource::Ptr can, const Params& params,
                     const std::string& name, bool recording = false);

  ~TiltScannerGrabber() noexcept override;

  /** \brief Live: start-up sequence, then the thread. \throws DeviceError when the LMS does not answer */
  void start() override;
  void stop() override;
  bool isRunning() const override;
  std::string getName() const override { return name_; }
  float getFramesPerSecond() const override;

  /** \brief The LMS start-up sequence start() runs on a live device: variant 180 deg / 0.5 deg (3Bh),
    * installation mode (20h 00h), read configuration (74h), configuration with real-time indices and mm
    * (77h), baud rate params.streaming_baud (20h 4xh; then `port` follows), continuous output (20h 24h).
    * Each request waits params.ack_timeout_ms for the ACK and params.reply_timeout_ms for the reply, and is
    * sent up to params.retries times. Runs in the calling thread; interrupting `in` aborts it.
    * \param[in] in the LMS's output (e.g. the SerialPort, or a wrapper that also keeps the bytes)
    * \param[in] out where the requests go
    * \param[in] port switched to the streaming rate after the LMS acknowledged it; null: no rate change
    * \param[in,out] codec decodes `in`; reset first, it keeps what followed the last reply (the first telegrams)
    * \param[in] params timeouts, retries and streaming_baud
    * \param[in] device name of the device in messages (e.g. its path)
    * \throws DeviceError when the LMS does not answer or refuses a request
    */
  static void runStartupSequence(ByteSource& in, ByteSink& out, SerialPort* port, Lms2xxCodec& codec,
                                 const Params& params, const std::string& device);

  /** \brief Copies of the decoder's and the assembler's counters (thread-safe). */
  LmsDecoderStatistics getDecoderStatistics() const;
  TiltSweepStatistics getStatistics() const;
  std::uint64_t getCanFramesRead() const { return can_frames_.load(); }
  /** \brief Message of the error that ended the thread, empty when none. */
  std::string getLastError() const;

private:
  void initialize();
  void run();
  /** Publishes the ready lines and sweeps in data order. */
  void publishReady();
  void publish(const AssembledSweep& sweep);
  void publishLine(const AssembledLine& line);

  std::string name_;
  Params params_;
  bool recording_ = false;
  ByteSource::Ptr serial_in_;
  ByteSink::Ptr serial_out_;
  std::shared_ptr<SerialPort> serial_port_; ///< set when serial_in_ is a SerialPort (baud changes)
  CanFrameSource::Ptr can_;
  Lms2xxCodec codec_;
  TiltSweepAssembler assembler_;

  std::thread thread_;
  std::atomic<bool> stop_requested_{false};
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> can_frames_{0};
  mutable std::mutex mutex_; ///< guards the copies below and frequency_
  LmsDecoderStatistics decoder_stats_;
  TiltSweepStatistics assembler_stats_;
  std::string last_error_;
  pcl::EventFrequency frequency_;

  boost::signals2::signal<sig_cb_sweep_scan>* sweep_scan_signal_ = nullptr;
  boost::signals2::signal<sig_cb_sweep_xyz>* sweep_xyz_signal_ = nullptr;
  boost::signals2::signal<sig_cb_scan_line>* scan_line_signal_ = nullptr;
};

} // namespace roomscan
