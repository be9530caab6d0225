// SPDX-License-Identifier: BSD-3-Clause
// TiltScannerGrabber end to end: recordings, a pseudo-terminal + socketpair CAN "device", errors, stop.
#include <roomscan/exceptions.h>
#include <roomscan/io/can_transports.h>
#include <roomscan/sim/device_streams.h>
#include <roomscan/io/serial_port.h>
#include <roomscan/io/tilt_scanner_grabber.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <random>
#include <set>
#include <thread>

using namespace roomscan;

namespace {

const Scene&
office()
{
  static const Scene scene = Scene::load("office");
  return scene;
}

const VirtualTiltScanner&
simulator()
{
  static const VirtualTiltScanner sim = [] {
    VirtualTiltScanner::Params p;
    p.noise_sigma = 0.0;
    p.threads = 0;
    return VirtualTiltScanner(office(), p);
  }();
  return sim;
}

/** Collects the sweeps of a grabber. */
struct Collector
{
  std::mutex mutex;
  std::condition_variable cv;
  std::vector<pcl::PointCloud<PointScan>::ConstPtr> scans;
  std::size_t xyz = 0;

  void connect(TiltScannerGrabber& g)
  {
    std::function<TiltScannerGrabber::sig_cb_sweep_scan> a = [this](const pcl::PointCloud<PointScan>::ConstPtr& c) {
      std::lock_guard<std::mutex> lock(mutex);
      scans.push_back(c);
      cv.notify_all();
    };
    std::function<TiltScannerGrabber::sig_cb_sweep_xyz> b = [this](const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& c) {
      EXPECT_TRUE(c->isOrganized());
      std::lock_guard<std::mutex> lock(mutex);
      ++xyz;
    };
    g.registerCallback(a);
    g.registerCallback(b);
  }
  bool waitFor(std::size_t n)
  {
    std::unique_lock<std::mutex> lock(mutex);
    return cv.wait_for(lock, std::chrono::seconds(20), [&] { return scans.size() >= n; });
  }
};

void
waitUntilStopped(const TiltScannerGrabber& g)
{
  for (int i = 0; i < 4000 && g.isRunning(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_FALSE(g.isRunning());
}

/** Every valid simulator point present and within tol; returns the fraction. */
double
matchedFraction(const pcl::PointCloud<PointScan>& got, const pcl::PointCloud<PointScan>& truth, double tol)
{
  EXPECT_EQ(got.width, truth.width);
  EXPECT_EQ(got.height, truth.height);
  if (got.size() != truth.size())
    return 0.0;
  std::size_t n = 0, ok = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (!std::isfinite(truth[i].x))
      continue;
    ++n;
    ok += std::isfinite(got[i].x) && (got[i].getVector3fMap() - truth[i].getVector3fMap()).norm() <= tol ? 1 : 0;
  }
  return n == 0 ? 0.0 : static_cast<double>(ok) / n;
}

std::string
recordingDir(const std::string& name, const DeviceStreams& s)
{
  const std::string dir = std::string(ROOMSCAN_TEST_OUTPUT_DIR) + "/" + name;
  writeDeviceRecording(s, dir);
  return dir;
}

} // namespace

TEST(TiltScannerGrabber, ReplayFilesGiveTheSimulatorsSweeps)
{
  DeviceStreamParams dp;
  dp.sweeps = 2;
  const DeviceStreams s = makeDeviceStreams(simulator(), dp);
  const std::string dir = recordingDir("replay_two", s);
  auto g = TiltScannerGrabber::fromRecording(dir + "/serial.bin", dir + "/can.log");
  EXPECT_TRUE(g->providesCallback<TiltScannerGrabber::sig_cb_sweep_scan>());
  EXPECT_TRUE(g->providesCallback<TiltScannerGrabber::sig_cb_sweep_xyz>());
  EXPECT_FALSE(g->providesCallback<void(const pcl::PointCloud<pcl::PointXYZI>::ConstPtr&)>());
  Collector c;
  c.connect(*g);
  g->start();
  waitUntilStopped(*g);
  EXPECT_TRUE(g->getLastError().empty()) << g->getLastError();
  const auto truth = simulator().simulate(2);
  ASSERT_EQ(c.scans.size(), 2u);
  EXPECT_EQ(c.xyz, 2u);
  for (std::size_t k = 0; k < 2; ++k)
    EXPECT_GE(matchedFraction(*c.scans[k], truth[k].cloud, 1e-3), 0.999) << k;
  const auto st = g->getStatistics();
  EXPECT_EQ(st.telegrams, static_cast<std::uint64_t>(s.measurements));
  EXPECT_EQ(g->getDecoderStatistics().crc_failures, 0u);
  EXPECT_EQ(g->getCanFramesRead(), s.can.size());
}

TEST(TiltScannerGrabber, PseudoTerminalAndSocketPairWithStartupSequence)
{
  DeviceStreamParams dp;
  dp.sweeps = 2;
  const DeviceStreams s = makeDeviceStreams(simulator(), dp);
  auto pty = std::make_shared<PseudoTerminal>();
  auto pair = SocketPairCanTransport::createPair();
  std::shared_ptr<SocketPairCanTransport> can_grabber = std::move(pair.first);
  std::shared_ptr<SocketPairCanTransport> can_device = std::move(pair.second);
  std::atomic<bool> stop{false};
  std::atomic<int> requests{0};
  // The simulated LMS: answers requests until continuous output is switched on, then streams.
  std::thread device([&] {
    Lms2xxCodec::Params cp;
    cp.address = lms::kDeviceAddress;
    cp.report_handshake = false;
    Lms2xxCodec codec(cp);
    std::uint8_t buf[512];
    LmsEvent ev;
    bool streaming = false;
    while (!stop && !streaming) {
      std::size_t n = 0;
      if (pty->read(buf, sizeof(buf), n, std::chrono::milliseconds(20)) != ReadResult::Ok)
        continue;
      codec.feed(buf, n);
      while (codec.next(ev)) {
        ++requests;
        const auto answer = simulatedLmsAnswer(ev.telegram);
        pty->write(answer.data(), answer.size());
        LmsOperatingModeRequest mode;
        if (parseOperatingModeRequest(ev.telegram, mode) == LmsError::None && mode.mode == lms::kModeContinuous)
          streaming = true;
      }
    }
    if (streaming)
      pushDeviceStreams(s, *pty, *can_device, &stop);
  });
  auto port = std::make_shared<SerialPort>(pty->getSlavePath(), 9600);
  TiltScannerGrabber g(port, port, can_grabber, TiltScannerGrabber::Params{}, "pty");
  Collector c;
  c.connect(g);
  g.start(); // runs the start-up sequence against the simulated LMS
  EXPECT_EQ(requests.load(), 6);
  EXPECT_EQ(port->getBaudRate(), 500000);
  const bool got = c.waitFor(2);
  g.stop();
  stop = true;
  pty->interrupt();
  can_device->interrupt();
  device.join();
  ASSERT_TRUE(got);
  EXPECT_FALSE(g.isRunning());
  const auto truth = simulator().simulate(2);
  for (std::size_t k = 0; k < 2; ++k)
    EXPECT_GE(matchedFraction(*c.scans[k], truth[k].cloud, 1e-3), 0.999) << k;
}

TEST(TiltScannerGrabber, SilentDeviceGivesDeviceError)
{
  auto pty = std::make_shared<PseudoTerminal>();
  auto pair = SocketPairCanTransport::createPair();
  std::shared_ptr<SocketPairCanTransport> can = std::move(pair.first);
  auto port = std::make_shared<SerialPort>(pty->getSlavePath(), 9600);
  TiltScannerGrabber::Params p;
  p.ack_timeout_ms = 20;
  p.retries = 2;
  TiltScannerGrabber g(port, port, can, p, "silent");
  try {
    g.start();
    FAIL() << "no DeviceError";
  } catch (const DeviceError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("did not acknowledge variant 180 deg / 0.5 deg (3Bh) within 20 ms (2 tries)"), std::string::npos)
      << msg;
  }
  EXPECT_FALSE(g.isRunning());
}

