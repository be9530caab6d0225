// SPDX-License-Identifier: BSD-3-Clause
// roomscan replay: sweeps from a recording (raw LMS serial capture + candump CAN log) through the grabber.
#include "command.h"

#include <roomscan/cloud_io.h>
#include <roomscan/exceptions.h>
#include <roomscan/io/tilt_scanner_grabber.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <thread>

namespace roomscan::apps {

namespace {

struct ReplayOptions
{
  std::string serial, can, out_dir;
  TiltScannerGrabber::Params params;
};

int
runReplay(ReplayOptions& o)
{
  o.params.validate();
  std::error_code ec;
  std::filesystem::create_directories(o.out_dir, ec);
  if (ec)
    throw IOError("cannot create output directory '" + o.out_dir + "': " + ec.message());
  auto grabber = TiltScannerGrabber::fromRecording(o.serial, o.can, o.params);
  std::size_t written = 0;
  std::string write_error;
  std::function<TiltScannerGrabber::sig_cb_sweep_scan> cb = [&](const pcl::PointCloud<PointScan>::ConstPtr& cloud) {
    char name[32];
    std::snprintf(name, sizeof(name), "/sweep_%04zu.pcd", written);
    try {
      savePCD(o.out_dir + name, *cloud);
      ++written;
    } catch (const std::exception& e) {
      write_error = describe(e);
      grabber->stop();
    }
  };
  grabber->registerCallback(cb);
  grabber->start();
  while (grabber->isRunning())
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  grabber->stop();
  if (!write_error.empty())
    throw IOError(write_error);
  if (!grabber->getLastError().empty())
    throw DataError(grabber->getLastError());
  const auto d = grabber->getDecoderStatistics();
  const auto s = grabber->getStatistics();
  const nlohmann::json j = {
    {"sweeps", written},
    {"sweeps_partial_dropped", s.sweeps_partial_dropped},
    {"serial",
     {{"bytes", d.bytes_fed},
      {"telegrams", d.telegrams_ok},
      {"crc_errors", d.crc_failures},
      {"bytes_skipped", d.bytes_skipped}}},
    {"telegrams",
     {{"received", s.telegrams},
      {"used", s.telegrams_used},
      {"exact", s.telegrams_exact},
      {"interpolated", s.telegrams_interpolated},
      {"extrapolated", s.telegrams_extrapolated},
      {"dropped_no_tag", s.telegrams_dropped_no_tag},
      {"missing", s.telegrams_missing},
      {"duplicate", s.telegrams_duplicate},
      {"late", s.telegrams_late},
      {"bad", s.telegrams_bad}}},
    {"tags",
     {{"received", s.tags},
      {"matched", s.tags_matched},
      {"missing", s.tags_missing},
      {"duplicate", s.tags_duplicate},
      {"conflicting", s.tags_conflicting},
      {"late", s.tags_late},
      {"fault", s.tags_fault}}},
    {"turns",
     {{"received", s.turns}, {"lost", s.turns_lost}, {"late", s.turns_late}, {"duplicate", s.turns_duplicate}}},
    {"can_frames", grabber->getCanFramesRead()},
    {"rows_missing", s.rows_missing}};
  std::printf("%s\n", j.dump(2).c_str());
  return 0;
}

} // namespace

Runner
addReplay(CLI::App& sub)
{
  auto o = std::make_shared<ReplayOptions>();
  sub.add_option("--serial", o->serial, "Raw LMS serial capture (serial.bin)")->required();
  sub.add_option("--can", o->can, "candump -l log of the tilt unit (can.log)")->required();
  sub.add_option("-o,--out-dir", o->out_dir, "Directory for sweep_0000.pcd, ...")->required();
  sub.add_option("--mirror-offset", o->params.assembler.mirror_offset, "Mirror centre above the tilt axis [m]")
    ->capture_default_str();
  sub.add_flag("--keep-partial", o->params.assembler.keep_partial,
               "Also write the partial sweeps (before the first and after the last turn)");
  sub.add_flag("--realtime", o->params.realtime, "Pace the replay like the live device");
  return [o] { return runReplay(*o); };
}

} // namespace roomscan::apps
