// SPDX-License-Identifier: BSD-3-Clause
// libFuzzer target: TiltCanCodec on arbitrary frames and parseCandumpLine on arbitrary text, with round trips.
#include <roomscan/io/tilt_can_codec.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

using namespace roomscan;

namespace {

void
check(bool condition)
{
  if (!condition)
    std::abort(); // libFuzzer reports the input
}

} // namespace

extern "C" int
LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  // Part 1: the first 15 bytes as a frame (id, dlc, 8 data bytes, 2 bytes of base id).
  if (size >= 15) {
    CanFrame frame;
    std::memcpy(&frame.id, data, 4);
    frame.dlc = data[4];
    std::memcpy(frame.data.data(), data + 5, 8);
    TiltCanCodec::Params params;
    params.base_id = (static_cast<std::uint32_t>(data[13]) | (static_cast<std::uint32_t>(data[14]) << 8)) % 0x7FD;
    const TiltCanCodec codec(params);
    TiltCanMessage message;
    if (codec.decode(frame, message) == TiltCanError::None) {
      const CanFrame again = codec.encode(message);
      check(again.id == frame.id && again.dlc == frame.dlc);
      TiltCanMessage back;
      check(codec.decode(again, back) == TiltCanError::None && back == message);
    }
    (void)tiltTicksToRadians(static_cast<std::int32_t>(frame.id));
  }

  // Part 2: everything as one candump line; a parsed line must survive format -> parse.
  const std::string line(reinterpret_cast<const char*>(data), size);
  CandumpRecord record;
  if (parseCandumpLine(line, record) == CandumpError::None) {
    check(record.frame.dlc <= 8);
    const std::string formatted = formatCandumpLine(record);
    CandumpRecord back;
    check(parseCandumpLine(formatted, back) == CandumpError::None);
    check(back.timestamp_ns / 1000 == record.timestamp_ns / 1000);
    check(back.interface == record.interface);
    check(back.frame == record.frame);
  }
  return 0;
}
