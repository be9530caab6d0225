// SPDX-License-Identifier: BSD-3-Clause
// ProgressBar: draws with \r on a terminal's stderr.
#include "progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <utility>

namespace roomscan::apps {

namespace {
bool g_quiet = false; // set once by main() after parsing, read by every command
} // namespace

void
setQuiet(bool quiet)
{
  g_quiet = quiet;
}

bool
quiet()
{
  return g_quiet;
}

namespace {

constexpr int kBarWidth = 30;          // characters between the brackets
constexpr std::size_t kItemWidth = 40; // longer item names keep their tail
constexpr auto kRedrawInterval = std::chrono::milliseconds(100);

} // namespace

bool
ProgressBar::stderrIsTerminal()
{
  return isatty(STDERR_FILENO) == 1;
}

ProgressBar::ProgressBar(std::string label, std::size_t total)
  : label_(std::move(label)), total_(total), enabled_(total > 0 && !quiet() && stderrIsTerminal())
{}

ProgressBar::~ProgressBar()
{
  finish();
}

void
ProgressBar::update(std::size_t done, const std::string& item)
{
  done_ = std::min(done, total_);
  if (!enabled_)
    return;
  const auto now = std::chrono::steady_clock::now();
  if (drawn_ && done_ > 0 && done_ < total_ && now - last_draw_ < kRedrawInterval)
    return;
  last_draw_ = now;
  draw(item);
}

void
ProgressBar::draw(const std::string& item)
{
  const int filled = static_cast<int>(static_cast<double>(done_) / static_cast<double>(total_) * kBarWidth);
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(kBarWidth, '.');
  const std::string shown = item.size() > kItemWidth ? "..." + item.substr(item.size() - kItemWidth + 3) : item;
  // \033[K clears what a longer previous line left behind.
  std::fprintf(stderr, "\r%s [%s] %zu/%zu %s\033[K", label_.c_str(), bar.c_str(), done_, total_, shown.c_str());
  std::fflush(stderr);
  drawn_ = true;
}

void
ProgressBar::finish()
{
  if (!drawn_)
    return;
  std::fprintf(stderr, "\r\033[K");
  std::fflush(stderr);
  drawn_ = false;
}

} // namespace roomscan::apps
