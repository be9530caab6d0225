// SPDX-License-Identifier: BSD-3-Clause
// Stop on signals, grabber options, per-sweep output and the grabber pipeline shared by record, replay and grab.
#include "acquisition.h"
#include "smoothing_options.h"

#include <roomscan/cloud_io.h>
#include <roomscan/exceptions.h>
#include <roomscan/segmentation/grid_plane_segmentation.h>

#include <pcl/conversions.h>

#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <deque>
#include <algorithm>
#include <filesystem>
#include <regex>
#include <mutex>

namespace roomscan::apps {

namespace {

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");

extern "C" void
onStopSignal(int)
{
  g_stop.store(true);
}

struct sigaction g_old_int, g_old_term;

nlohmann::json
statisticsJson(const TiltScannerGrabber& grabber, const SweepWriter& writer)
{
  const auto d = grabber.getDecoderStatistics();
  const auto s = grabber.getStatistics();
  nlohmann::json j = {
    {"sweeps", writer.written()},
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
    {"can_frames", grabber.getCanFramesRead()},
    {"rows_missing", s.rows_missing}};
  if (writer.extracts())
    j["planes_per_sweep"] = writer.planesPerSweep();
  return j;
}

/** Why a stream that held data gave no sweep, from the grabber's counters: what was decoded, what was skipped, and
  * the first missing piece (telegrams, angle tags, a turning point, or their pairing). */
std::string
noSweepReason(const TiltScannerGrabber& grabber)
{
  const auto d = grabber.getDecoderStatistics();
  const auto s = grabber.getStatistics();
  const std::uint64_t turns = s.turns + s.turns_lost;
  std::string why;
  if (d.telegrams_ok == 0)
    why = "no LMS telegram was decoded";
  else if (s.tags == 0)
    why = "no tilt angle tag was read from the CAN log";
  else if (turns == 0)
    why = "no turning point was seen (a sweep ends at one)";
  else
    why = "the telegrams and the angle tags did not pair up";
  return "no sweep: " + why + " (serial: " + std::to_string(d.bytes_fed) + " bytes, " + std::to_string(d.telegrams_ok) +
         " telegrams, " + std::to_string(d.bytes_skipped) + " bytes skipped, " + std::to_string(d.crc_failures) +
         " with a bad CRC; CAN: " + std::to_string(grabber.getCanFramesRead()) + " frames, " + std::to_string(s.tags) +
         " angle tags, " + std::to_string(turns) + " turns; " + std::to_string(s.telegrams_dropped_no_tag) +
         " telegrams without a tag)";
}

} // namespace

// --- StopOnSignal ------------------------------------------------------------------------------

StopOnSignal::StopOnSignal()
{
  g_stop = false;
  struct sigaction action
  {};
  action.sa_handler = onStopSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;
  sigaction(SIGINT, &action, &g_old_int);
  sigaction(SIGTERM, &action, &g_old_term);
}

StopOnSignal::~StopOnSignal()
{
  sigaction(SIGINT, &g_old_int, nullptr);
  sigaction(SIGTERM, &g_old_term, nullptr);
}

bool
StopOnSignal::requested()
{
  return g_stop.load();
}

// --- options ------------------------------------------------------------------------------------

void
addAssemblerOptions(CLI::App& app, TiltScannerGrabber::Params& params)
{
  app.add_option("--mirror-offset", params.assembler.mirror_offset, "Mirror centre above the tilt axis [m]")
    ->capture_default_str();
  app.add_flag("--keep-partial", params.assembler.keep_partial,
               "Also write the partial sweeps (before the first and after the last turn)");
}

void
addSweepOutputOptions(CLI::App& app, SweepOutputOptions& o)
{
  app.add_option("-o,--out-dir", o.out_dir, "Directory for sweep_0000.pcd, ...")->required();
  app.add_flag("--force", o.force,
               "Use DIR even when it holds sweeps of an earlier run (they are removed first, so the run's sweeps are "
               "never mixed with older ones)");
  CLI::App* smoothing = app.add_option_group("Smoothing", "--smooth: edge-aware window average along each scan line");
  smoothing->add_flag("--smooth", o.smooth, "Smooth each sweep (roomscan smooth) before writing it");
  addSmoothingOptions(*smoothing, o.smoothing);
  CLI::App* extraction = app.add_option_group("Plane extraction", "--extract: grid-based plane extraction");
  extraction->add_flag("--extract", o.extract,
                       "Extract planes: label and rgb fields in the sweep, DIR/sweep_0000_planes.json (roomscan "
                       "extract --planes)");
  addPlaneOptions(*extraction, o.planes);
}

// --- SweepWriter --------------------------------------------------------------------------------

SweepWriter::SweepWriter(const SweepOutputOptions& options, double mirror_offset) : options_(options)
{
  smoothing_ = options_.smoothing;
  smoothing_.mirror_offset = static_cast<float>(mirror_offset);
  smoothing_.validate();
  planes_ = options_.planes.resolved();
  if (options_.out_dir.empty())
    throw std::invalid_argument("--out-dir must not be empty");
}

namespace {

/** The files of an earlier run in dir: sweep_NNNN.pcd and sweep_NNNN_planes.json. */
std::vector<std::filesystem::path>
earlierSweeps(const std::string& dir)
{
  static const std::regex kSweepFile("sweep_[0-9]{4,}(\\.pcd|_planes\\.json)");
  std::vector<std::filesystem::path> found;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec))
    if (std::regex_match(entry.path().filename().string(), kSweepFile))
      found.push_back(entry.path());
  std::sort(found.begin(), found.end());
  return found;
}

} // namespace