TEST(TiltScannerGrabber, StopsCleanlyAtAnyMoment)
{
  const DeviceStreams s = makeDeviceStreams(simulator(), {});
  const std::string dir = recordingDir("replay_stop", s);
  TiltScannerGrabber::Params p;
  p.realtime = true; // ~8 s of data: stop long before the end
  for (const int ms : {0, 3, 40}) {
    auto g = TiltScannerGrabber::fromRecording(dir + "/serial.bin", dir + "/can.log", p);
    Collector c;
    c.connect(*g);
    g->start();
    EXPECT_TRUE(g->isRunning());
    std::this_thread::sleep_for(std::chrono::milliseconds(ms));
    g->stop();
    EXPECT_FALSE(g->isRunning());
    EXPECT_TRUE(c.scans.empty());
  }
  // Destruction while running.
  auto g = TiltScannerGrabber::fromRecording(dir + "/serial.bin", dir + "/can.log", p);
  g->start();
  g.reset();
  SUCCEED();
}

TEST(TiltScannerGrabber, TruncatedRecordingEndsCleanly)
{
  DeviceStreamParams dp;
  dp.sweeps = 2;
  const DeviceStreams s = makeDeviceStreams(simulator(), dp);
  const std::string dir = recordingDir("replay_truncated", s);
  // Cut the serial capture inside a telegram of the second sweep, and the log mid-line.
  const std::size_t cut = s.telegram_offset[s.turn_boundaries[1] + 50] + 123;
  std::filesystem::resize_file(dir + "/serial.bin", cut);
  const auto log_size = std::filesystem::file_size(dir + "/can.log");
  std::filesystem::resize_file(dir + "/can.log", log_size * 3 / 5 + 7);
  auto g = TiltScannerGrabber::fromRecording(dir + "/serial.bin", dir + "/can.log");
  Collector c;
  c.connect(*g);
  g->start();
  waitUntilStopped(*g);
  EXPECT_TRUE(g->getLastError().empty()) << g->getLastError();
  ASSERT_EQ(c.scans.size(), 1u);
  EXPECT_GE(matchedFraction(*c.scans[0], simulator().simulate(1)[0].cloud, 1e-3), 0.999);
}

