// SPDX-License-Identifier: BSD-3-Clause
// Transports: pty serial round trips and baud rates, socketpair CAN, SocketCAN skip, replay files and pacing.
#include <roomscan/exceptions.h>
#include <roomscan/io/lms2xx_codec.h>
#include <roomscan/io/tilt_can_codec.h>
#include <roomscan/io/transports.h>

#include <gtest/gtest.h>

#include <fstream>
#include <numeric>
#include <random>
#include <thread>

using namespace roomscan;
using namespace std::chrono_literals;
using Bytes = std::vector<std::uint8_t>;

namespace {

std::string
out(const std::string& name)
{
  return std::string(ROOMSCAN_TEST_OUTPUT_DIR) + "/" + name;
}

/** Reads exactly n bytes (or fails after a generous per-read safety timeout). */
Bytes
readExactly(ByteSource& source, std::size_t n)
{
  Bytes got;
  std::uint8_t buffer[512];
  while (got.size() < n) {
    std::size_t count = 0;
    const ReadResult r = source.read(buffer, std::min(sizeof(buffer), n - got.size()), count, 5000ms);
    EXPECT_EQ(r, ReadResult::Ok) << readResultString(r) << " after " << got.size() << " bytes";
    if (r != ReadResult::Ok)
      break;
    got.insert(got.end(), buffer, buffer + count);
  }
  return got;
}

Bytes
allByteValues()
{
  Bytes b(256);
  std::iota(b.begin(), b.end(), 0);
  // the bytes a cooked tty would eat or translate
  for (std::uint8_t special : {0x0D, 0x0A, 0x11, 0x13, 0x03, 0x04, 0x7F, 0x1A})
    b.push_back(special);
  return b;
}

CanFrame
frameOf(std::uint32_t id, std::initializer_list<std::uint8_t> bytes)
{
  CanFrame f;
  f.id = id;
  f.dlc = static_cast<std::uint8_t>(bytes.size());
  std::size_t i = 0;
  for (std::uint8_t b : bytes)
    f.data[i++] = b;
  return f;
}

} // namespace

// --- serial over a pseudo-terminal --------------------------------------------------------------

TEST(SerialPort, PtyRoundTripOfEveryByteValueInBothDirections)
{
  PseudoTerminal pty;
  SerialPort port(pty.getSlavePath(), 9600);
  ASSERT_TRUE(port.isOpen());
  const Bytes bytes = allByteValues();
  ASSERT_EQ(pty.write(bytes.data(), bytes.size()), bytes.size());
  EXPECT_EQ(readExactly(port, bytes.size()), bytes);
  ASSERT_EQ(port.write(bytes.data(), bytes.size()), bytes.size());
  EXPECT_EQ(readExactly(pty, bytes.size()), bytes); // no echo, no CR/LF translation
  std::uint8_t b = 0;
  std::size_t count = 0;
  EXPECT_EQ(pty.read(&b, 1, count, 0ms), ReadResult::Timeout);
}

TEST(SerialPort, SetsTheLmsBaudRatesIncluding500k)
{
  PseudoTerminal pty;
  SerialPort port(pty.getSlavePath(), 9600);
  EXPECT_EQ(port.getBaudRate(), 9600);
  for (int baud : {19200, 38400, 500000, 9600, 500000}) {
    port.setBaudRate(baud);
    EXPECT_EQ(port.getBaudRate(), baud);
    EXPECT_EQ(pty.getSlaveBaudRate(), baud); // what a simulator sees
  }
  port.setBaudRate(250000); // no Bxxx constant: termios2 BOTHER
  EXPECT_EQ(port.getBaudRate(), 250000);
  SerialPort fast(pty.getSlavePath(), 500000);
  EXPECT_EQ(fast.getBaudRate(), 500000);
  EXPECT_THROW(port.setBaudRate(0), std::invalid_argument);
}