void
SweepWriter::createDirectory()
{
  const std::vector<std::filesystem::path> earlier = earlierSweeps(options_.out_dir);
  if (!earlier.empty() && !options_.force)
    throw std::invalid_argument("'" + options_.out_dir + "' already holds " + std::to_string(earlier.size()) +
                                " sweep file(s) of an earlier run (" + earlier.front().filename().string() +
                                ", ...); give --force to replace them, or another directory");
  for (const auto& f : earlier)
    std::filesystem::remove(f);
  std::error_code ec;
  created_directory_ = std::filesystem::create_directories(options_.out_dir, ec);
  if (ec)
    throw IOError("cannot create output directory '" + options_.out_dir + "': " + ec.message());
}

void
SweepWriter::removeDirectoryIfUnused() const
{
  std::error_code ec;
  if (created_directory_ && written_ == 0 && std::filesystem::is_empty(options_.out_dir, ec))
    std::filesystem::remove(options_.out_dir, ec);
}

void
SweepWriter::write(const pcl::PointCloud<PointScan>::ConstPtr& sweep)
{
  char base[32];
  std::snprintf(base, sizeof(base), "/sweep_%04zu", written_);
  const std::string pcd = options_.out_dir + base + ".pcd";
  pcl::PointCloud<PointScan>::ConstPtr cloud = sweep;
  if (options_.smooth) {
    pcl::PointCloud<PointScan>::Ptr smoothed(new pcl::PointCloud<PointScan>);
    ScanSmoothing<PointScan> smoothing(smoothing_);
    smoothing.setInputCloud(sweep);
    smoothing.filter(*smoothed);
    if (smoothed->size() != sweep->size())
      throw DataError("sweep " + std::to_string(written_) + " (" + std::to_string(sweep->width) + " x " +
                      std::to_string(sweep->height) + ") could not be smoothed");
    cloud = smoothed;
  }
  if (!options_.extract) {
    savePCD(pcd, *cloud);
    ++written_;
    return;
  }
  GridPlaneSegmentation<PointScan> seg;
  seg.setParams(planes_);
  seg.setInputCloud(cloud);
  std::vector<Plane> planes;
  seg.extract(planes);
  std::vector<int> labels(cloud->size(), -1);
  for (const auto& pl : planes)
    for (const auto i : pl.inliers)
      labels[i] = pl.id;
  pcl::PCLPointCloud2 blob, labelled;
  pcl::toPCLPointCloud2(*cloud, blob);
  withLabelFields(blob, labels, labelled);
  savePCD(pcd, labelled, cloud->sensor_origin_, cloud->sensor_orientation_);
  writeFileAtomic(options_.out_dir + base + "_planes.json",
                  planesDocument(pcd, cloud->size(), planes_, seg.getTiming(), seg.getStats(), planes).dump(1) + "\n");
  planes_per_sweep_.push_back(planes.size());
  ++written_;
}

