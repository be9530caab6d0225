// SPDX-License-Identifier: BSD-3-Clause
// The output paths of one run, checked before the first is written, so that a run never leaves a partial set.
#pragma once

#include <string>
#include <vector>

namespace roomscan::apps {

/** \brief Checks every output of a run before anything is written: each can be written (its directory exists and
  * is writable, it is no directory), no file is named twice, at most one is "-" (standard output), and none is
  * one of the inputs unless force. Empty entries (outputs not asked for) are skipped.
  * \throws std::invalid_argument (a usage error: an output named twice, an input as output) or IOError
  */
void checkOutputs(const std::vector<std::string>& outputs, const std::vector<std::string>& inputs, bool force);

} // namespace roomscan::apps
