// SPDX-License-Identifier: BSD-3-Clause
// TiltSweepAssembler on the simulator's device streams: exact sweeps, faults, wraps, truncation.
#include <roomscan/sim/device_streams.h>
#include <roomscan/io/tilt_sweep_assembler.h>
#include <roomscan/sim/virtual_tilt_scanner.h>

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <set>

using namespace roomscan;

namespace {

const Scene&
office()
{
  static const Scene scene = Scene::load("office");
  return scene;
}

VirtualTiltScanner::Params
noiseFree(double mirror_offset = 0.0)
{
  VirtualTiltScanner::Params p;
  p.noise_sigma = 0.0;
  p.mirror_offset = mirror_offset;
  p.threads = 0;
  return p;
}

/** CAN frames with times relative to the run start [s]. */
struct TimedFrames
{
  std::vector<std::pair<double, CanFrame>> frames;
};

TimedFrames
relativeFrames(const DeviceStreams& s)
{
  TimedFrames out;
  const std::int64_t t0 = s.can.front().timestamp_ns;
  for (const auto& f : s.can)
    out.frames.emplace_back((f.timestamp_ns - t0) * 1e-9, f.frame);
  return out;
}

/** Decodes and feeds both streams in time order (a telegram at the start of its transmission). */
std::vector<AssembledSweep>
assemble(const DeviceStreams& s, const std::vector<std::uint8_t>& serial, TimedFrames can,
         const TiltSweepAssembler::Params& params, TiltSweepStatistics* stats = nullptr,
         std::size_t serial_end = std::string::npos)
{
  std::stable_sort(can.frames.begin(), can.frames.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  TiltSweepAssembler assembler(params);
  Lms2xxCodec codec;
  TiltCanCodec can_codec;
  LmsEvent event;
  LmsMeasuredValues values;
  std::size_t f = 0;
  const std::size_t end_byte = std::min(serial_end, serial.size());
  const auto feedSerial = [&](std::size_t begin, std::size_t end) {
    codec.feed(serial.data() + begin, end - begin);
    while (codec.next(event))
      if (event.type == LmsEvent::Type::Telegram &&
          decodeB0(event.telegram, LmsMeasuringMode::FieldsAndDazzle8m, true, values) == LmsError::None)
        assembler.addTelegram(values);
  };
  feedSerial(0, std::min(s.startup_bytes, end_byte));
  for (std::size_t m = 0; m <= s.telegram_offset.size(); ++m) {
    const double t = m < s.telegram_offset.size() ? s.telegram_time[m] : 1e300;
    for (; f < can.frames.size() && can.frames[f].first < t; ++f) {
      TiltCanMessage msg;
      if (can_codec.decode(can.frames[f].second, msg) == TiltCanError::None)
        assembler.addCanMessage(msg);
    }
    if (m == s.telegram_offset.size())
      break;
    const std::size_t begin = s.telegram_offset[m];
    const std::size_t end = m + 1 < s.telegram_offset.size() ? s.telegram_offset[m + 1] : serial.size();
    if (begin < end_byte)
      feedSerial(begin, std::min(end, end_byte));
  }
  codec.finish(); // the end of the serial stream: a header waiting for more bytes hides no telegram
  feedSerial(end_byte, end_byte);
  assembler.flush();
  std::vector<AssembledSweep> out;
  AssembledSweep sweep;
  while (assembler.popSweep(sweep))
    out.push_back(sweep);
  if (stats)
    *stats = assembler.getStatistics();
  return out;
}

struct Match
{
  std::size_t truth = 0;   ///< valid points of the simulator
  std::size_t matched = 0; ///< of them present and within tolerance
  std::size_t extra = 0;   ///< valid points where the simulator has none
  double max_error = 0.0;  ///< over matched points [m]
};

Match
compare(const pcl::PointCloud<PointScan>& got, const pcl::PointCloud<PointScan>& truth, double tol,
        const std::set<std::uint32_t>* skip_rows = nullptr)
{
  Match m;
  EXPECT_EQ(got.width, truth.width);
  EXPECT_EQ(got.height, truth.height);
  if (got.width != truth.width || got.height != truth.height)
    return m;
  for (std::uint32_t r = 0; r < truth.height; ++r) {
    if (skip_rows && skip_rows->count(r))
      continue;
    for (std::uint32_t c = 0; c < truth.width; ++c) {
      const PointScan& a = got.at(c, r);
      const PointScan& b = truth.at(c, r);
      EXPECT_EQ(a.beam, c);
      EXPECT_EQ(a.line, r);
      if (!std::isfinite(b.x)) {
        m.extra += std::isfinite(a.x) ? 1 : 0;
        continue;
      }
      ++m.truth;
      if (!std::isfinite(a.x))
        continue;
      const double e = (a.getVector3fMap() - b.getVector3fMap()).norm();
      if (e <= tol) {
        ++m.matched;
        m.max_error = std::max(m.max_error, e);
      }
    }
  }
  return m;
}

void
expectSweepsMatch(const std::vector<AssembledSweep>& got, const std::vector<SimulatedSweep>& truth, double tol,
                  double min_fraction = 0.999)
{
  ASSERT_EQ(got.size(), truth.size());
  for (std::size_t k = 0; k < got.size(); ++k) {
    const Match m = compare(*got[k].cloud, truth[k].cloud, tol);
    EXPECT_GT(m.truth, 50000u) << "sweep " << k;
    EXPECT_GE(static_cast<double>(m.matched), min_fraction * m.truth) << "sweep " << k;
    EXPECT_LE(m.extra, m.truth / 1000) << "sweep " << k;
    EXPECT_FALSE(got[k].partial);
  }
}

} // namespace

TEST(TiltSweepAssembler, ParamsValidateNamesField)
{
  TiltSweepAssembler::Params p;
  p.history = 1;
  try {
    p.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("roomscan::TiltSweepAssembler::Params::history = 1"), std::string::npos);
  }
  p = {};
  p.max_wait = 0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = {};
  p.mirror_period = 0.0;
  EXPECT_THROW(TiltSweepAssembler{p}, std::invalid_argument);
}

