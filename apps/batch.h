// SPDX-License-Identifier: BSD-3-Clause
// Several inputs in one run: unique output names, and a run that goes on past a bad file.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace roomscan::apps {

/** \brief The output base name of every input: its file name without the suffix, with its parent directories'
  * names put in front (joined by '_') while two inputs would share one: a/scan.pcd and b/scan.pcd become a_scan
  * and b_scan. \throws std::invalid_argument when one file is given twice
  */
std::vector<std::string> batchNames(const std::vector<std::string>& inputs);

/** \brief Runs one(i) for every input i; a failure is reported on stderr ("roomscan: error: ...") and the run goes
  * on. Ends with "roomscan: N of M inputs failed: a, b" on stderr when any did.
  * \return 0 when every input succeeded, else 1
  */
int runBatch(const std::string& command, const std::vector<std::string>& inputs,
             const std::function<void(std::size_t)>& one);

} // namespace roomscan::apps
