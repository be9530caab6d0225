// SPDX-License-Identifier: BSD-3-Clause
// Pairs LMS telegrams with the tilt unit's ANGLE_TAGs by telegram index and assembles organized sweeps.
#pragma once

#include <roomscan/io/lms2xx_codec.h>
#include <roomscan/io/tilt_can_codec.h>
#include <roomscan/point_types.h>

#include <pcl/point_cloud.h>

#include <cstdint>
#include <deque>
#include <map>
#include <vector>

namespace roomscan {

/** \brief Counters of a TiltSweepAssembler since construction or reset(). */
struct TiltSweepStatistics
{
  std::uint64_t telegrams = 0;                ///< B0 telegrams fed
  std::uint64_t telegrams_used = 0;           ///< telegrams that became a row
  std::uint64_t telegrams_exact = 0;          ///< both angles straight from ANGLE_TAG / TURN frames
  std::uint64_t telegrams_interpolated = 0;   ///< an angle interpolated between neighbouring tags (tag lost)
  std::uint64_t telegrams_extrapolated = 0;   ///< end angle extrapolated from the tilt speed (flagged)
  std::uint64_t telegrams_dropped_no_tag = 0; ///< no usable start angle: dropped (row stays NaN)
  std::uint64_t telegrams_missing = 0;        ///< gaps in the telegram index sequence (lost on the serial line)
  std::uint64_t telegrams_duplicate = 0;      ///< a telegram index seen twice while pending (first kept)
  std::uint64_t telegrams_late = 0;           ///< a telegram older than the closed history (ignored)
  std::uint64_t telegrams_bad = 0;            ///< no real-time indices, or a value count of no LMS variant
  std::uint64_t tags = 0;                     ///< ANGLE_TAG frames fed
  std::uint64_t tags_matched = 0;             ///< used telegrams whose own ANGLE_TAG arrived
  std::uint64_t tags_missing = 0;             ///< used telegrams whose own ANGLE_TAG never arrived
  std::uint64_t tags_duplicate = 0;           ///< identical repeats (ignored)
  std::uint64_t tags_conflicting = 0;         ///< a second, different tag for the same index (first kept)
  std::uint64_t tags_late = 0;                ///< tags for already closed measurements
  std::uint64_t tags_fault = 0;               ///< tags with the encoder-fault flag (not used)
  std::uint64_t turns = 0;                    ///< TURN frames fed (duplicates excluded)
  std::uint64_t turns_duplicate = 0;          ///< repeats of a known TURN
  std::uint64_t turns_late = 0;               ///< TURN frames that came after their turn was passed
  std::uint64_t turns_lost = 0;               ///< turns detected from the ANGLE_TAG direction flags alone
  std::uint64_t status_frames = 0;            ///< STATUS frames fed
  std::uint64_t sweeps = 0;                   ///< sweeps emitted (partial ones included when kept)
  std::uint64_t sweeps_partial_dropped = 0;   ///< partial sweeps (lead-in, end of stream) dropped
  std::uint64_t rows_missing = 0;             ///< NaN rows of emitted sweeps (lost or dropped telegrams)
};

/** \brief How a sweep ended. */
enum class SweepEnd : std::uint8_t
{
  Turn,       ///< a TURN frame
  LostTurn,   ///< a turn detected from the direction flags (its TURN frame was lost)
  EndOfStream ///< flush() (a partial sweep)
};

/** \brief One sweep as the assembler emits it. */
struct AssembledSweep
{
  pcl::PointCloud<PointScan>::Ptr cloud; ///< organized: rows = measurements, columns = beams; NaN for no return
  std::int64_t first_measurement = 0;    ///< unwrapped telegram index of row 0 (telegram index = this mod 256)
  std::int64_t timestamp_ns = 0;         ///< timestamp passed with the first telegram of the sweep [ns]
  bool partial = false;                  ///< did not start and end at a turn
  SweepEnd end = SweepEnd::Turn;
  std::size_t rows_missing = 0; ///< rows without a telegram (all NaN, tilt NaN)
};

/** \brief One measurement as the assembler projected it: the row it becomes in its sweep. */
struct AssembledLine
{
  pcl::PointCloud<PointScan>::Ptr cloud; ///< 1 row x beams, NaN for no return, tilt of every beam; header.seq =
                                         ///< sweep, header.stamp = timestamp_ns / 1000; point.line = row
  std::int64_t measurement = 0;          ///< unwrapped telegram index (telegram index = this mod 256)
  std::int64_t timestamp_ns = 0;         ///< timestamp passed with the telegram [ns]
  std::uint32_t sweep = 0;               ///< header.seq of the sweep this row will be part of
  std::uint32_t row = 0;                 ///< row of that sweep
};

/** \brief Pairs decoded B0 telegrams with ANGLE_TAG / TURN / STATUS frames of the tilt unit and assembles
  * organized sweeps (TILT_UNIT.md). Pure: no threads, no I/O; feed both streams in any interleaving.
  *
  * Pairing is by telegram index only: indices are unwrapped (mod 256) relative to the newest index seen, so
  * the two streams may be skewed by up to +-127 measurements. A telegram waits in a bounded queue until the
  * tag of its own measurement (start angle) and of the next one (end angle) are known, or until max_wait
  * newer measurements were seen. A lost tag is interpolated between the nearest tags on both sides (at most
  * max_interpolation_gap away, same direction, no turn between); a missing end angle with no tag after it
  * is extrapolated from the tilt speed (recent tags, else STATUS) and counted; a telegram without a usable
  * start angle is dropped and counted, never given a guessed angle. Each beam's tilt is interpolated
  * between start and end angle by its firing time (whole degrees in the first mirror rotation, half
  * degrees in the second) and the point is R(tilt) * ((0, 0, mirror_offset) + r d(a)).
  *
  * A sweep closes at each TURN (the turn lies between its telegram index and the next). When the
  * direction flag of the tags changes without a TURN frame within max_wait measurements, the turn is
  * detected, counted as lost and the sweep closed there. Rows are the measurements of the sweep in order;
  * a measurement without a telegram is a NaN row, so a sweep has as many rows as measurements.
  *
  * Lines (off by default, setLineOutput()): every measurement that becomes a row is also queued as a line
  * at the moment it is projected, before later measurements are; popLine() returns them oldest first. A line
  * carries the number its sweep will have (AssembledLine::sweep, the sweep cloud's header.seq) and its row;
  * the lines of sweep k are queued before sweep k is closed. Rows of the lead-in before the first turn are
  * not queued unless keep_partial (that sweep is never emitted); the sweep in progress at flush() is dropped
  * unless keep_partial, but its lines were queued already. Dropped telegrams give no line.
  *
  * Not thread-safe; one instance per stream pair.
  */
class TiltSweepAssembler
{
public:
  using Cloud = pcl::PointCloud<PointScan>;