TEST(TiltSweepAssembler, BeamTimingFollowsTiltUnitSpec)
{
  // TILT_UNIT.md, "Timing of one measurement": value j of the 361 is beam angle a = j * 0.5 deg; the whole degrees
  // (j even) fire in the first mirror rotation at (a / 360) T, the half degrees (j odd) in the second at
  // T + (a / 360) T; one measurement lasts 2T. Written out here, not taken from ScannerModel, for every beam and
  // for the LMS200's period as well as another one (the period is a parameter of the assembler).
  for (const double T : {0.01332, 0.02}) {
    SCOPED_TRACE("T = " + std::to_string(T));
    for (int j = 0; j < 361; ++j) {
      const double a = 0.5 * j;
      const double expected = (j % 2 == 0 ? 0.0 : T) + a / 360.0 * T;
      double t = -1, d = -1, angle = -1;
      ASSERT_TRUE(TiltSweepAssembler::beamTiming(361, j, T, t, d, angle)) << "j = " << j;
      EXPECT_DOUBLE_EQ(angle, a) << "j = " << j;
      EXPECT_DOUBLE_EQ(t, expected) << "j = " << j;
      EXPECT_DOUBLE_EQ(d, 2 * T) << "j = " << j;
    }
  }
  // Spot values a reader can check by hand (T = 13.32 ms): 90 deg at T / 4, 0.5 deg just after T, 180 deg at T / 2,
  // and 179.5 deg, the last beam to fire, at T + 0.4986 T.
  double t = 0, d = 0, a = 0;
  ASSERT_TRUE(TiltSweepAssembler::beamTiming(361, 180, 0.01332, t, d, a));
  EXPECT_DOUBLE_EQ(t, 0.00333);
  ASSERT_TRUE(TiltSweepAssembler::beamTiming(361, 1, 0.01332, t, d, a));
  EXPECT_DOUBLE_EQ(t, 0.01332 + 0.0000185);
  ASSERT_TRUE(TiltSweepAssembler::beamTiming(361, 360, 0.01332, t, d, a));
  EXPECT_DOUBLE_EQ(t, 0.00666);
  ASSERT_TRUE(TiltSweepAssembler::beamTiming(361, 359, 0.01332, t, d, a));
  EXPECT_DOUBLE_EQ(t, 0.01332 + 0.0066415);
  // Out of range: no LMS2xx sends 360 values, and there is no value 361 or -1.
  EXPECT_FALSE(TiltSweepAssembler::beamTiming(360, 0, 0.01332, t, d, a));
  EXPECT_FALSE(TiltSweepAssembler::beamTiming(361, 361, 0.01332, t, d, a));
  EXPECT_FALSE(TiltSweepAssembler::beamTiming(361, -1, 0.01332, t, d, a));
}