namespace {

/** Replays a recording of `s` with the given serial bytes; returns the sweeps and the grabber's counters. */
std::vector<pcl::PointCloud<PointScan>::ConstPtr>
replay(const DeviceStreams& s, const std::vector<std::uint8_t>& serial, const std::string& name,
       TiltSweepStatistics& stats, LmsDecoderStatistics& decoder)
{
  const std::string dir = recordingDir(name, s);
  std::ofstream(dir + "/serial.bin", std::ios::binary | std::ios::trunc)
    .write(reinterpret_cast<const char*>(serial.data()), static_cast<std::streamsize>(serial.size()));
  auto g = TiltScannerGrabber::fromRecording(dir + "/serial.bin", dir + "/can.log");
  Collector c;
  c.connect(*g);
  g->start();
  waitUntilStopped(*g);
  EXPECT_TRUE(g->getLastError().empty()) << g->getLastError();
  stats = g->getStatistics();
  decoder = g->getDecoderStatistics();
  return c.scans;
}

/** Points of truth in rows whose measurement is not in `lost`, and how many of them `got` has within 1 mm;
  * a point elsewhere, or off by more, counts as wrong. */
struct RowMatch
{
  std::size_t expected = 0, matched = 0, wrong = 0;
};

RowMatch
matchRows(const pcl::PointCloud<PointScan>& got, const pcl::PointCloud<PointScan>& truth, std::int64_t first,
          const std::set<std::int64_t>& lost)
{
  RowMatch m;
  EXPECT_EQ(got.height, truth.height);
  for (std::uint32_t r = 0; r < std::min(got.height, truth.height); ++r)
    for (std::uint32_t c = 0; c < truth.width; ++c) {
      const bool valid = std::isfinite(truth.at(c, r).x), have = std::isfinite(got.at(c, r).x);
      if (lost.count(first + r) || !valid) {
        m.wrong += have ? 1 : 0;
        continue;
      }
      ++m.expected;
      if (have && (got.at(c, r).getVector3fMap() - truth.at(c, r).getVector3fMap()).norm() <= 1e-3)
        ++m.matched;
      else if (have)
        ++m.wrong;
    }
  return m;
}

} // namespace