TEST(SerialPort, CarriesAnLmsTelegramStreamSplitAnyhow)
{
  PseudoTerminal pty;
  SerialPort port(pty.getSlavePath(), 500000);
  Bytes stream;
  for (int k = 0; k < 50; ++k) {
    stream.push_back(lms::kAck);
    const Bytes t = encodeB0(std::vector<std::uint16_t>(361, static_cast<std::uint16_t>(k)), LmsUnit::Millimetre, true,
                             static_cast<std::uint8_t>(2 * k), static_cast<std::uint8_t>(k));
    stream.insert(stream.end(), t.begin(), t.end());
  }
  std::thread writer([&] {
    for (std::size_t pos = 0; pos < stream.size(); pos += 333)
      pty.write(stream.data() + pos, std::min<std::size_t>(333, stream.size() - pos));
  });
  Lms2xxCodec codec;
  std::vector<int> indices;
  std::uint8_t buffer[1000];
  while (indices.size() < 50) {
    std::size_t count = 0;
    const ReadResult r = port.read(buffer, sizeof(buffer), count, 5000ms);
    ASSERT_EQ(r, ReadResult::Ok);
    codec.feed(buffer, count, [&](const LmsEvent& e) {
      LmsMeasuredValues v;
      if (e.type == LmsEvent::Type::Telegram &&
          decodeB0(e.telegram, LmsMeasuringMode::FieldsAndDazzle8m, true, v) == LmsError::None)
        indices.push_back(v.telegram_index);
    });
  }
  writer.join();
  std::vector<int> expected(50);
  std::iota(expected.begin(), expected.end(), 0);
  EXPECT_EQ(indices, expected);
  EXPECT_EQ(codec.getStatistics().acks, 50u);
  EXPECT_EQ(codec.getStatistics().bytes_skipped, 0u);
}

TEST(SerialPort, TimeoutAndStickyInterrupt)
{
  PseudoTerminal pty;
  SerialPort port(pty.getSlavePath(), 38400);
  std::uint8_t b = 0;
  std::size_t count = 0;
  EXPECT_EQ(port.read(&b, 1, count, 0ms), ReadResult::Timeout);
  EXPECT_EQ(port.read(&b, 1, count, 20ms), ReadResult::Timeout);
  port.interrupt();
  EXPECT_EQ(port.read(&b, 1, count, kWaitForever), ReadResult::Interrupted);
  EXPECT_EQ(port.read(&b, 1, count, kWaitForever), ReadResult::Interrupted); // sticky
  EXPECT_EQ(port.write(&b, 1), 0u);                                          // writes stop too
  port.clearInterrupt();
  EXPECT_EQ(port.read(&b, 1, count, 0ms), ReadResult::Timeout);
  EXPECT_EQ(count, 0u);
}

TEST(SerialPort, InterruptWakesABlockedReaderFromAnotherThread)
{
  PseudoTerminal pty;
  SerialPort port(pty.getSlavePath(), 500000);
  ReadResult result = ReadResult::Ok;
  std::thread reader([&] {
    std::uint8_t b = 0;
    std::size_t count = 0;
    result = port.read(&b, 1, count, kWaitForever);
  });
  port.interrupt(); // before or while the reader blocks: both must end the read
  reader.join();
  EXPECT_EQ(result, ReadResult::Interrupted);
}

TEST(SerialPort, HangUpOfThePtyIsEndOfStream)
{
  auto pty = std::make_unique<PseudoTerminal>();
  SerialPort port(pty->getSlavePath(), 9600);
  const std::uint8_t hello[] = {1, 2, 3};
  ASSERT_EQ(pty->write(hello, 3), 3u);
  EXPECT_EQ(readExactly(port, 3), Bytes({1, 2, 3}));
  pty.reset();
  std::uint8_t b = 0;
  std::size_t count = 0;
  EXPECT_EQ(port.read(&b, 1, count, 5000ms), ReadResult::EndOfStream);
}