TEST(TiltSweepAssembler, EndToEndMatchesSimulatorWithin1mm)
{
  const VirtualTiltScanner sim(office(), noiseFree());
  DeviceStreamParams dp;
  dp.sweeps = 2;
  const DeviceStreams s = makeDeviceStreams(sim, dp);
  TiltSweepStatistics st;
  const auto got = assemble(s, s.serial, relativeFrames(s), {}, &st);
  expectSweepsMatch(got, sim.simulate(2), 1e-3);
  EXPECT_EQ(st.sweeps, 2u);
  EXPECT_EQ(st.sweeps_partial_dropped, 2u); // lead-in and tail
  EXPECT_EQ(st.telegrams, static_cast<std::uint64_t>(s.measurements));
  EXPECT_EQ(st.telegrams_dropped_no_tag, 0u);
  EXPECT_EQ(st.turns_lost, 0u);
  EXPECT_EQ(st.rows_missing, 0u);
  for (const auto& g : got)
    EXPECT_EQ(g.end, SweepEnd::Turn);
}

TEST(TiltSweepAssembler, KeepPartialEmitsTheLeadIn)
{
  const VirtualTiltScanner sim(office(), noiseFree());
  const DeviceStreams s = makeDeviceStreams(sim, {});
  TiltSweepAssembler::Params p;
  p.keep_partial = true;
  const auto got = assemble(s, s.serial, relativeFrames(s), p);
  ASSERT_EQ(got.size(), 3u); // lead-in, full sweep, tail
  EXPECT_TRUE(got[0].partial);
  EXPECT_EQ(got[0].cloud->height, static_cast<std::uint32_t>(s.first_full));
  EXPECT_FALSE(got[1].partial);
  EXPECT_TRUE(got[2].partial);
  EXPECT_EQ(got[2].end, SweepEnd::EndOfStream);
  const auto truth = sim.simulate(1, true);
  const Match m = compare(*got[0].cloud, truth[0].cloud, 1e-3);
  EXPECT_EQ(m.matched, m.truth);
}

TEST(TiltSweepAssembler, MirrorOffsetIsApplied)
{
  const VirtualTiltScanner sim(office(), noiseFree(0.12));
  const DeviceStreams s = makeDeviceStreams(sim, {});
  TiltSweepAssembler::Params p;
  p.mirror_offset = 0.12;
  expectSweepsMatch(assemble(s, s.serial, relativeFrames(s), p), sim.simulate(1), 1e-3);
  // Without the offset the points are off by up to 12 cm.
  const auto wrong = assemble(s, s.serial, relativeFrames(s), {});
  const Match m = compare(*wrong[0].cloud, sim.simulate(1)[0].cloud, 1e-3);
  EXPECT_LT(m.matched, m.truth / 2);
}

