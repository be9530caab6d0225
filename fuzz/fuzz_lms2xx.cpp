// SPDX-License-Identifier: BSD-3-Clause
// libFuzzer target: Lms2xxCodec on arbitrary chunked bytes; every decoded telegram must re-encode consistently.
#include <roomscan/io/lms2xx_codec.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <vector>

using namespace roomscan;

namespace {

void
check(bool condition)
{
  if (!condition)
    std::abort(); // libFuzzer reports the input
}

void
exerciseParsers(const LmsTelegram& t)
{
  LmsOperatingModeRequest mode_request;
  LmsVariant variant;
  LmsConfiguration configuration;
  LmsOperatingModeReply mode_reply;
  LmsVariantReply variant_reply;
  LmsConfigurationReply configuration_reply;
  LmsStatusReply status_reply;
  std::uint8_t status = 0;
  if (parseOperatingModeRequest(t, mode_request) == LmsError::None)
    check(encodeOperatingModeRequest(mode_request.mode, mode_request.parameters, t.address).size() ==
          t.data.size() + 1 + lms::kOverhead);
  (void)parseVariantRequest(t, variant);
  if (parseConfigurationRequest(t, configuration) == LmsError::None) {
    const std::vector<std::uint8_t> again = encodeConfigurationRequest(configuration, t.address);
    LmsTelegram back;
    check(decodeLmsTelegram(again.data(), again.size(), back) == LmsError::None && back.data == t.data);
  }
  if (parseOperatingModeReply(t, mode_reply) == LmsError::None)
    check(encodeOperatingModeReply(mode_reply, t.address).size() == 9);
  if (parseVariantReply(t, variant_reply) == LmsError::None) {
    const std::vector<std::uint8_t> again = encodeVariantReply(variant_reply, t.address);
    LmsTelegram back;
    check(decodeLmsTelegram(again.data(), again.size(), back) == LmsError::None && back.data == t.data);
  }
  if (parseConfigurationReply(t, configuration_reply) == LmsError::None) {
    const std::vector<std::uint8_t> again = encodeConfigurationReply(configuration_reply, t.address);
    LmsTelegram back;
    check(decodeLmsTelegram(again.data(), again.size(), back) == LmsError::None && back.data == t.data);
  }
  (void)parseReadConfigurationReply(t, configuration, status);
  if (parseStatusReply(t, status_reply) == LmsError::None && t.data.size() == lms::kStatusDataSize + 1) {
    const std::vector<std::uint8_t> again = encodeStatusReply(status_reply, t.address);
    LmsTelegram back;
    check(decodeLmsTelegram(again.data(), again.size(), back) == LmsError::None && back.data == t.data);
  }
  (void)lmsReplyStatus(t, status);
}

void
exerciseB0(const LmsTelegram& t)
{
  static const LmsMeasuringMode kModes[] = {LmsMeasuringMode::FieldsAndDazzle8m, LmsMeasuringMode::FieldsAB16m,
                                            LmsMeasuringMode::FieldA32m};
  for (LmsMeasuringMode mode : kModes)
    for (bool indices : {false, true}) {
      LmsMeasuredValues v;
      if (decodeB0(t, mode, indices, v) != LmsError::None)
        continue;
      check(v.raw.size() == v.distance.size() && v.raw.size() == v.flags.size());
      for (std::size_t i = 0; i < v.size(); ++i) {
        const double m = v.metres(i);
        check(m != m || (m >= 0.0 && m < 330.0));
      }
      const std::vector<std::uint8_t> again = encodeB0(v.raw, v.unit, v.has_indices, v.scan_index, v.telegram_index,
                                                       v.status, v.partial ? v.partial_scan : -1, t.address);
      LmsTelegram back;
      check(decodeLmsTelegram(again.data(), again.size(), back) == LmsError::None);
      LmsMeasuredValues w;
      check(decodeB0(back, mode, indices, w) == LmsError::None);
      check(w.raw == v.raw && w.distance == v.distance && w.flags == v.flags && w.unit == v.unit &&
            w.partial == v.partial && w.scan_index == v.scan_index && w.telegram_index == v.telegram_index &&
            w.status == v.status);
      check(!v.partial || w.partial_scan == v.partial_scan);
    }
}

} // namespace

extern "C" int
LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  if (size < 2)
    return 0;
  const std::uint8_t options = data[0];
  const std::size_t chunk = 1 + data[1] % 64;
  data += 2;
  size -= 2;

  LmsTelegram single;
  if (decodeLmsTelegram(data, size, single) == LmsError::None) {
    const std::vector<std::uint8_t> again = encodeLmsTelegram(single.address, single.command, single.data);
    check(again.size() == size && std::equal(again.begin(), again.end(), data));
  }

  Lms2xxCodec::Params params;
  params.any_address = (options & 1) != 0;
  params.report_handshake = (options & 2) != 0;
  params.address = (options & 4) ? lms::kDeviceAddress : lms::kReplyAddress;
  params.max_length = (options & 8) ? 65535 : lms::kMaxLength;
  Lms2xxCodec codec(params);
  LmsEvent event;
  for (std::size_t pos = 0; pos < size; pos += chunk) {
    codec.feed(data + pos, std::min(chunk, size - pos));
    if (options & 16)
      codec.dropPendingHeader();
    while (codec.next(event)) {
      if (event.type != LmsEvent::Type::Telegram)
        continue;
      const LmsTelegram& t = event.telegram;
      check(t.data.size() + 1 <= params.max_length);
      check(params.any_address || t.address == params.address);
      const std::vector<std::uint8_t> again = encodeLmsTelegram(t.address, t.command, t.data);
      LmsTelegram back;
      check(decodeLmsTelegram(again.data(), again.size(), back) == LmsError::None);
      check(back.address == t.address && back.command == t.command && back.data == t.data);
      exerciseParsers(t);
      exerciseB0(t);
    }
  }
  if (options & 32) { // end of stream: every buffered byte is decided, and only good telegrams come out
    codec.finish();
    while (codec.next(event))
      if (event.type == LmsEvent::Type::Telegram) {
        const LmsTelegram& t = event.telegram;
        const std::vector<std::uint8_t> again = encodeLmsTelegram(t.address, t.command, t.data);
        check(t.data.size() + 1 <= params.max_length &&
              std::search(data, data + size, again.begin(), again.end()) != data + size);
      }
    check(codec.getBufferedSize() == 0);
  }
  const LmsDecoderStatistics& s = codec.getStatistics();
  check(s.telegram_bytes + s.acks + s.naks + s.bytes_skipped + codec.getBufferedSize() == s.bytes_fed);
  check(s.bytes_fed == size);
  return 0;
}
