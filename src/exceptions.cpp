// SPDX-License-Identifier: BSD-3-Clause
#include <roomscan/exceptions.h>

#include <sstream>
#include <stdexcept>

namespace roomscan {

std::string
describe(const std::exception& e)
{
  std::string m = e.what();
  if (m.rfind(": ", 0) == 0)
    m.erase(0, 2);
  return m;
}

namespace {

/** Length of the valid UTF-8 sequence starting at s[i] (2..4), or 0. */
std::size_t
utf8Length(const std::string& s, std::size_t i)
{
  const auto c = static_cast<unsigned char>(s[i]);
  const std::size_t n = (c & 0xE0) == 0xC0 ? 2 : (c & 0xF0) == 0xE0 ? 3 : (c & 0xF8) == 0xF0 ? 4 : 0;
  if (n == 0 || i + n > s.size() || c == 0xC0 || c == 0xC1)
    return 0;
  for (std::size_t k = 1; k < n; ++k)
    if ((static_cast<unsigned char>(s[i + k]) & 0xC0) != 0x80)
      return 0;
  return n;
}

} // namespace

std::string
printable(const std::string& text)
{
  static const char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7F) {
      out += text[i++];
      continue;
    }
    if (const std::size_t n = c >= 0x80 ? utf8Length(text, i) : 0) {
      out.append(text, i, n);
      i += n;
      continue;
    }
    out += "\\x";
    out += kHex[c >> 4];
    out += kHex[c & 0xF];
    ++i;
  }
  return out;
}

void
requireValid(bool ok, const char* where, const char* field, double value, const char* valid)
{
  if (ok)
    return;
  std::ostringstream s;
  s << where << ": " << field << " = " << value << " is invalid: must be " << valid;
  throw std::invalid_argument(s.str());
}

} // namespace roomscan