// --- pipeline -----------------------------------------------------------------------------------

void
acquireSweeps(TiltScannerGrabber& grabber, SweepConsumer& consumer, std::size_t max_sweeps)
{
  constexpr std::size_t kQueueLimit = 4;
  StopOnSignal signals;
  std::mutex mutex;
  std::condition_variable cv;
  std::deque<pcl::PointCloud<PointScan>::ConstPtr> queue;
  std::size_t queued = 0;
  bool abandon = false;   // the writer gave up: the callback drops its sweep instead of waiting
  bool unbounded = false; // stopping: the callback queues without waiting, so stop() can join
  std::function<TiltScannerGrabber::sig_cb_sweep_scan> cb = [&](const pcl::PointCloud<PointScan>::ConstPtr& c) {
    std::unique_lock<std::mutex> lock(mutex);
    if (max_sweeps > 0 && queued >= max_sweeps)
      return;
    cv.wait(lock, [&] { return queue.size() < kQueueLimit || abandon || unbounded; });
    if (abandon)
      return;
    queue.push_back(c);
    ++queued;
    cv.notify_all();
    if (max_sweeps > 0 && queued == max_sweeps)
      grabber.stop(); // from the callback: only requests the stop
  };
  const boost::signals2::connection connection = grabber.registerCallback(cb);
  // Whatever ends this function: release a waiting callback, then stop and join the grabber thread.
  struct Guard
  {
    TiltScannerGrabber& grabber;
    std::mutex& mutex;
    std::condition_variable& cv;
    bool& abandon;
    const boost::signals2::connection& connection;
    ~Guard()
    {
      {
        std::lock_guard<std::mutex> lock(mutex);
        abandon = true;
      }
      cv.notify_all();
      try {
        grabber.stop();
      } catch (...) {
      }
      connection.disconnect();
    }
  } guard{grabber, mutex, cv, abandon, connection};

  grabber.start();
  consumer.begin();
  bool stopping = false;
  for (;;) {
    pcl::PointCloud<PointScan>::ConstPtr next;
    {
      std::unique_lock<std::mutex> lock(mutex);
      cv.wait_for(lock, std::chrono::milliseconds(20), [&] { return !queue.empty(); });
      if (!queue.empty()) {
        next = queue.front();
        queue.pop_front();
        cv.notify_all();
      }
    }
    if (next) {
      consumer.consume(next);
      continue;
    }
    if (!stopping && StopOnSignal::requested()) {
      stopping = true;
      {
        std::lock_guard<std::mutex> lock(mutex);
        unbounded = true;
      }
      cv.notify_all();
      grabber.stop(); // then write what is queued
      continue;
    }
    if (!grabber.isRunning()) {
      std::lock_guard<std::mutex> lock(mutex);
      if (queue.empty())
        break;
    }
  }
  grabber.stop();
  if (!grabber.getLastError().empty())
    throw IOError(grabber.getLastError());
  // A stream that held data but gave no sweep is an error that says what was missing (unless the user stopped it).
  if (consumer.consumed() == 0 && !StopOnSignal::requested() &&
      (grabber.getDecoderStatistics().bytes_fed > 0 || grabber.getCanFramesRead() > 0)) {
    consumer.abandon();
    throw DataError(noSweepReason(grabber));
  }
}

int
runSweepPipeline(TiltScannerGrabber& grabber, SweepWriter& writer, std::size_t max_sweeps)
{
  acquireSweeps(grabber, writer, max_sweeps);
  std::printf("%s\n", statisticsJson(grabber, writer).dump(2).c_str());
  return 0;
}

} // namespace roomscan::apps