TEST(SerialPort, OpenErrorsNameThePath)
{
  try {
    SerialPort port("/dev/nonexistent-roomscan-tty", 9600);
    FAIL() << "no exception";
  } catch (const IOError& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/nonexistent-roomscan-tty"), std::string::npos);
  }
  const std::string regular = out("not_a_tty.bin");
  std::ofstream(regular) << "x";
  EXPECT_THROW(SerialPort(regular, 9600), IOError);
  EXPECT_THROW(SerialPort("/dev/null", -5), std::invalid_argument);
  SerialPort closed;
  std::uint8_t b = 0;
  std::size_t count = 0;
  EXPECT_THROW(closed.read(&b, 1, count, 0ms), IOError);
}

// --- CAN ----------------------------------------------------------------------------------------

TEST(SocketPairCanTransport, RoundTripInBothDirections)
{
  auto [a, b] = SocketPairCanTransport::createPair();
  const std::vector<CanFrame> frames = {
    frameOf(0x301, {1, 2, 3, 4, 5, 6, 7, 8}), frameOf(0x302, {0xFF, 0, 0, 0, 0, 0, 0, 0xEE}),
    frameOf(0x303, {2, 0, 0x24, 0xFA}),       frameOf(0x7FF, {}),
    frameOf(0x1ABCDEF | kCanEffFlag, {9}),    frameOf(0x123 | kCanRtrFlag, {})};
  for (const CanFrame& f : frames)
    ASSERT_TRUE(a->write(f));
  for (const CanFrame& f : frames) {
    TimedCanFrame got;
    ASSERT_EQ(b->read(got, 5000ms), ReadResult::Ok);
    EXPECT_EQ(got.frame, f);
    EXPECT_GT(got.timestamp_ns, 0);
  }
  ASSERT_TRUE(b->write(frames[0]));
  TimedCanFrame back;
  ASSERT_EQ(a->read(back, 5000ms), ReadResult::Ok);
  EXPECT_EQ(back.frame, frames[0]);
  EXPECT_EQ(a->read(back, 0ms), ReadResult::Timeout);
  CanFrame bad;
  bad.dlc = 9;
  EXPECT_THROW(a->write(bad), std::invalid_argument);
}

TEST(SocketPairCanTransport, TiltCodecFramesSurviveTheTransport)
{
  auto [a, b] = SocketPairCanTransport::createPair();
  TiltCanCodec codec;
  // More frames than the socket buffer holds (the writer blocks until the reader catches up) and more than
  // 256 (the telegram index wraps).
  bool all_written = true;
  std::thread writer([&, &sink = a] {
    for (int k = 0; k < 600; ++k)
      all_written =
        sink->write(codec.encode(AngleTag{static_cast<std::uint8_t>(k), true, true, false, k * 3, 0})) && all_written;
  });
  for (int k = 0; k < 600; ++k) {
    TimedCanFrame got;
    ASSERT_EQ(b->read(got, 5000ms), ReadResult::Ok);
    TiltCanMessage m;
    ASSERT_EQ(codec.decode(got.frame, m), TiltCanError::None);
    EXPECT_EQ(std::get<AngleTag>(m).telegram_index, static_cast<std::uint8_t>(k));
    EXPECT_EQ(std::get<AngleTag>(m).encoder_ticks, k * 3);
  }
  writer.join();
  EXPECT_TRUE(all_written);
}

TEST(SocketPairCanTransport, InterruptAndPeerClose)
{
  auto [a, b] = SocketPairCanTransport::createPair();
  TimedCanFrame f;
  b->interrupt();
  EXPECT_EQ(b->read(f, kWaitForever), ReadResult::Interrupted);
  b->clearInterrupt();
  ReadResult result = ReadResult::Ok;
  std::thread reader([&, &peer = b] { result = peer->read(f, kWaitForever); });
  a.reset(); // the writer goes away
  reader.join();
  EXPECT_EQ(result, ReadResult::EndOfStream);
  EXPECT_THROW(b->write(frameOf(0x301, {})), IOError);
}