  struct Params
  {
    double mirror_offset = 0.0;     ///< mirror centre above the tilt axis [m]
    double mirror_period = 0.01332; ///< LMS mirror rotation period T [s], > 0
    bool keep_partial = false;      ///< also emit the lead-in before the first TURN and the end of stream
    std::size_t history = 64;       ///< telegrams waiting for tags, at most [measurements], 2..128
    int max_wait = 8;               ///< close a telegram once this many newer measurements were seen, 1..history
    int max_interpolation_gap = 4;  ///< farthest neighbouring tag used for a lost tag [measurements], 1..64
    /** \brief \throws std::invalid_argument naming roomscan::TiltSweepAssembler::Params::<field> */
    void validate() const;
  };

  TiltSweepAssembler();
  explicit TiltSweepAssembler(const Params& params);

  void setParams(const Params& params); ///< \throws std::invalid_argument; call before feeding
  const Params& getParams() const { return params_; }

  /** \brief Feeds one decoded B0 telegram (real-time indices must be on).
    * \param[in] timestamp_ns any time stamp of the caller (host receive time); copied to the sweep
    */
  void addTelegram(const LmsMeasuredValues& values, std::int64_t timestamp_ns = 0);
  /** \brief Feeds one decoded frame of the tilt unit. */
  void addCanMessage(const TiltCanMessage& message);