TEST(TiltSweepAssembler, ByteCorruptionLosesOnlyHitTelegrams)
{
  const VirtualTiltScanner sim(office(), noiseFree());
  const DeviceStreams s = makeDeviceStreams(sim, {});
  std::vector<std::uint8_t> serial = s.serial;
  std::mt19937_64 rng(7);
  std::bernoulli_distribution hit(1e-3);
  std::uniform_int_distribution<int> flip(1, 255);
  std::set<std::int64_t> hit_telegrams;
  for (std::size_t i = 0; i < serial.size(); ++i)
    if (hit(rng)) {
      serial[i] ^= static_cast<std::uint8_t>(flip(rng));
      const auto it = std::upper_bound(s.telegram_offset.begin(), s.telegram_offset.end(), i);
      hit_telegrams.insert(static_cast<std::int64_t>(it - s.telegram_offset.begin()) - 1);
    }
  ASSERT_GT(hit_telegrams.size(), 50u);
  TiltSweepStatistics st;
  const auto got = assemble(s, serial, relativeFrames(s), {}, &st);
  ASSERT_EQ(got.size(), 1u);
  const auto truth = sim.simulate(1);
  std::set<std::uint32_t> hit_rows;
  for (const std::int64_t m : hit_telegrams)
    if (m >= s.first_full && m < s.first_full + truth[0].cloud.height)
      hit_rows.insert(static_cast<std::uint32_t>(m - s.first_full));
  // Every telegram that was not hit is recovered and exact.
  const Match m = compare(*got[0].cloud, truth[0].cloud, 1e-3, &hit_rows);
  EXPECT_EQ(m.matched, m.truth);
  EXPECT_EQ(m.extra, 0u);
  // Every hit telegram is lost (a NaN row), none given wrong values.
  for (const std::uint32_t r : hit_rows)
    for (std::uint32_t c = 0; c < got[0].cloud->width; ++c)
      ASSERT_FALSE(std::isfinite(got[0].cloud->at(c, r).x)) << "row " << r;
  EXPECT_EQ(got[0].rows_missing, hit_rows.size());
  EXPECT_EQ(st.telegrams, static_cast<std::uint64_t>(s.measurements) - hit_telegrams.size());
  EXPECT_EQ(st.telegrams_dropped_no_tag, 0u);
}

/** Flips every byte of the serial stream at `rate`; returns the measurements whose telegram was hit. */
std::set<std::int64_t>
flipSerialBytes(const DeviceStreams& s, std::vector<std::uint8_t>& serial, double rate, std::uint64_t seed)
{
  std::mt19937_64 rng(seed);
  std::bernoulli_distribution hit(rate);
  std::uniform_int_distribution<int> flip(1, 255);
  std::set<std::int64_t> hit_telegrams;
  for (std::size_t i = 0; i < serial.size(); ++i)
    if (hit(rng)) {
      serial[i] ^= static_cast<std::uint8_t>(flip(rng));
      const auto it = std::upper_bound(s.telegram_offset.begin(), s.telegram_offset.end(), i);
      hit_telegrams.insert(static_cast<std::int64_t>(it - s.telegram_offset.begin()) - 1);
    }
  return hit_telegrams;
}