TEST(SocketCanTransport, OpensCan0OrSkipsWithoutKernelSupport)
{
  std::string reason;
  if (!SocketCanTransport::isSupported(&reason)) {
    try {
      SocketCanTransport can("can0");
      FAIL() << "SocketCAN reported unsupported, yet can0 opened";
    } catch (const DeviceError& e) {
      EXPECT_NE(std::string(e.what()).find("no SocketCAN support"), std::string::npos) << e.what();
    }
    GTEST_SKIP() << "this kernel has no SocketCAN (" << reason << "); CAN is tested through the socketpair transport";
  }
  try {
    SocketCanTransport can("can0");
    TimedCanFrame f;
    EXPECT_NE(can.read(f, 0ms), ReadResult::EndOfStream);
  } catch (const DeviceError& e) {
    GTEST_SKIP() << "SocketCAN works but can0 is not usable here: " << e.what();
  }
}

// --- replay -------------------------------------------------------------------------------------

TEST(SerialReplay, ReadsTheCaptureInChunksUntilTheEnd)
{
  std::mt19937 rng(3);
  Bytes data(10000);
  for (auto& b : data)
    b = static_cast<std::uint8_t>(rng());
  const std::string path = out("capture.bin");
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(data.data()), data.size());

  SerialReplay::Params params;
  params.chunk_size = 1000;
  SerialReplay replay(path, params);
  EXPECT_EQ(replay.getFileSize(), data.size());
  Bytes got;
  std::uint8_t buffer[4096];
  std::size_t count = 0;
  ReadResult r;
  while ((r = replay.read(buffer, sizeof(buffer), count, 0ms)) == ReadResult::Ok) {
    EXPECT_LE(count, 1000u);
    got.insert(got.end(), buffer, buffer + count);
  }
  EXPECT_EQ(r, ReadResult::EndOfStream);
  EXPECT_EQ(got, data);
  EXPECT_EQ(replay.getBytesRead(), data.size());
  EXPECT_THROW(SerialReplay(out("missing.bin")), IOError);
  params.chunk_size = 0;
  EXPECT_THROW(SerialReplay(path, params), std::invalid_argument);
}

TEST(SerialReplay, PacedReplayHoldsBackBytesNotYetDue)
{
  const std::string path = out("paced.bin");
  std::ofstream(path, std::ios::binary) << "abc";
  SerialReplay::Params params;
  params.bytes_per_second = 0.5; // byte n is due n * 2 s after the first read
  SerialReplay replay(path, params);
  std::uint8_t buffer[16];
  std::size_t count = 0;
  ASSERT_EQ(replay.read(buffer, sizeof(buffer), count, 0ms), ReadResult::Ok);
  EXPECT_EQ(count, 1u);
  EXPECT_EQ(buffer[0], 'a');
  EXPECT_EQ(replay.read(buffer, sizeof(buffer), count, 20ms), ReadResult::Timeout);
  ReadResult result = ReadResult::Ok;
  std::thread reader([&] {
    std::size_t n = 0;
    std::uint8_t b[4];
    result = replay.read(b, sizeof(b), n, kWaitForever);
  });
  replay.interrupt();
  reader.join();
  EXPECT_EQ(result, ReadResult::Interrupted);

  params.bytes_per_second = 1e9; // effectively immediate, still in order
  SerialReplay fast(path, params);
  Bytes got;
  while (fast.read(buffer, sizeof(buffer), count, 5000ms) == ReadResult::Ok)
    got.insert(got.end(), buffer, buffer + count);
  EXPECT_EQ(std::string(got.begin(), got.end()), "abc");
}

namespace {

std::string
writeLog(const std::string& name, const std::vector<std::string>& lines)
{
  const std::string path = out(name);
  std::ofstream file(path);
  for (const std::string& l : lines)
    file << l << "\n";
  return path;
}

} // namespace