TEST(TiltScannerGrabber, CorruptedRecordingKeepsEveryUntouchedTelegram)
{
  // 1e-3 of the serial bytes flipped. The replay used to hold the CAN frames back by a clock of decoded
  // telegrams, which lags after lost ones: tags came after their telegrams had aged out (seed 8: 52 of 273 good
  // telegrams dropped), and seeds 7 and 10 lose the three telegrams after the last turn, which dropped a sweep.
  DeviceStreamParams dp;
  dp.sweeps = 2;
  const DeviceStreams s = makeDeviceStreams(simulator(), dp);
  const auto truth = simulator().simulate(2);
  for (const unsigned seed : {7u, 8u, 10u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::vector<std::uint8_t> serial = s.serial;
    std::mt19937_64 rng(seed);
    std::bernoulli_distribution hit(1e-3);
    std::uniform_int_distribution<int> flip(1, 255);
    std::set<std::int64_t> lost;
    for (std::size_t i = 0; i < serial.size(); ++i)
      if (hit(rng)) {
        serial[i] ^= static_cast<std::uint8_t>(flip(rng));
        lost.insert(std::upper_bound(s.telegram_offset.begin(), s.telegram_offset.end(), i) -
                    s.telegram_offset.begin() - 1);
      }
    TiltSweepStatistics st;
    LmsDecoderStatistics dec;
    const auto scans = replay(s, serial, "replay_corrupted_" + std::to_string(seed), st, dec);
    EXPECT_EQ(dec.telegrams_ok, static_cast<std::uint64_t>(s.measurements) - lost.size());
    EXPECT_EQ(st.telegrams_used, dec.telegrams_ok);
    EXPECT_EQ(st.telegrams_dropped_no_tag, 0u);
    ASSERT_EQ(scans.size(), 2u);
    for (std::size_t k = 0; k < 2; ++k) {
      const RowMatch m = matchRows(*scans[k], truth[k].cloud, s.turn_boundaries[k], lost);
      EXPECT_EQ(m.matched, m.expected) << "sweep " << k;
      EXPECT_EQ(m.wrong, 0u) << "sweep " << k;
    }
  }
}

TEST(TiltScannerGrabber, SerialCaptureStartingAfterTheCanLogStillPairs)
{
  // candump ran 40 measurements (1.07 s) before the serial capture began: the time-based hold of the CAN frames
  // kept the tags 40 measurements behind the telegrams, and 558 of 566 telegrams were dropped for want of a tag.
  DeviceStreamParams dp;
  dp.sweeps = 2;
  const DeviceStreams s = makeDeviceStreams(simulator(), dp);
  const std::vector<std::uint8_t> serial(s.serial.begin() + static_cast<std::ptrdiff_t>(s.telegram_offset[40]),
                                         s.serial.end());
  TiltSweepStatistics st;
  LmsDecoderStatistics dec;
  const auto scans = replay(s, serial, "replay_late_serial", st, dec);
  EXPECT_EQ(dec.telegrams_ok, static_cast<std::uint64_t>(s.measurements - 40));
  EXPECT_EQ(st.telegrams_used, dec.telegrams_ok);
  ASSERT_EQ(scans.size(), 2u);
  std::set<std::int64_t> lost;
  for (std::int64_t m = 0; m < 40; ++m)
    lost.insert(m);
  const auto truth = simulator().simulate(2);
  for (std::size_t k = 0; k < 2; ++k) {
    const RowMatch m = matchRows(*scans[k], truth[k].cloud, s.turn_boundaries[k], lost);
    EXPECT_EQ(m.matched, m.expected) << "sweep " << k;
    EXPECT_EQ(m.wrong, 0u) << "sweep " << k;
  }
}

TEST(TiltScannerGrabber, ParamsValidateNamesField)
{
  TiltScannerGrabber::Params p;
  p.streaming_baud = 115200;
  try {
    p.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("roomscan::TiltScannerGrabber::Params::streaming_baud = 115200"),
              std::string::npos);
  }
  EXPECT_THROW(TiltScannerGrabber::fromRecording("/nonexistent/serial.bin", "/nonexistent/can.log"), IOError);
}

namespace {

/** Sweeps and scan lines of a grabber in the order it published them (written in its thread, read after it ended). */
struct OrderedRecorder
{
  struct Event
  {
    bool line = false;
    pcl::PointCloud<PointScan>::ConstPtr cloud;
    std::uint32_t sweep = 0, row = 0;
  };
  std::vector<Event> events;

