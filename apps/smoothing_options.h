// SPDX-License-Identifier: BSD-3-Clause
// The scan-smoothing options of the tool, shared by smooth, replay and grab.
#pragma once

#include <roomscan/filters/scan_smoothing.h>

#include <CLI/CLI.hpp>

namespace roomscan::apps {

/** \brief --window, --max-jump, --relative-jump and --symmetric into params (not --mirror-offset: each command
  * takes it from its own source). */
void addSmoothingOptions(CLI::App& app, ScanSmoothingParams& params);

} // namespace roomscan::apps