TEST(TiltSweepAssembler, ByteCorruptionKeepsEverySweepAndEveryUntouchedTelegram)
{
  // Seeds 7 and 10 hit all three telegrams after the last turn: that sweep used to be dropped as a partial one.
  const VirtualTiltScanner sim(office(), noiseFree());
  DeviceStreamParams dp;
  dp.sweeps = 2;
  const DeviceStreams s = makeDeviceStreams(sim, dp);
  const auto truth = sim.simulate(2);
  for (const std::uint64_t seed : {7u, 8u, 10u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::vector<std::uint8_t> serial = s.serial;
    const std::set<std::int64_t> hit = flipSerialBytes(s, serial, 1e-3, seed);
    if (seed != 8) {
      ASSERT_TRUE(hit.count(s.measurements - 1) && hit.count(s.measurements - 2) && hit.count(s.measurements - 3));
    }
    TiltSweepStatistics st;
    const auto got = assemble(s, serial, relativeFrames(s), {}, &st);
    ASSERT_EQ(got.size(), 2u);
    EXPECT_EQ(st.telegrams, static_cast<std::uint64_t>(s.measurements) - hit.size());
    EXPECT_EQ(st.telegrams_used, st.telegrams);
    std::size_t rows = 0, rows_hit = 0, points = 0, points_recovered = 0;
    for (std::size_t k = 0; k < 2; ++k) {
      EXPECT_EQ(got[k].end, SweepEnd::Turn);
      const auto& cloud = *got[k].cloud;
      ASSERT_EQ(cloud.height, truth[k].cloud.height);
      std::set<std::uint32_t> hit_rows;
      for (std::uint32_t r = 0; r < cloud.height; ++r)
        if (hit.count(s.turn_boundaries[k] + r))
          hit_rows.insert(r);
      // Every row of an untouched telegram is exact, every hit row NaN.
      const Match m = compare(cloud, truth[k].cloud, 1e-3, &hit_rows);
      EXPECT_EQ(m.matched, m.truth);
      EXPECT_EQ(m.extra, 0u);
      EXPECT_EQ(got[k].rows_missing, hit_rows.size());
      for (const std::uint32_t r : hit_rows)
        for (std::uint32_t c = 0; c < cloud.width; ++c)
          ASSERT_FALSE(std::isfinite(cloud.at(c, r).x)) << "row " << r;
      rows += cloud.height;
      rows_hit += hit_rows.size();
      points += compare(cloud, truth[k].cloud, 1e-3).truth;
      points_recovered += m.matched;
    }
    // The fraction of rows recovered is the fraction of untouched telegrams; points follow the rows they are in.
    const double untouched = static_cast<double>(rows - rows_hit) / rows;
    const double recovered = static_cast<double>(points_recovered) / points;
    RecordProperty("seed" + std::to_string(seed) + "_untouched_rows", std::to_string(untouched));
    RecordProperty("seed" + std::to_string(seed) + "_points_recovered", std::to_string(recovered));
    EXPECT_GT(untouched, 0.4);
    EXPECT_GT(recovered, 0.4);
  }
}

TEST(TiltSweepAssembler, TurnAfterTheLastTelegramStillEndsTheSweep)
{
  const VirtualTiltScanner sim(office(), noiseFree());
  DeviceStreamParams dp;
  dp.sweeps = 2;
  const DeviceStreams s = makeDeviceStreams(sim, dp);
  // The serial stream loses the last 3 telegrams before the final turn and the tail after it; the CAN log has
  // all frames, the TURN included.
  const std::int64_t turn = s.turn_boundaries[2];
  TiltSweepStatistics st;
  const auto got = assemble(s, s.serial, relativeFrames(s), {}, &st, s.telegram_offset[turn - 3]);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[1].end, SweepEnd::Turn);
  EXPECT_FALSE(got[1].partial);
  const auto truth = sim.simulate(2);
  ASSERT_EQ(got[1].cloud->height, truth[1].cloud.height);
  EXPECT_EQ(got[1].rows_missing, 3u);
  const std::uint32_t h = got[1].cloud->height;
  const std::set<std::uint32_t> lost{h - 3, h - 2, h - 1};
  const Match m = compare(*got[1].cloud, truth[1].cloud, 1e-3, &lost);
  EXPECT_EQ(m.matched, m.truth);
  EXPECT_EQ(st.sweeps_partial_dropped, 1u); // the lead-in only
  // Without the TURN frame the sweep is not known to have ended: dropped as partial.
  TimedFrames can;
  for (const auto& f : relativeFrames(s).frames)
    if (f.first < s.telegram_time[turn - 3])
      can.frames.push_back(f);
  EXPECT_EQ(assemble(s, s.serial, can, {}, nullptr, s.telegram_offset[turn - 3]).size(), 1u);
}