  void connect(TiltScannerGrabber& g)
  {
    std::function<TiltScannerGrabber::sig_cb_sweep_scan> a = [this](const pcl::PointCloud<PointScan>::ConstPtr& c) {
      events.push_back({false, c, c->header.seq, 0});
    };
    std::function<TiltScannerGrabber::sig_cb_scan_line> b = [this](const pcl::PointCloud<PointScan>::ConstPtr& c,
                                                                   std::uint32_t sweep, std::uint32_t row) {
      events.push_back({true, c, sweep, row});
    };
    g.registerCallback(a);
    g.registerCallback(b);
  }
};

bool
sameFloat(float a, float b)
{
  return (std::isnan(a) && std::isnan(b)) || a == b;
}

bool
samePoint(const PointScan& a, const PointScan& b)
{
  return sameFloat(a.x, b.x) && sameFloat(a.y, b.y) && sameFloat(a.z, b.z) && sameFloat(a.range, b.range) &&
         sameFloat(a.tilt, b.tilt) && a.beam == b.beam && a.line == b.line;
}

} // namespace

TEST(TiltScannerGrabber, ScanLinesConcatenateToTheRowsOfTheirSweep)
{
  DeviceStreamParams dp;
  dp.sweeps = 2;
  DeviceStreams s = makeDeviceStreams(simulator(), dp);
  // Lose the ANGLE_TAGs of 10 consecutive measurements of the first full sweep (no angle within
  // max_interpolation_gap: their telegrams are dropped) and one single tag (interpolated). The k-th ANGLE_TAG
  // frame in time order is the one of measurement k.
  const std::int64_t gap = s.first_full + 40, gap_length = 10, single = s.first_full + 120;
  const TiltCanCodec can_codec;
  std::int64_t tag_number = 0;
  std::vector<TimedCanFrame> kept;
  for (const auto& f : s.can) {
    TiltCanMessage m;
    ASSERT_EQ(can_codec.decode(f.frame, m), TiltCanError::None);
    if (std::holds_alternative<AngleTag>(m)) {
      const std::int64_t k = tag_number++;
      if ((k >= gap && k < gap + gap_length) || k == single)
        continue;
    }
    kept.push_back(f);
  }
  ASSERT_EQ(tag_number, s.measurements);
  s.can = kept;
  const std::string dir = recordingDir("replay_lines", s);

  for (const bool keep_partial : {false, true}) {
    SCOPED_TRACE(keep_partial ? "keep_partial" : "full sweeps only");
    TiltScannerGrabber::Params p;
    p.assembler.keep_partial = keep_partial;
    auto g = TiltScannerGrabber::fromRecording(dir + "/serial.bin", dir + "/can.log", p);
    EXPECT_TRUE(g->providesCallback<TiltScannerGrabber::sig_cb_scan_line>());
    OrderedRecorder rec;
    rec.connect(*g);
    g->start();
    waitUntilStopped(*g);
    ASSERT_TRUE(g->getLastError().empty()) << g->getLastError();
    const auto st = g->getStatistics();
    EXPECT_EQ(st.telegrams_dropped_no_tag, static_cast<std::uint64_t>(gap_length));
    EXPECT_GE(st.telegrams_interpolated, 1u);
    EXPECT_GE(st.telegrams_extrapolated, 1u);

    std::vector<OrderedRecorder::Event> lines; // lines since the last sweep
    std::uint32_t sweeps = 0;
    std::size_t total_lines = 0, missing_rows = 0;
    for (const auto& e : rec.events) {
      if (e.line) {
        ASSERT_EQ(e.cloud->width, 361u);
        ASSERT_EQ(e.cloud->height, 1u);
        EXPECT_EQ(e.cloud->size(), 361u);
        EXPECT_FALSE(e.cloud->is_dense);
        EXPECT_EQ(e.cloud->header.seq, e.sweep);
        std::size_t finite_tilts = 0;
        for (const auto& q : *e.cloud) {
          finite_tilts += std::isfinite(q.tilt) ? 1 : 0;
          EXPECT_EQ(q.line, e.row);
        }
        EXPECT_EQ(finite_tilts, 361u) << "a line without tilt: a dropped telegram was published";
        lines.push_back(e);
        ++total_lines;
        continue;
      }
      // A sweep: the lines since the previous sweep are exactly its rows that have a telegram, in order.
      const auto& sweep = *e.cloud;
      EXPECT_EQ(sweep.header.seq, sweeps);
      std::size_t next = 0, missing = 0;
      for (std::uint32_t r = 0; r < sweep.height; ++r) {
        const PointScan* row = &sweep[static_cast<std::size_t>(r) * sweep.width];
        if (std::isnan(row[0].tilt)) { // a row without a telegram: no line may stand for it
          ++missing;
          EXPECT_TRUE(next >= lines.size() || lines[next].row != r) << "line for missing row " << r;
          continue;
        }
        ASSERT_LT(next, lines.size()) << "no line for row " << r << " of sweep " << sweeps;
        const auto& line = lines[next++];
        ASSERT_EQ(line.sweep, sweeps);
        ASSERT_EQ(line.row, r);
        for (std::uint32_t j = 0; j < sweep.width; ++j)
          ASSERT_TRUE(samePoint((*line.cloud)[j], row[j])) << "sweep " << sweeps << " row " << r << " beam " << j;
      }
      EXPECT_EQ(next, lines.size()) << "lines of sweep " << sweeps << " not in it";
      EXPECT_EQ(lines.size() + missing, sweep.height);
      missing_rows += missing;
      lines.clear();
      ++sweeps;
    }
    EXPECT_EQ(sweeps, keep_partial ? 4u : 2u); // [lead-in,] two full sweeps[, tail]
    EXPECT_EQ(missing_rows, static_cast<std::size_t>(gap_length));
    EXPECT_EQ(st.rows_missing, static_cast<std::uint64_t>(gap_length));
    if (keep_partial) {
      EXPECT_TRUE(lines.empty()); // every line is in a published sweep
      EXPECT_EQ(total_lines, st.telegrams_used);
    } else {
      // The tail after the last turn: projected and published, its sweep then dropped at the end.
      ASSERT_EQ(lines.size(), static_cast<std::size_t>(dp.tail_measurements));
      for (std::size_t k = 0; k < lines.size(); ++k) {
        EXPECT_EQ(lines[k].sweep, sweeps);
        EXPECT_EQ(lines[k].row, k);
      }
      // No lines for the lead-in (it becomes no sweep): all used telegrams but the lead-in's are lines.
      EXPECT_EQ(total_lines, st.telegrams_used - static_cast<std::uint64_t>(s.first_full));
    }
  }
}

