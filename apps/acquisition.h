// SPDX-License-Identifier: BSD-3-Clause
// Shared by record, replay and grab: stop on SIGINT/SIGTERM, grabber options, per-sweep output, the pipeline.
#pragma once

#include "plane_options.h"

#include <roomscan/filters/scan_smoothing.h>
#include <roomscan/io/tilt_scanner_grabber.h>

#include <CLI/CLI.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace roomscan::apps {

/** \brief While alive, SIGINT and SIGTERM only set a flag (the previous handlers come back afterwards).
  * Blocking reads are not cut short, so loops poll requested() between reads with short timeouts.
  */
class StopOnSignal
{
public:
  StopOnSignal();
  ~StopOnSignal();
  StopOnSignal(const StopOnSignal&) = delete;
  StopOnSignal& operator=(const StopOnSignal&) = delete;

  /** \brief True once SIGINT or SIGTERM arrived since construction. */
  static bool requested();
};

/** \brief --mirror-offset and --keep-partial (the assembler's), shared by replay and grab. */
void addAssemblerOptions(CLI::App& app, TiltScannerGrabber::Params& params);

/** \brief What replay and grab do with each sweep. */
struct SweepOutputOptions
{
  std::string out_dir;           ///< DIR of DIR/sweep_0000.pcd, ...
  bool smooth = false;           ///< ScanSmoothing before writing
  bool extract = false;          ///< GridPlaneSegmentation: label field + DIR/sweep_0000_planes.json
  bool force = false;            ///< DIR may hold sweeps of an earlier run: they are removed first
  ScanSmoothingParams smoothing; ///< mirror_offset is taken from the assembler's
  PlaneOptions planes;
};

/** \brief -o/--out-dir, --smooth with --window, --max-jump, --relative-jump, --symmetric, and --extract with the
  * options of `roomscan extract` (addPlaneOptions()), in option groups.
  */
void addSweepOutputOptions(CLI::App& app, SweepOutputOptions& options);

/** \brief What a sweep pipeline hands each sweep to, on the pipeline's (the calling) thread. */
class SweepConsumer
{
public:
  virtual ~SweepConsumer() = default;
  /** \brief Called once the grabber started, before the first sweep. \throws IOError */
  virtual void begin() {}
  /** \brief The next sweep (counted from 0). \throws IOError, DataError */
  virtual void consume(const pcl::PointCloud<PointScan>::ConstPtr& sweep) = 0;
  /** \brief Sweeps consumed so far. */
  virtual std::size_t consumed() const = 0;
  /** \brief The run failed before any sweep: undo what begin() left behind. */
  virtual void abandon() {}
};

/** \brief Writes sweep k (counted from 0) as DIR/sweep_kkkk.pcd (binary PointScan, atomically): smoothed first
  * with --smooth; with --extract the planes are extracted from the (smoothed) sweep, the PCD gets a `label`
  * (plane id, -1 = none) and an `rgb` field, and DIR/sweep_kkkk_planes.json is the document of
  * `roomscan extract --planes`.
  */
class SweepWriter : public SweepConsumer
{
public:
  /** \param[in] mirror_offset the assembler's [m], used by the smoothing \throws std::invalid_argument */
  SweepWriter(const SweepOutputOptions& options, double mirror_offset);

  /** \brief Creates the output directory when missing. \throws IOError */
  void createDirectory();
  /** \brief Removes the output directory again when createDirectory() made it and nothing was written into it (a
    * run that fails leaves nothing behind). */
  void removeDirectoryIfUnused() const;
  /** \brief Writes the next sweep. \throws IOError, DataError */
  void write(const pcl::PointCloud<PointScan>::ConstPtr& sweep);

  void begin() override { createDirectory(); }
  void consume(const pcl::PointCloud<PointScan>::ConstPtr& sweep) override { write(sweep); }
  std::size_t consumed() const override { return written_; }
  void abandon() override { removeDirectoryIfUnused(); }

  std::size_t written() const { return written_; }
  /** \brief Planes found in each written sweep (--extract only). */
  const std::vector<std::size_t>& planesPerSweep() const { return planes_per_sweep_; }
  bool extracts() const { return options_.extract; }

private:
  SweepOutputOptions options_;
  ScanSmoothingParams smoothing_;
  GridPlaneParams planes_;
  std::size_t written_ = 0;
  bool created_directory_ = false; ///< createDirectory() made the output directory
  std::vector<std::size_t> planes_per_sweep_;
};

/** \brief Runs grabber (start() included) and hands its sweeps to consumer until the recording ends,
  * max_sweeps were consumed (0 = no limit) or SIGINT/SIGTERM arrives; the sweeps acquired by then are still
  * consumed. The grabber thread only queues sweeps (at most 4; it waits when the consumer lags behind), this
  * thread consumes them. Calls consumer.begin() once the grabber started.
  * \throws DeviceError (start-up), IOError (consuming, or the device failed), DataError (consuming, or a stream
  * that held data but gave no sweep, with what was missing)
  */
void acquireSweeps(TiltScannerGrabber& grabber, SweepConsumer& consumer, std::size_t max_sweeps = 0);

/** \brief acquireSweeps() into writer (smoothed, extracted and written), then the statistics JSON (sweeps,
  * serial, telegrams, tags, turns, ..., planes_per_sweep with --extract) on stdout.
  * \return 0 \throws as acquireSweeps()
  */
int runSweepPipeline(TiltScannerGrabber& grabber, SweepWriter& writer, std::size_t max_sweeps = 0);

} // namespace roomscan::apps