TEST(CandumpReplay, ReadsFramesWithTheirTimestampsAndSkipsOtherLines)
{
  const std::string path = writeLog("log1.log", {"(1436509052.249713) can0 301#0102030405060708", "# a comment", "",
                                                 "(1436509052.250000) can1 302#00", "(1436509052.2500) can0 302#00",
                                                 "(1436509052.260000) can0 303#01002400"});
  CandumpReplay replay(path);
  std::vector<TimedCanFrame> frames;
  TimedCanFrame f;
  while (replay.read(f, 0ms) == ReadResult::Ok)
    frames.push_back(f);
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[0].timestamp_ns, 1436509052249713000LL);
  EXPECT_EQ(frames[0].frame, frameOf(0x301, {1, 2, 3, 4, 5, 6, 7, 8}));
  EXPECT_EQ(frames[1].frame, frameOf(0x302, {0}));
  EXPECT_EQ(frames[2].frame, frameOf(0x303, {1, 0, 0x24, 0}));
  EXPECT_EQ(replay.getStatistics().bad_lines, 1u);
  EXPECT_EQ(replay.getStatistics().other_lines, 2u);
  EXPECT_EQ(replay.getStatistics().frames, 3u);

  CandumpReplay::Params params;
  params.interface = "can0";
  CandumpReplay filtered(path, params);
  int n = 0;
  while (filtered.read(f, 0ms) == ReadResult::Ok)
    ++n;
  EXPECT_EQ(n, 2);
  EXPECT_EQ(filtered.getStatistics().filtered, 1u);

  params.interface.clear();
  params.skip_bad_lines = false;
  CandumpReplay strict(path, params);
  EXPECT_EQ(strict.read(f, 0ms), ReadResult::Ok);
  EXPECT_EQ(strict.read(f, 0ms), ReadResult::Ok);
  try {
    strict.read(f, 0ms);
    FAIL() << "no exception";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("log1.log:5"), std::string::npos) << e.what();
  }
  EXPECT_THROW(CandumpReplay(out("missing.log")), IOError);
}

TEST(CandumpReplay, PacingFollowsTheTimestampsRelativeToTheFirst)
{
  const std::string path = writeLog("paced.log", {"(0000001000.000000) can0 301#01", "(0000001000.001000) can0 301#02",
                                                  "(0000001000.002000) can0 301#03", "(0000001010.000000) can0 301#04",
                                                  "(0000001005.000000) can0 301#05"});
  CandumpReplay::Params params;
  params.paced = true;
  CandumpReplay replay(path, params);
  TimedCanFrame f;
  std::vector<int> order;
  for (int k = 0; k < 3; ++k) {
    ASSERT_EQ(replay.read(f, 5000ms), ReadResult::Ok);
    order.push_back(f.frame.data[0]);
  }
  EXPECT_EQ(order, (std::vector<int>{1, 2, 3}));
  // The fourth frame is due 10 s after the first: not within 20 ms, and an interrupt ends the wait.
  EXPECT_EQ(replay.read(f, 20ms), ReadResult::Timeout);
  ReadResult result = ReadResult::Ok;
  std::thread reader([&] { result = replay.read(f, kWaitForever); });
  replay.interrupt();
  reader.join();
  EXPECT_EQ(result, ReadResult::Interrupted);

  // Sped up 10000x the 10 s gap is 1 ms; a timestamp going backwards is released at once.
  params.speed = 10000.0;
  CandumpReplay fast(path, params);
  order.clear();
  while (fast.read(f, 5000ms) == ReadResult::Ok)
    order.push_back(f.frame.data[0]);
  EXPECT_EQ(order, (std::vector<int>{1, 2, 3, 4, 5}));
  params.speed = 0.0;
  EXPECT_THROW(CandumpReplay(path, params), std::invalid_argument);
}