TEST(TiltSweepAssembler, LostAndDuplicatedTagsStillGiveCompleteSweeps)
{
  const VirtualTiltScanner sim(office(), noiseFree());
  DeviceStreamParams dp;
  dp.sweeps = 2;
  const DeviceStreams s = makeDeviceStreams(sim, dp);
  TimedFrames can;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::size_t lost = 0, duplicated = 0;
  const TiltCanCodec codec;
  for (const auto& [t, frame] : relativeFrames(s).frames) {
    if (frame.id == codec.angleTagId()) {
      const double x = u(rng);
      if (x < 0.10) {
        ++lost;
        continue;
      }
      if (x < 0.11) { // duplicated, the copy 1..3 measurements later
        ++duplicated;
        can.frames.emplace_back(t + 0.02664 * (1 + static_cast<int>(u(rng) * 3)), frame);
      }
    }
    can.frames.emplace_back(t, frame);
  }
  ASSERT_GT(lost, 50u);
  ASSERT_GT(duplicated, 2u);
  TiltSweepStatistics st;
  const auto got = assemble(s, s.serial, can, {}, &st);
  // The simulated tilt is linear in time (3 encoder ticks per measurement), so a lost tag's ticks interpolated from
  // its neighbours are exact: every point is as close as with all tags (measured: 1 um, float rounding), and 1 mm
  // holds for every point, not only for 99.9 % of them. A tilt error of 0.3 tick (0.027 deg) is 2.4 mm at 5 m: it
  // passed the 5 mm this used to allow, and fails here.
  const auto truth = sim.simulate(2);
  ASSERT_EQ(got.size(), truth.size());
  for (std::size_t k = 0; k < got.size(); ++k) {
    const Match m = compare(*got[k].cloud, truth[k].cloud, 1e-3);
    EXPECT_EQ(m.truth, 361u * 296u) << "sweep " << k;
    EXPECT_EQ(m.matched, m.truth) << "sweep " << k;
    EXPECT_EQ(m.extra, 0u) << "sweep " << k;
    EXPECT_FALSE(got[k].partial);
    EXPECT_EQ(got[k].rows_missing, 0u);
  }
  EXPECT_EQ(st.tags_duplicate, duplicated);
  EXPECT_GT(st.telegrams_interpolated, lost / 2);
  EXPECT_EQ(st.turns_lost, 0u);
}

TEST(TiltSweepAssembler, TagsBeforeOrAfterTheirTelegramPairTheSame)
{
  const VirtualTiltScanner sim(office(), noiseFree());
  const DeviceStreams s = makeDeviceStreams(sim, {});
  const auto truth = sim.simulate(1);
  for (const double shift : {-0.12, +0.15}) { // tags ~5 measurements early / late
    TimedFrames can = relativeFrames(s);
    for (auto& f : can.frames)
      f.first += shift;
    TiltSweepStatistics st;
    const auto got = assemble(s, s.serial, can, {}, &st);
    ASSERT_EQ(got.size(), 1u) << shift;
    const Match m = compare(*got[0].cloud, truth[0].cloud, 1e-3);
    EXPECT_EQ(m.matched, m.truth) << shift;
    EXPECT_LE(st.telegrams_extrapolated, 1u) << shift; // only the stream's very last telegram
  }
}

TEST(TiltSweepAssembler, LostTurnIsDetectedAndCounted)
{
  const VirtualTiltScanner sim(office(), noiseFree());
  DeviceStreamParams dp;
  dp.sweeps = 3;
  const DeviceStreams s = makeDeviceStreams(sim, dp);
  TimedFrames can;
  const TiltCanCodec codec;
  int turns = 0;
  for (const auto& f : relativeFrames(s).frames) {
    if (f.second.id == codec.turnId() && turns++ == 1)
      continue; // the second TURN frame is lost
    can.frames.push_back(f);
  }
  TiltSweepStatistics st;
  const auto got = assemble(s, s.serial, can, {}, &st);
  EXPECT_EQ(st.turns_lost, 1u);
  ASSERT_EQ(got.size(), 3u); // not merged
  EXPECT_EQ(got[0].end, SweepEnd::LostTurn);
  EXPECT_EQ(got[1].end, SweepEnd::Turn);
  expectSweepsMatch(got, sim.simulate(3), 1e-3);
}

