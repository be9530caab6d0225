// SPDX-License-Identifier: BSD-3-Clause
// Batches: names that never collide, and failures collected instead of ending the run.
#include "batch.h"

#include "progress.h"

#include <roomscan/exceptions.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <stdexcept>

namespace roomscan::apps {

std::vector<std::string>
batchNames(const std::vector<std::string>& inputs)
{
  namespace fs = std::filesystem;
  std::vector<fs::path> rest(inputs.size()); // the directories not yet used in the name, innermost last
  std::vector<std::string> names(inputs.size());
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const fs::path p = fs::path(inputs[i]).lexically_normal();
    names[i] = p.stem().string();
    rest[i] = fs::absolute(p).parent_path();
  }
  for (bool changed = true; changed;) {
    changed = false;
    std::map<std::string, std::vector<std::size_t>> by_name;
    for (std::size_t i = 0; i < names.size(); ++i)
      by_name[names[i]].push_back(i);
    for (const auto& [name, users] : by_name) {
      if (users.size() < 2)
        continue;
      for (std::size_t i : users) {
        if (rest[i].empty() || rest[i] == rest[i].root_path())
          throw std::invalid_argument("'" + inputs[i] + "' is given twice (or its name cannot be told from '" +
                                      inputs[users[0] == i ? users[1] : users[0]] + "')");
        names[i] = rest[i].filename().string() + "_" + names[i];
        rest[i] = rest[i].parent_path();
        changed = true;
      }
    }
  }
  return names;
}

int
runBatch(const std::string& command, const std::vector<std::string>& inputs,
         const std::function<void(std::size_t)>& one)
{
  ProgressBar progress(command, inputs.size() > 1 ? inputs.size() : 0);
  std::vector<std::string> failed;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    progress.update(i, inputs[i]);
    try {
      one(i);
    } catch (const std::exception& e) {
      progress.finish();
      std::fprintf(stderr, "roomscan: error: %s\n", printable(describe(e)).c_str());
      failed.push_back(inputs[i]);
    }
  }
  progress.update(inputs.size());
  progress.finish();
  if (failed.empty())
    return 0;
  std::string list;
  for (const auto& f : failed)
    list += (list.empty() ? "" : ", ") + f;
  std::fprintf(stderr, "roomscan: %zu of %zu inputs failed: %s\n", failed.size(), inputs.size(), list.c_str());
  return 1;
}

} // namespace roomscan::apps
