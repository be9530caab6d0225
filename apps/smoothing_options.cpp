// SPDX-License-Identifier: BSD-3-Clause
// The scan-smoothing options of the tool, shared by smooth, replay and grab.
#include "smoothing_options.h"

namespace roomscan::apps {

void
addSmoothingOptions(CLI::App& app, ScanSmoothingParams& s)
{
  app.add_option("--window", s.window_size, "Beams in the window centred on each point (odd)")->capture_default_str();
  app
    .add_option("--max-jump", s.max_range_jump,
                "[m] Neighbours whose range differs more are left out; inf = plain window average")
    ->capture_default_str();
  app.add_option("--relative-jump", s.relative_range_jump, "[m per m] Added to --max-jump for each metre of range")
    ->capture_default_str();
  app
    .add_option("--symmetric", s.symmetric_window,
                "Use neighbours in pairs (-k, +k) so surfaces seen at an angle are not shifted (true/false)")
    ->capture_default_str();
}

} // namespace roomscan::apps