TEST(TiltScannerGrabber, NoScanLinesWithoutSlotsAndSameSweeps)
{
  DeviceStreamParams dp;
  dp.sweeps = 1;
  const std::string dir = recordingDir("replay_lines_slots", makeDeviceStreams(simulator(), dp));
  std::vector<pcl::PointCloud<PointScan>::ConstPtr> with_lines, without_lines;
  std::size_t line_count = 0;
  for (const bool connect_lines : {true, false}) {
    auto g = TiltScannerGrabber::fromRecording(dir + "/serial.bin", dir + "/can.log");
    auto& out = connect_lines ? with_lines : without_lines;
    std::function<TiltScannerGrabber::sig_cb_sweep_scan> a = [&out](const pcl::PointCloud<PointScan>::ConstPtr& c) {
      out.push_back(c);
    };
    g->registerCallback(a);
    if (connect_lines) {
      std::function<TiltScannerGrabber::sig_cb_scan_line> b =
        [&line_count](const pcl::PointCloud<PointScan>::ConstPtr&, std::uint32_t, std::uint32_t) { ++line_count; };
      g->registerCallback(b);
    }
    g->start();
    waitUntilStopped(*g);
  }
  ASSERT_EQ(with_lines.size(), 1u);
  ASSERT_EQ(without_lines.size(), 1u);
  EXPECT_EQ(line_count, with_lines[0]->height + static_cast<std::size_t>(dp.tail_measurements));
  ASSERT_EQ(with_lines[0]->size(), without_lines[0]->size());
  for (std::size_t i = 0; i < with_lines[0]->size(); ++i)
    ASSERT_TRUE(samePoint((*with_lines[0])[i], (*without_lines[0])[i])) << i;
}