  /** \brief End of both streams: closes the waiting telegrams with what is known and ends the current
    * sweep: at a turn known after its last telegram (a complete sweep whose last rows were lost), else at the
    * end of the stream (a partial sweep, emitted only when keep_partial).
    */
  void flush();

  /** \brief The next finished sweep, oldest first. \return false when none is ready */
  bool popSweep(AssembledSweep& sweep);
  /** \brief Number of finished sweeps not popped yet. */
  std::size_t readySweeps() const { return ready_.size(); }

  /** \brief Also queue each projected measurement as a line (costs one copy of each row). Disabling drops
    * the lines not popped yet. Kept by reset().
    */
  void setLineOutput(bool enabled);
  bool getLineOutput() const { return line_output_; }
  /** \brief The next projected line, oldest first. \return false when none is ready */
  bool popLine(AssembledLine& line);
  /** \brief Number of lines not popped yet. */
  std::size_t readyLines() const { return lines_.size(); }

  const TiltSweepStatistics& getStatistics() const { return stats_; }
  /** \brief Forgets everything (queue, tags, sweep in progress, statistics). */
  void reset();

  /** \brief Firing time of value j of an n-value telegram after the start of its measurement [s], and the
    * measurement's duration [s] (TILT_UNIT.md). \return false for a value count of no LMS2xx variant
    */
  static bool beamTiming(int n, int j, double period, double& time, double& duration, double& angle_deg);

private:
  struct Pending
  {
    std::int64_t seq = 0;
    std::int64_t timestamp_ns = 0;
    std::vector<float> ranges; ///< [m], NaN for no return
  };
  struct Tag
  {
    std::int32_t ticks = 0;
    int direction = 0; ///< +1 increasing, -1 decreasing
  };
  struct Turn
  {
    bool real = false; ///< from a TURN frame (else detected)
    std::int32_t ticks = 0;
    int direction = 0; ///< new direction
  };
  struct Anchor
  {
    bool known = false;
    bool exact = false;
    bool extrapolated = false;
    double ticks = 0.0;
    int direction = 0;
  };
  struct Geometry
  {
    int n = 0;
    std::vector<double> sin_a, cos_a, fraction;
  };

  std::int64_t unwrap(std::uint8_t index);
  void process(bool flushing);
  bool ready(std::int64_t s) const;
  bool realAnchor(std::int64_t s, Anchor& anchor) const; ///< start of s from a tag or a TURN
  Anchor startAnchor(std::int64_t s) const;
  Anchor endAnchor(std::int64_t s, const Anchor& start) const;
  Anchor interpolate(std::int64_t s) const;
  bool boundaryBetween(std::int64_t lo, std::int64_t hi) const; ///< any turn b with lo < b < hi
  void detectLostTurns(std::int64_t s, bool aged);
  void finalize(const Pending& p);
  void closeSweep(SweepEnd end, std::int64_t end_seq);
  void prune();
  const Geometry* geometry(int n);

  Params params_;
  TiltSweepStatistics stats_;
  std::deque<Pending> pending_;
  std::map<std::int64_t, Tag> tags_;
  std::map<std::int64_t, Turn> turns_; ///< key: first measurement after the turn
  bool have_ref_ = false;
  std::int64_t ref_ = 0; ///< newest unwrapped index seen
  bool have_final_ = false;
  std::int64_t last_final_ = 0; ///< newest closed telegram index
  std::int64_t last_seen_telegram_ = 0;
  bool have_seen_telegram_ = false;
  double rate_ticks_ = 0.0; ///< |ticks| per measurement from recent tags, 0 = unknown
  double status_rate_ticks_ = 0.0;
  // Sweep in progress.
  bool sweep_open_ = false;
  bool sweep_started_at_turn_ = false;
  std::int64_t sweep_first_ = 0;
  std::int64_t sweep_timestamp_ = 0;
  bool have_frontier_ = false;
  std::int64_t frontier_ = 0; ///< newest turn boundary a sweep was closed at
  std::map<std::int64_t, std::vector<PointScan>> rows_;
  int width_ = 0;
  std::deque<AssembledSweep> ready_;
  bool line_output_ = false;
  std::deque<AssembledLine> lines_;
  std::vector<Geometry> geometries_;
};

} // namespace roomscan
