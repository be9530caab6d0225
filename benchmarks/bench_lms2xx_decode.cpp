// SPDX-License-Identifier: BSD-3-Clause
// Decoding throughput of a continuous LMS2xx stream of 734-byte B0 telegrams (target >= 100 MB/s).
#include <roomscan/io/lms2xx_codec.h>

#include <benchmark/benchmark.h>

#include <random>
#include <vector>

namespace {

using namespace roomscan;

/** 1000 telegrams of 361 values with real-time indices (734 bytes each), as the LMS sends at 500 kBd. */
const std::vector<std::uint8_t>&
stream()
{
  static const std::vector<std::uint8_t> bytes = [] {
    std::mt19937 rng(1);
    std::uniform_int_distribution<int> range(0, 8000);
    std::vector<std::uint8_t> out;
    std::vector<std::uint16_t> values(361);
    for (int k = 0; k < 1000; ++k) {
      for (auto& v : values)
        v = static_cast<std::uint16_t>(range(rng));
      appendB0(out, values.data(), values.size(), LmsUnit::Millimetre, true, static_cast<std::uint8_t>(2 * k),
               static_cast<std::uint8_t>(k));
    }
    return out;
  }();
  return bytes;
}

void
feedInChunks(benchmark::State& state, bool decode_values)
{
  const std::vector<std::uint8_t>& bytes = stream();
  const auto chunk = static_cast<std::size_t>(state.range(0));
  Lms2xxCodec codec;
  LmsEvent event;
  LmsMeasuredValues values;
  std::size_t telegrams = 0;
  for (auto _ : state) {
    for (std::size_t pos = 0; pos < bytes.size(); pos += chunk) {
      codec.feed(bytes.data() + pos, std::min(chunk, bytes.size() - pos));
      while (codec.next(event)) {
        if (decode_values &&
            decodeB0(event.telegram, LmsMeasuringMode::FieldsAndDazzle8m, true, values) == LmsError::None)
          benchmark::DoNotOptimize(values.distance.data());
        ++telegrams;
      }
    }
  }
  if (telegrams != 1000 * static_cast<std::size_t>(state.iterations()))
    state.SkipWithError("lost telegrams");
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes.size()));
  state.SetItemsProcessed(static_cast<std::int64_t>(telegrams));
}

void
BM_Lms2xxFraming(benchmark::State& state)
{
  feedInChunks(state, false);
}

void
BM_Lms2xxFramingAndB0(benchmark::State& state)
{
  feedInChunks(state, true);
}

void
BM_LmsCrc16(benchmark::State& state)
{
  const std::vector<std::uint8_t>& bytes = stream();
  for (auto _ : state)
    benchmark::DoNotOptimize(lmsCrc16(bytes.data(), bytes.size()));
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes.size()));
}

} // namespace

// Chunk sizes: 64 bytes (a small tty read), 4096 (a typical read), the whole stream at once.
BENCHMARK(BM_Lms2xxFraming)->Arg(64)->Arg(4096)->Arg(1 << 20);
BENCHMARK(BM_Lms2xxFramingAndB0)->Arg(64)->Arg(4096)->Arg(1 << 20);
BENCHMARK(BM_LmsCrc16);
