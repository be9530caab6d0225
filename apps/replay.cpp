// SPDX-License-Identifier: BSD-3-Clause
// roomscan replay: sweeps from a recording (raw LMS serial capture + candump CAN log) through the grabber.
#include "acquisition.h"
#include "command.h"

#include <roomscan/io/tilt_scanner_grabber.h>

namespace roomscan::apps {

namespace {

struct ReplayOptions
{
  std::string serial, can;
  TiltScannerGrabber::Params params;
  SweepOutputOptions output;
};

int
runReplay(const ReplayOptions& o)
{
  o.params.validate();
  SweepWriter writer(o.output, o.params.assembler.mirror_offset);
  auto grabber = TiltScannerGrabber::fromRecording(o.serial, o.can, o.params);
  return runSweepPipeline(*grabber, writer);
}

} // namespace

Runner
addReplay(CLI::App& sub)
{
  auto o = std::make_shared<ReplayOptions>();
  sub.add_option("--serial", o->serial, "Raw LMS serial capture (serial.bin)")->required();
  sub.add_option("--can", o->can, "candump -l log of the tilt unit (can.log)")->required();
  addAssemblerOptions(sub, o->params);
  sub.add_flag("--realtime", o->params.realtime, "Pace the replay like the live device");
  addSweepOutputOptions(sub, o->output);
  return [o] { return runReplay(*o); };
}

} // namespace roomscan::apps