TEST(TiltSweepAssembler, ThousandsOfTelegramsAcrossManyWraps)
{
  const VirtualTiltScanner sim(office(), noiseFree());
  DeviceStreamParams dp;
  dp.sweeps = 11;
  const DeviceStreams s = makeDeviceStreams(sim, dp);
  ASSERT_GE(s.measurements, 3000);
  TiltSweepStatistics st;
  const auto got = assemble(s, s.serial, relativeFrames(s), {}, &st);
  ASSERT_EQ(got.size(), 11u);
  EXPECT_EQ(st.telegrams_exact + 1, st.telegrams_used); // the last telegram's end angle is extrapolated
  EXPECT_EQ(st.telegrams_extrapolated, 1u);
  std::int64_t expected_first = s.turn_boundaries[0];
  const auto truth = sim.simulate(11);
  for (std::size_t k = 0; k < got.size(); ++k) {
    EXPECT_EQ(got[k].first_measurement, expected_first);
    expected_first += got[k].cloud->height;
    EXPECT_EQ(got[k].cloud->height, truth[k].cloud.height);
  }
  // Spot-check the last sweep, 11 wraps in.
  const Match m = compare(*got.back().cloud, truth.back().cloud, 1e-3);
  EXPECT_EQ(m.matched, m.truth);
}

TEST(TiltSweepAssembler, TruncatedStreamEndsCleanly)
{
  const VirtualTiltScanner sim(office(), noiseFree());
  DeviceStreamParams dp;
  dp.sweeps = 2;
  const DeviceStreams s = makeDeviceStreams(sim, dp);
  // Cut in the middle of a telegram of the second sweep; the CAN log is cut at the same time.
  const std::int64_t cut_m = s.turn_boundaries[1] + 100;
  const std::size_t cut = s.telegram_offset[cut_m] + 300;
  TimedFrames can;
  for (const auto& f : relativeFrames(s).frames)
    if (f.first < s.telegram_time[cut_m])
      can.frames.push_back(f);
  TiltSweepStatistics st;
  const auto got = assemble(s, s.serial, can, {}, &st, cut);
  ASSERT_EQ(got.size(), 1u);
  expectSweepsMatch(got, {sim.simulate(1)}, 1e-3);
  EXPECT_EQ(st.sweeps_partial_dropped, 2u);
  // Empty input.
  TiltSweepAssembler empty;
  empty.flush();
  AssembledSweep none;
  EXPECT_FALSE(empty.popSweep(none));
}

TEST(DeviceStreams, RefusesOtherScannersAndFollowsTheTimingSpec)
{
  VirtualTiltScanner::Params p = noiseFree();
  p.scanner = ScannerModel::s300();
  const VirtualTiltScanner s300(office(), p);
  EXPECT_THROW(makeDeviceStreams(s300, {}), std::invalid_argument);
  const VirtualTiltScanner sim(office(), noiseFree());
  DeviceStreamParams dp;
  dp.startup_replies = true;
  const DeviceStreams s = makeDeviceStreams(sim, dp);
  EXPECT_GT(s.startup_bytes, 0u);
  EXPECT_EQ(s.telegram_offset[1] - s.telegram_offset[0], kLms361TelegramBytes);
  // The first tag comes 2T + 734 bytes at 500 kBd after the start.
  const TiltCanCodec codec;
  for (const auto& f : s.can)
    if (f.frame.id == codec.angleTagId()) {
      EXPECT_EQ(f.timestamp_ns - 1700000000000000000LL, 26640000 + 14680000);
      break;
    }
  // Start-up replies are skipped by the assembler; the sweep is still exact.
  expectSweepsMatch(assemble(s, s.serial, relativeFrames(s), {}), sim.simulate(1), 1e-3);
}
