// SPDX-License-Identifier: BSD-3-Clause
// roomscan grab: the live pipeline (LMS200 serial line + tilt unit CAN bus -> sweeps), or the same on a recording.
#include "acquisition.h"
#include "command.h"

#include <roomscan/io/tilt_scanner_grabber.h>

#include <memory>

namespace roomscan::apps {

namespace {

struct GrabOptions
{
  std::string serial, can, recording;
  int baud = 9600;
  std::size_t sweeps = 0;
  bool no_startup = false;
  TiltScannerGrabber::Params params;
  SweepOutputOptions output;
};

int
runGrab(GrabOptions& o)
{
  if (o.recording.empty() && (o.serial.empty() || o.can.empty()))
    throw std::invalid_argument("grab needs --serial DEV and --can IF (live), or --recording DIR");
  if (o.baud <= 0)
    throw std::invalid_argument("--baud must be > 0, got " + std::to_string(o.baud));
  o.params.startup = !o.no_startup;
  o.params.validate();
  SweepWriter writer(o.output, o.params.assembler.mirror_offset);
  std::unique_ptr<TiltScannerGrabber> grabber;
  if (!o.recording.empty())
    grabber = TiltScannerGrabber::fromRecording(o.recording + "/serial.bin", o.recording + "/can.log", o.params);
  else
    grabber = std::make_unique<TiltScannerGrabber>(o.serial, o.baud, o.can, o.params);
  return runSweepPipeline(*grabber, writer, o.sweeps);
}

} // namespace

Runner
addGrab(CLI::App& sub)
{
  auto o = std::make_shared<GrabOptions>();
  auto* serial = sub.add_option("--serial", o->serial, "Serial device of the LMS200 (e.g. /dev/ttyUSB0)");
  auto* baud =
    sub.add_option("--baud", o->baud, "Current rate of the LMS [Bd] (9600 after power-on)")->capture_default_str();
  auto* can = sub.add_option("--can", o->can, "SocketCAN interface of the tilt unit (e.g. can0)");
  auto* streaming =
    sub.add_option("--streaming-baud", o->params.streaming_baud, "Rate the start-up sequence switches the LMS to [Bd]")
      ->capture_default_str();
  auto* no_startup =
    sub.add_flag("--no-startup", o->no_startup, "Skip the LMS start-up sequence (it already streams at --baud)");
  auto* recording =
    sub.add_option("--recording", o->recording,
                   "Instead of devices: DIR/serial.bin + DIR/can.log (roomscan record, simulate --record)");
  recording->excludes(serial)->excludes(can)->excludes(baud)->excludes(streaming)->excludes(no_startup);
  auto* realtime = sub.add_flag("--realtime", o->params.realtime, "With --recording: pace it like the live device");
  realtime->needs(recording);
  sub.add_option("--sweeps", o->sweeps, "Stop after this many sweeps (0 = at the end of a recording, or SIGINT)")
    ->capture_default_str();
  addAssemblerOptions(sub, o->params);
  addSweepOutputOptions(sub, o->output);
  return [o] { return runGrab(*o); };
}

} // namespace roomscan::apps
