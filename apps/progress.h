// SPDX-License-Identifier: BSD-3-Clause
// A one-line progress bar on stderr for the tool's long runs; silent when stderr is not a terminal.
#pragma once

#include <chrono>
#include <cstddef>
#include <string>

namespace roomscan::apps {

/** \brief `label [#######.......] 3/7 item` redrawn in place on stderr.
  *
  * Draws only when stderr is a terminal (isatty), so piped or redirected output stays clean; redraws at most
  * ten times a second except for the first and last step. The line is cleared by finish() or the destructor.
  */
/** \brief -q: no progress bars and no warnings from the tool. */
void setQuiet(bool quiet);
bool quiet();

class ProgressBar
{
public:
  /** \param[in] label what is being done ("render") \param[in] total number of steps (0 = nothing to show) */
  ProgressBar(std::string label, std::size_t total);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  /** \brief Sets the number of finished steps and the item being worked on now. */
  void update(std::size_t done, const std::string& item = {});

  /** \brief One more step finished; item is what comes next. */
  void step(const std::string& item = {}) { update(done_ + 1, item); }

  /** \brief Clears the bar's line (nothing when disabled). */
  void finish();

  /** \brief True when the bar draws (stderr is a terminal and total > 0). */
  bool enabled() const { return enabled_; }

  /** \brief True when stderr is a terminal. */
  static bool stderrIsTerminal();

private:
  void draw(const std::string& item);

  std::string label_;
  std::size_t total_;
  std::size_t done_ = 0;
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point last_draw_;
};

} // namespace roomscan::apps
